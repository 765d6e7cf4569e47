#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ingest/case_file.hpp"
#include "jobs/planning_job.hpp"

namespace bullseye::pipeline {

// One planner + evaluator combination of the paper's Fig. 7, optionally with the
// goal sampling (issue 15) that overrides the case's planner.goal_sampling.
struct ExperimentVariant {
  std::string name;  // "rrt-funnel", "rrt-sampling", "aorrt-funnel", "rrt-funnel-potential"...
  PlannerKind planner = PlannerKind::Rrt;
  EvaluatorKind evaluator = EvaluatorKind::Funnel;
  std::optional<GoalSampling> goal_sampling;  // unset: the case's
};
// "rrt-funnel,aorrt-sampling,rrt-funnel-potential" -> variants
// (<planner>-<evaluator>[-<goal sampling>]); throws InputError naming a bad one.
std::vector<ExperimentVariant> parseExperimentVariants(const std::string& list);

struct ExperimentOptions {
  int random_targets = 0;  // > 0: that many random targets (>= 1 mm from obstacles); 0: the case's
  std::uint64_t target_seed = 1;
  int runs = 3;
  double budget_s = 10.0;  // per run
  std::vector<ExperimentVariant> variants =
      parseExperimentVariants("rrt-funnel,rrt-sampling,aorrt-funnel,aorrt-sampling");
  std::uint64_t seed = 1;
  int threads = 0;                      // runs at once; 0 = all cores
  int time_points = 21;                 // the common time grid of runs.csv, 0 .. budget
  EnvironmentBuildOptions environment;  // the cache, threads of the distance transform
};

// Reproduces the paper's section V experiment on a case: every variant on every
// target for every run, with independent seeds (the same for all variants of a
// target and run), parallel over runs. Writes into `out`:
//   runs/<variant>__<target>__<run>.json   one finished run each (resume: kept runs are not redone)
//   runs.csv      variant,target,run,time_s,best_r_mm on the common time grid
//   summary.csv   per variant: mean and sd over targets of the per-target mean best R
//                 at the budget, success rate, median time to first plan, plans per second
//   summary.md    the same as a table, with the funnel/sampling ratio per planner and the
//                 paper's numbers beside it
// Returns the number of runs it had to do (0 when everything was there already).
using ExperimentProgress =
    std::function<void(std::size_t done, std::size_t total, const std::string& label)>;
std::size_t runExperiment(const CaseFile& case_file, const ExperimentOptions& options,
                          const std::filesystem::path& out,
                          const ExperimentProgress& progress = {});

// The mean best-R curve of each variant over the time grid, from `out/runs.csv`
// data already in memory: (seconds, mean R) pairs per variant, plus (seconds, sd).
struct VariantCurve {
  std::string variant;
  std::vector<double> seconds;
  std::vector<double> mean_r_mm;
  std::vector<double> sd_r_mm;
};
std::vector<VariantCurve> readExperimentCurves(const std::filesystem::path& out);

}  // namespace bullseye::pipeline
