#include <benchmark/benchmark.h>

#include <random>

#include "geometry/plan.hpp"
#include "geometry/steering.hpp"

namespace {

using bullseye::Arc;
using bullseye::Plan;
using bullseye::Pose;

void BM_SteerToPoint(benchmark::State& state) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> coord(-50.0, 50.0);
  std::vector<Eigen::Vector3d> points(1024);
  for (auto& p : points)
    p = Eigen::Vector3d(coord(rng), coord(rng), coord(rng) + 60.0);
  const Pose tip;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bullseye::steerToPoint(tip, points[i++ & 1023U]));
  }
}
BENCHMARK(BM_SteerToPoint);

void BM_PlanSampleHalfVoxel(benchmark::State& state) {
  Plan plan;
  Arc a{Pose(), 150.0, 60.0, 0.3};
  plan.append(a);
  plan.append(Arc{a.end(), 300.0, 60.0, 2.0});
  for (auto _ : state)
    benchmark::DoNotOptimize(plan.sample(0.25));
}
BENCHMARK(BM_PlanSampleHalfVoxel);

}  // namespace
