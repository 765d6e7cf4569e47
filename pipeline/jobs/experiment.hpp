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
// goal sampling and connections (issue 15) that override the case's
// planner.goal_sampling and planner.direct_connections.
struct ExperimentVariant {
  std::string name;  // "rrt-funnel", "rrt-sampling", "aorrt-funnel", "rrt-funnel-potential"...
  PlannerKind planner = PlannerKind::Rrt;
  EvaluatorKind evaluator = EvaluatorKind::Funnel;
  std::optional<GoalSampling> goal_sampling;  // unset: the case's
  std::optional<bool> direct_connections;     // unset: the case's
  std::optional<RegionMode> region;           // unset: the case's
};
// "rrt-funnel,aorrt-sampling,rrt-funnel-potential,rrt-funnel-uniform-tree" -> variants
// (<planner>-<evaluator>[-<goal sampling>][-<connections>][-<region>], connections
// "direct" or "tree", region "single" or "union"); throws InputError naming a bad one.
std::vector<ExperimentVariant> parseExperimentVariants(const std::string& list);

// The K-th of N disjoint parts of the (variant, target, run) grid (issue 17): job j
// of the grid, in variant, target, run order, belongs to part j mod N + 1.
struct ExperimentShard {
  int index = 1;  // K, 1 .. count
  int count = 1;  // N
};
// "2/4" -> {2, 4}; throws InputError naming --shard unless 1 <= K <= N <= 10000.
ExperimentShard parseExperimentShard(const std::string& text);

struct ExperimentOptions {
  int random_targets = 0;  // > 0: that many random targets (>= 1 mm from obstacles); 0: the case's
  std::uint64_t target_seed = 1;
  int runs = 3;
  double budget_s = 10.0;  // per run
  // > 0: each run stops after that many iterations instead of budget_s, so every run,
  // and runs.csv (whose grid is then in iterations), is the same on every machine.
  long max_iterations = 0;
  // The paper's four: uniform goal sampling, the trees' connections only.
  std::vector<ExperimentVariant> variants = parseExperimentVariants(
      "rrt-funnel-uniform-tree,rrt-sampling-uniform-tree,aorrt-funnel-uniform-tree,aorrt-sampling-"
      "uniform-tree");
  std::uint64_t seed = 1;
  int threads = 0;                      // runs at once; 0 = all cores
  int time_points = 21;                 // the common grid of runs.csv, 0 .. budget
  ExperimentShard shard;                // the part of the grid to run
  EnvironmentBuildOptions environment;  // the cache, threads of the distance transform
  // Also the largest ceiling of any start region anywhere on the wall, per target
  // (largestStartRegionCeiling: seconds per target on Med-RAD, so asked for).
  bool largest_region_ceiling = false;
  // A probe of what the largest ceiling promises (issue 33): each run's goals are only
  // the wall within that ceiling's radius of its centre, so every plan starts where
  // the largest start region could lie. Implies largest_region_ceiling; a target
  // without such a centre is planned as usual (its record says so).
  bool aim_at_largest_ceiling = false;
};

// Reproduces the paper's section V experiment on a case: every variant on every
// target for every run, with independent seeds (the same for all variants of a
// target and run), parallel over runs. Writes into `out`:
//   experiment.json what was run: case, targets, setup and its key, options and the
//                   shard (for merge)
//   runs/<variant>__<target>__<run>.json   one finished run each (resume: kept runs are not redone)
//   runs.csv      variant,target,run,time_s,best_r_mm on the common time grid
//                 (variant,target,run,iteration,best_r_mm with max_iterations)
//   summary.csv   per variant: mean and sd over targets of the per-target mean best R
//                 at the budget, success rate, median time to first plan, plans per second
//   summary.md    the same as a table, with the ratios of the mean best R (funnel /
//                 sampling, potential / uniform, each variant / the paper's search
//                 when those variants ran) and the paper's numbers beside it
// A shard (count > 1) writes experiment.json and its own runs only; mergeExperiments
// makes the rest. Returns the number of runs it had to do (0 when everything was
// there already).
// A run's record is kept only when it is whole and was made by the same setup
// (every anatomy input byte and bullseye's build, the needle, the margin, the case's
// planning options, the budget), variant, target position and seed; any other is run
// again, and `note` says how many were.
using ExperimentProgress =
    std::function<void(std::size_t done, std::size_t total, const std::string& label)>;
using ExperimentNote = std::function<void(const std::string& message)>;
std::size_t runExperiment(const CaseFile& case_file, const ExperimentOptions& options,
                          const std::filesystem::path& out, const ExperimentProgress& progress = {},
                          const ExperimentNote& note = {});

// Combines the shards of one experiment (every part of the same grid, each once,
// each finished) into `out` as an unsharded experiment writes it: experiment.json,
// runs/, runs.csv, summary.csv, summary.md; with max_iterations, runs.csv is byte for
// byte the unsharded one. Throws InputError naming the shard folder and what is
// missing or differs. Returns the number of runs merged.
std::size_t mergeExperiments(const std::vector<std::filesystem::path>& shards,
                             const std::filesystem::path& out);

// The mean best-R curve of each variant over the time grid, from `out/runs.csv`
// data already in memory: (seconds, mean R) pairs per variant, plus (seconds, sd).
struct VariantCurve {
  std::string variant;
  std::vector<double> seconds;
  std::vector<double> mean_r_mm;
  std::vector<double> sd_r_mm;
};
std::vector<VariantCurve> readExperimentCurves(const std::filesystem::path& out);
// Whether `out/runs.csv`'s grid is in iterations (max_iterations) rather than seconds.
bool experimentGridIsIterations(const std::filesystem::path& out);

}  // namespace bullseye::pipeline
