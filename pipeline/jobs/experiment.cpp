#include "jobs/experiment.hpp"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "env/wall_potential.hpp"
#include "errors.hpp"
#include "formats/staged_output.hpp"
#include "ingest/environment_cache.hpp"
#include "jobs/experiment_grid.hpp"
#include "jobs/experiment_merge.hpp"
#include "jobs/experiment_records.hpp"
#include "jobs/experiment_summary.hpp"
#include "parallel_for.hpp"
#include "robustness/start_region_ceiling.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace experiment_detail;

namespace {

void requireRunnableOptions(const ExperimentOptions& options) {
  if (options.runs < 1)
    throw InputError("--runs must be at least 1");
  if (!(options.budget_s > 0.0))
    throw InputError("--budget must be positive");
  if (options.max_iterations < 0)
    throw InputError("--iterations must be at least 1");
  if (options.shard.index < 1 || options.shard.index > options.shard.count)
    throw InputError("--shard: " + std::to_string(options.shard.index) + "/" +
                     std::to_string(options.shard.count) + " is not K/N with 1 <= K <= N");
}

// The case's own targets, or random ones as in the paper.
CaseFile experimentCase(const CaseFile& case_file, const ExperimentOptions& options) {
  CaseFile c = case_file;
  if (options.random_targets > 0) {
    TargetSpec random;
    random.kind = TargetSpec::Kind::Random;
    random.key = "--targets";
    random.count = options.random_targets;
    random.seed = options.target_seed;
    random.min_clearance_mm = 1.0;  // as in the paper
    random.name_prefix = "random";
    c.targets = {random};
  }
  return c;
}

// The case's planning options (goal bias, step, insertion angle, funnel...), with
// the variant's planner, evaluator, goal sampling, connections and region.
PlanJobOptions variantOptions(const PlanJobOptions& case_options,
                              const ExperimentVariant& variant) {
  PlanJobOptions o = case_options;
  o.planner = variant.planner;
  o.evaluator = variant.evaluator;
  if (variant.goal_sampling)
    o.planner_options.goal_sampling = *variant.goal_sampling;
  if (variant.direct_connections)
    o.planner_options.direct_connections = *variant.direct_connections;
  if (variant.region)
    o.region.mode = *variant.region;
  return o;
}

TargetSearchResult searchOnce(const std::shared_ptr<const Environment>& env, const Target& target,
                              const PlanJobOptions& variant_options,
                              const std::shared_ptr<const std::vector<double>>& potential,
                              std::uint64_t seed, const ExperimentOptions& options,
                              const TargetBounds& bounds) {
  PlanJobOptions o = variant_options;
  o.budget_s = options.budget_s;
  PlannerOptions planner_options = o.planner_options;
  planner_options.seed = seed;
  PlanningProblem problem{env, target.ras, o.evaluation.surface.insertion, {}, potential};
  if (options.aim_at_largest_ceiling)
    problem.goal_triangles = bounds.aimed_triangles;
  auto planner = makePlanner(o.planner, problem, planner_options);
  auto evaluator = makeEvaluator(o, env, target.ras, planner_options);
  const std::optional<SearchRegion> region = searchRegionFor(o, *env);
  return runAnytimeSearch(*planner, *evaluator,
                          byIteration(options) ? Termination::iterations(options.max_iterations)
                                               : Termination::after(options.budget_s),
                          {}, region ? &*region : nullptr);
}

// Each run writes its record as soon as it ends, so an interrupted experiment
// keeps every run it finished.
void runPendingJobs(const std::vector<Job>& pending, const BuiltEnvironment& built,
                    const PlanJobOptions& case_options, const ExperimentOptions& options,
                    const std::string& setup_key, const RunFiles& files,
                    const ExperimentProgress& progress) {
  if (pending.empty())
    return;
  const std::shared_ptr<const Environment> env(&built.environment, [](const Environment*) {});
  std::vector<PlanJobOptions> variant_options;
  bool potential_needed = false;
  for (const ExperimentVariant& variant : options.variants) {
    variant_options.push_back(variantOptions(case_options, variant));
    potential_needed = potential_needed || variant_options.back().planner_options.goal_sampling ==
                                               GoalSampling::Potential;
  }
  // Shared by every run: the wall's potential and each target's ceilings.
  const std::shared_ptr<const std::vector<double>> potential =
      potential_needed
          ? std::make_shared<const std::vector<double>>(wallPotential(*env, options.threads))
          : nullptr;
  std::vector<TargetBounds> bounds(built.targets.size());
  parallelFor(bounds.size(), options.threads, [&](std::size_t t) {
    bounds[t].ceiling_mm = targetCeiling(*env, built.targets[t].ras).ceiling_mm;
    if ((options.largest_region_ceiling || options.aim_at_largest_ceiling) && env->surface) {
      const LargestStartRegionCeiling largest = largestStartRegionCeiling(
          *env->surface, built.targets[t].ras, env->needle,
          case_options.evaluation.surface.insertion, ceilingObstaclesOf(*env));
      if (options.aim_at_largest_ceiling && largest.centres > 0 &&
          std::isfinite(largest.ceiling.radius_mm))
        bounds[t].aimed_triangles =
            env->surface->trianglesWithin(largest.centre, largest.ceiling.radius_mm);
      bounds[t].largest_region_ceiling = largest;
    }
  });
  std::atomic<std::size_t> done{0};
  std::mutex mutex;
  parallelFor(pending.size(), options.threads, [&](std::size_t k) {
    const Job& j = pending[k];
    const ExperimentVariant& variant = options.variants[j.variant];
    const PlanJobOptions& o = variant_options[j.variant];
    const Target& target = built.targets[j.target];
    const std::uint64_t seed = runSeed(options.seed, j);
    TargetSearchResult result =
        searchOnce(env, target, o, potential, seed, options, bounds[j.target]);
    finishSearch(result, *env, o);
    const json record =
        runRecord(j, variant, target, o, seed, options, setup_key, result, *env, bounds[j.target]);
    writeFileAtomically(files.of(j), record.dump() + "\n");
    const std::size_t count = ++done;
    if (progress) {
      const std::lock_guard<std::mutex> lock(mutex);
      progress(count, pending.size(),
               variant.name + " " + target.name + " run " + std::to_string(j.run) + ": R " +
                   fixed(result.best_radius_mm) + " mm, " + std::to_string(result.plans_found) +
                   " plans");
    }
  });
}

}  // namespace

