#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "env/distance_field.hpp"
#include "env/insertion_surface.hpp"
#ifdef BULLSEYE_HAVE_NANOFLANN
#include "env/kdtree_clearance.hpp"
#endif

namespace {

using bullseye::GridGeometry;
using bullseye::InsertionSurface;
using bullseye::LabelVolume;

// A 256^3 mask of Med-RAD-like voxels holding random solid balls (vessel-like blobs
// of 2-12 voxels radius), built once.
const LabelVolume& blobMask256() {
  static const LabelVolume mask = [] {
    GridGeometry grid;
    grid.size = Eigen::Vector3i::Constant(256);
    grid.spacing = Eigen::Vector3d(0.54, 0.54, 0.7);
    LabelVolume m(grid);
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> position(0.0, 256.0);
    std::uniform_real_distribution<double> radius(2.0, 12.0);
    for (int b = 0; b < 150; ++b) {
      const Eigen::Vector3d c(position(rng), position(rng), position(rng));
      const double r = radius(rng);
      const Eigen::Vector3i lo = (c.array() - r).floor().cast<int>().max(0);
      const Eigen::Vector3i hi = (c.array() + r).ceil().cast<int>().min(255);
      for (int k = lo.z(); k <= hi.z(); ++k)
        for (int j = lo.y(); j <= hi.y(); ++j)
          for (int i = lo.x(); i <= hi.x(); ++i)
            if ((Eigen::Vector3d(i, j, k) - c).norm() <= r)
              m.at(i, j, k) = 1;
    }
    return m;
  }();
  return mask;
}

std::vector<Eigen::Vector3d> randomPointsInGrid(const GridGeometry& grid, std::size_t count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points(count);
  for (auto& p : points) {
    const Eigen::Vector3d ijk(u(rng) * (grid.size.x() - 1), u(rng) * (grid.size.y() - 1),
                              u(rng) * (grid.size.z() - 1));
    p = grid.rasFromIndex(ijk);
  }
  return points;
}

void BM_EuclideanDistanceTransform256(benchmark::State& state) {
  const LabelVolume& mask = blobMask256();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        bullseye::euclideanDistanceTransform(mask, static_cast<int>(state.range(0))));
  state.counters["voxels/s"] = benchmark::Counter(
      static_cast<double>(mask.grid.voxelCount()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EuclideanDistanceTransform256)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void queryClearance(benchmark::State& state, const bullseye::ClearanceField& field) {
  const std::vector<Eigen::Vector3d> points = randomPointsInGrid(blobMask256().grid, 1U << 16U);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(field.clearance(points[i++ & 0xFFFFU]));
}

const bullseye::ClearanceField& distanceField256() {
  static const auto field = bullseye::makeDistanceFieldClearance(blobMask256());
  return *field;
}

// Random points all over the 64 MiB field: mostly a cache miss per query.
void BM_ClearanceDistanceField(benchmark::State& state) {
  queryClearance(state, distanceField256());
}
BENCHMARK(BM_ClearanceDistanceField);

// A planner's access pattern: points 0.25 mm apart along random needle-like paths,
// so neighbouring queries share cache lines.
std::vector<Eigen::Vector3d> pathPoints(const GridGeometry& grid) {
  std::mt19937 rng(11);
  std::normal_distribution<double> turn(0.0, 0.05);
  const std::vector<Eigen::Vector3d> starts = randomPointsInGrid(grid, 64);
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& start : starts) {
    Eigen::Vector3d p = start;
    Eigen::Vector3d heading = Eigen::Vector3d(turn(rng), turn(rng), 1.0).normalized();
    for (int step = 0; step < 1024; ++step) {
      points.push_back(p);
      heading = (heading + Eigen::Vector3d(turn(rng), turn(rng), turn(rng))).normalized();
      p += 0.25 * heading;
    }
  }
  return points;
}

void BM_ClearanceDistanceFieldAlongPaths(benchmark::State& state) {
  const bullseye::ClearanceField& field = distanceField256();
  const std::vector<Eigen::Vector3d> points = pathPoints(blobMask256().grid);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.clearance(points[i]));
    i = i + 1 == points.size() ? 0 : i + 1;
  }
}
BENCHMARK(BM_ClearanceDistanceFieldAlongPaths);

#ifdef BULLSEYE_HAVE_NANOFLANN
void BM_ClearanceKdTree(benchmark::State& state) {
  static const bullseye::KdTreeClearance field(blobMask256());
  queryClearance(state, field);
  state.counters["boundary_voxels"] = static_cast<double>(field.boundaryVoxelCount());
}
BENCHMARK(BM_ClearanceKdTree);

