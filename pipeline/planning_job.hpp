#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "case_file.hpp"
#include "environment_builder.hpp"
#include "planning/anytime_search.hpp"
#include "planning/sampling_evaluator.hpp"

namespace bullseye::pipeline {

enum class EvaluatorKind { Funnel, Sampling };
EvaluatorKind parseEvaluatorKind(const std::string& name);  // "funnel" or "sampling"
std::string toString(EvaluatorKind kind);

// How every target of a case is planned. Defaults come from the case file's
// `planner:` section (planJobOptionsFromCase), command-line flags override them.
struct PlanJobOptions {
  PlannerKind planner = PlannerKind::Rrt;
  EvaluatorKind evaluator = EvaluatorKind::Funnel;
  double budget_s = 10.0;   // per target, wall clock
  long max_iterations = 0;  // per target; 0 = no limit. With a limit and a generous
                            // budget the result is bit-reproducible on any machine.
  std::uint64_t seed = 1;
  int threads = 0;  // targets planned at once; 0 = hardware concurrency
  PlannerOptions planner_options;
  EvaluationOptions evaluation;
  SamplingEvaluationOptions sampling;
};

// Throws InputError naming the case file and the key for a bad value.
PlanJobOptions planJobOptionsFromCase(const CaseFile& case_file);

// The evaluator of `options` for one target (the sampling evaluation re-plans
// with the same planner kind and stays inside options.budget_s).
std::unique_ptr<RobustnessEvaluator> makeEvaluator(
    const PlanJobOptions& options, const std::shared_ptr<const Environment>& environment,
    const Eigen::Vector3d& target, const PlannerOptions& planner);

struct TargetOutcome {
  Target target;
  TargetSearchResult search;
};

// Per-target progress for a display: index into the targets, elapsed seconds,
// plans found, best R so far. Called from worker threads, serialised by the job.
using TargetProgress =
    std::function<void(std::size_t target, double seconds, long plans, double best_r)>;

// Plans every target in parallel (per-target seeds derived from options.seed and
// the target's index, so the result does not depend on the thread count).
std::vector<TargetOutcome> planTargets(const BuiltEnvironment& environment,
                                       const PlanJobOptions& options,
                                       const TargetProgress& progress = {});

// results.json ("bullseye-results/1", docs/results-format.md).
nlohmann::json resultsJson(const CaseFile& case_file, const BuiltEnvironment& environment,
                           const PlanJobOptions& options,
                           const std::vector<TargetOutcome>& outcomes);
nlohmann::json optionsJson(const PlanJobOptions& options);

}  // namespace bullseye::pipeline
