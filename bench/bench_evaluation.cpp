// Evaluation of Med-RAD plans (funnel + surface search + R), single thread. Reads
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

void BM_EvaluateMedRadPlan(benchmark::State& state) {
  const MedRad& m = medrad();
  if (!m.env || m.plans.empty()) {
    state.SkipWithError("Med-RAD Patient 1 not found (set BULLSEYE_MEDRAD_DIR)");
    return;
  }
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

}  // namespace