void BM_BuildKdTree256(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(bullseye::KdTreeClearance(blobMask256()));
}
BENCHMARK(BM_BuildKdTree256)->Unit(benchmark::kMillisecond);
#endif

// A closed bumpy sphere of 224 x 224 quads: 99,904 triangles, radius ~40 mm.
bullseye::TriangleMesh bumpySphere100k() {
  const int rings = 224;
  const int segments = 224;
  const double pi = std::acos(-1.0);
  const auto point = [&](double polar, double azimuth) {
    const double r = 40.0 * (1.0 + 0.15 * std::sin(3.0 * polar) * std::cos(5.0 * azimuth));
    return Eigen::Vector3d(r * std::sin(polar) * std::cos(azimuth),
                           r * std::sin(polar) * std::sin(azimuth), r * std::cos(polar));
  };
  bullseye::TriangleMesh mesh;
  mesh.vertices.push_back(point(0.0, 0.0));
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s)
      mesh.vertices.push_back(point(pi * r / rings, 2.0 * pi * s / segments));
  mesh.vertices.push_back(point(pi, 0.0));
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  const auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s)
    mesh.triangles.push_back({0, ring(1, s), ring(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      mesh.triangles.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
  }
  for (int s = 0; s < segments; ++s)
    mesh.triangles.push_back({south, ring(rings - 1, s + 1), ring(rings - 1, s)});
  return mesh;
}

const InsertionSurface& surface100k() {
  static const InsertionSurface surface(bumpySphere100k());
  return surface;
}

std::vector<Eigen::Vector3d> randomPointsInBox(double half_width, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half_width, half_width);
  std::vector<Eigen::Vector3d> points(1U << 12U);
  for (auto& p : points)
    p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return points;
}

void BM_BuildInsertionSurface100k(benchmark::State& state) {
  const bullseye::TriangleMesh mesh = bumpySphere100k();
  for (auto _ : state)
    benchmark::DoNotOptimize(InsertionSurface(mesh));
  state.counters["triangles"] = static_cast<double>(mesh.triangleCount());
}
BENCHMARK(BM_BuildInsertionSurface100k)->Unit(benchmark::kMillisecond);

// Segments of length range(0) mm in random directions from random points around the
// surface (a collision-check step is ~0.3 mm, a straight insertion ~100 mm).
void BM_FirstHit100k(benchmark::State& state) {
  const InsertionSurface& surface = surface100k();
  const std::vector<Eigen::Vector3d> starts = randomPointsInBox(55.0, 1);
  std::vector<Eigen::Vector3d> ends = randomPointsInBox(1.0, 2);
  const double length = static_cast<double>(state.range(0));
  for (std::size_t i = 0; i < ends.size(); ++i)
    ends[i] = starts[i] + length * ends[i].normalized();
  std::size_t i = 0;
  std::size_t hits = 0;
  for (auto _ : state) {
    const std::size_t n = i++ & 0xFFFU;
    const auto hit = surface.firstHit(starts[n], ends[n]);
    hits += hit.has_value() ? 1 : 0;
    benchmark::DoNotOptimize(hit);
  }
  state.counters["hit_fraction"] =
      static_cast<double>(hits) /
      static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
}
BENCHMARK(BM_FirstHit100k)->Arg(1)->Arg(10)->Arg(100)->ArgName("length_mm");

void BM_ClosestPoint100k(benchmark::State& state) {
  const InsertionSurface& surface = surface100k();
  const std::vector<Eigen::Vector3d> points = randomPointsInBox(55.0, 3);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(surface.closestPoint(points[i++ & 0xFFFU]));
}
BENCHMARK(BM_ClosestPoint100k);

// Points within 2 mm of the surface, where the planners ask.
void BM_ClosestPointNearSurface100k(benchmark::State& state) {
  const InsertionSurface& surface = surface100k();
  std::vector<Eigen::Vector3d> points = randomPointsInBox(55.0, 5);
  const std::vector<Eigen::Vector3d> offsets = randomPointsInBox(1.15, 6);
  for (std::size_t k = 0; k < points.size(); ++k)
    points[k] = surface.closestPoint(points[k]).point + offsets[k];
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(surface.closestPoint(points[i++ & 0xFFFU]));
}
BENCHMARK(BM_ClosestPointNearSurface100k);

void BM_TrianglesWithin3mm100k(benchmark::State& state) {
  const InsertionSurface& surface = surface100k();
  std::vector<Eigen::Vector3d> points = randomPointsInBox(55.0, 4);
  for (auto& p : points)  // on the surface, where the funnel asks
    p = surface.closestPoint(p).point;
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(surface.trianglesWithin(points[i++ & 0xFFFU], 3.0));
}
BENCHMARK(BM_TrianglesWithin3mm100k);

}  // namespace