std::size_t runExperiment(const CaseFile& case_file, const ExperimentOptions& options,
                          const fs::path& out, const ExperimentProgress& progress,
                          const ExperimentNote& note) {
  requireRunnableOptions(options);
  const CaseFile c = experimentCase(case_file, options);
  const BuiltEnvironment built = buildEnvironment(c, options.environment);
  const json setup = experimentSetup(
      case_file,
      built.anatomy_key.empty() ? anatomyCacheKey(c, options.environment) : built.anatomy_key,
      options);
  const std::string setup_key = setupKey(setup);
  fs::create_directories(out / "runs");
  const RunFiles files = runFilesIn(out, options, built.targets);
  removePartialRecords(files.dir);
  writeExperimentManifest(out, experimentManifest(c.case_id, built.targets,
                                                  c.report.placement_tolerance_mm, options, setup));
  const PendingJobs pending =
      pendingJobs(shardJobs(everyJob(options, built.targets.size()), options.shard), files, options,
                  built.targets, setup_key);
  if (pending.of_another_setup > 0 && note) {
    note(std::to_string(pending.of_another_setup) + " runs in " + files.dir.string() +
         " were made with another setup, seed or target, or by an earlier bullseye, and are "
         "run again");
  }
  // The planning settings come from the case as given: only its targets are replaced.
  runPendingJobs(pending.jobs, built, withAimingAxes(planJobOptionsFromCase(case_file), built),
                 options, setup_key, files, progress);
  if (options.shard.count == 1) {
    writeSummaries(out, summarizeRuns(c.case_id, built.targets.size(), options,
                                      c.report.placement_tolerance_mm, files));
  }
  return pending.jobs.size();
}

}  // namespace bullseye::pipeline
