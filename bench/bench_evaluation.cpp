// Evaluation of Med-RAD plans (funnel + surface search + R), and the ceiling of any
// start region about their starts, single thread. Reads
// Patient 1 from $BULLSEYE_MEDRAD_DIR or ../shared/data/medrad-lungs; the plans are
// found once by the RRT with an iteration budget (deterministic).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "planning/planner.hpp"
#include "robustness/plan_evaluation.hpp"
#include "robustness/start_region_ceiling.hpp"

namespace {

namespace fs = std::filesystem;
using namespace bullseye;

struct MedRad {
  std::unique_ptr<pipeline::BuiltEnvironment> env;
  std::vector<Plan> plans;
};

const MedRad& medrad() {
  static const MedRad data = [] {
    MedRad m;
    fs::path dir = std::getenv("BULLSEYE_MEDRAD_DIR") != nullptr
                       ? fs::path(std::getenv("BULLSEYE_MEDRAD_DIR"))
                       : (fs::path(BULLSEYE_SOURCE_DIR) / ".." / "shared" / "data" / "medrad-lungs")
                             .lexically_normal();
    if (!fs::exists(dir / "Patient1"))
      return m;
    ::setenv("BULLSEYE_MEDRAD_DIR", dir.c_str(), 1);
    const auto c =
        pipeline::loadCaseFile(fs::path(BULLSEYE_SOURCE_DIR) / "cases" / "medrad-patient1.yaml");
    m.env = std::make_unique<pipeline::BuiltEnvironment>(pipeline::buildEnvironment(c));
    const std::shared_ptr<const Environment> env(&m.env->environment, [](const Environment*) {});
    PlannerOptions options;
    options.seed = 3;
    options.direct_connections = false;  // the trees' plans, as this benchmark has always scored
    auto planner =
        makePlanner(PlannerKind::Rrt,
                    PlanningProblem{env, m.env->targets.front().ras, {}, {}, nullptr}, options);
    planner->solve(Termination::iterations(20000), [&](const FoundPlan& p) {
      if (m.plans.size() < 64)
        m.plans.push_back(p.plan);
    });
    return m;
  }();
  return data;
}

// Patient 1 and its plans, or null with the benchmark skipped where it is not found.
const MedRad* medradOrSkip(benchmark::State& state) {
  const MedRad& m = medrad();
  if (!m.env || m.plans.empty()) {
    state.SkipWithError("Med-RAD Patient 1 not found (set BULLSEYE_MEDRAD_DIR)");
    return nullptr;
  }
  return &m;
}

void BM_EvaluateMedRadPlan(benchmark::State& state) {
  const MedRad* found = medradOrSkip(state);
  if (found == nullptr)
    return;
  const MedRad& m = *found;
  std::size_t i = 0;
  double funnel = 0.0, search = 0.0, metric = 0.0, length = 0.0;
  for (auto _ : state) {
    const PlanEvaluation e = evaluatePlan(m.plans[i % m.plans.size()], m.env->environment);
    funnel += e.funnel_ms;
    search += e.search_ms;
    metric += e.metric_ms;
    length += m.plans[i % m.plans.size()].totalLength();
    benchmark::DoNotOptimize(e.radius.radius_mm);
    ++i;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["funnel_ms"] = funnel / n;
  state.counters["search_ms"] = search / n;
  state.counters["metric_ms"] = metric / n;
  state.counters["plan_mm"] = length / n;
}
BENCHMARK(BM_EvaluateMedRadPlan)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The ceiling about each plan's start in turn (one at a time: the vertex table is
// built each time, as for the region's centre), and its radius.
void BM_StartRegionCeilingMedRad(benchmark::State& state) {
  const MedRad* found = medradOrSkip(state);
  if (found == nullptr)
    return;
  const MedRad& m = *found;
  const Environment& env = m.env->environment;
  std::size_t i = 0;
  double radius = 0.0;
  for (auto _ : state) {
    const Plan& plan = m.plans[i % m.plans.size()];
    const StartRegionCeiling c =
        startRegionCeiling(*env.surface, plan.insertionPose().position, plan.target(), env.needle,
                           {}, ceilingObstaclesOf(env));
    radius += c.radius_mm;
    benchmark::DoNotOptimize(c.radius_mm);
    ++i;
  }
  state.counters["ceiling_mm"] = radius / static_cast<double>(state.iterations());
}
BENCHMARK(BM_StartRegionCeilingMedRad)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The largest ceiling anywhere on the wall for each plan's target in turn: every
// centroid a needle may enter as a centre (what `experiment` records per target).
void BM_LargestStartRegionCeilingMedRad(benchmark::State& state) {
  const MedRad* found = medradOrSkip(state);
  if (found == nullptr)
    return;
  const MedRad& m = *found;
  const Environment& env = m.env->environment;
  std::size_t i = 0;
  double radius = 0.0;
  double centres = 0.0;
  for (auto _ : state) {
    const Plan& plan = m.plans[i % m.plans.size()];
    const LargestStartRegionCeiling c = largestStartRegionCeiling(
        *env.surface, plan.target(), env.needle, {}, ceilingObstaclesOf(env));
    radius += c.ceiling.radius_mm;
    centres += c.centres;
    benchmark::DoNotOptimize(c.ceiling.radius_mm);
    ++i;
  }
  state.counters["ceiling_mm"] = radius / static_cast<double>(state.iterations());
  state.counters["centres"] = centres / static_cast<double>(state.iterations());
  state.counters["triangles"] = static_cast<double>(env.surface->triangleCount());
}
BENCHMARK(BM_LargestStartRegionCeilingMedRad)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
