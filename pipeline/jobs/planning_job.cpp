#include "jobs/planning_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <mutex>
#include <stdexcept>

#include "env/wall_potential.hpp"
#include "errors.hpp"
#include "formats/file_names.hpp"
#include "formats/plan_json.hpp"
#include "formats/result_json.hpp"
#include "formats/results_document.hpp"
#include "geometry/random.hpp"
#include "jobs/path_report.hpp"
#include "jobs/route_report.hpp"
#include "parallel_for.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

PlanJobOptions planJobOptionsFromCase(const CaseFile& c) {
  PlanJobOptions o;
  for (const auto& [key, value] : c.planner)
    setPlanOption(o, key, value, caseName(c) + ": planner.");
  return o;
}

PlanJobOptions withAimingAxes(PlanJobOptions options, const BuiltEnvironment& built) {
  InsertionLimits& insertion = options.evaluation.surface.insertion;
  if (options.aiming_reference != AimingReference::ScopeAxis) {
    insertion.scope_axes.reset();
    return options;
  }
  if (!built.wall_routes)
    throw InputError(
        "planner.aiming_reference: scope_axis needs the airway tree, and the case's domain "
        "holds no airway lumen (segmentations.airways)");
  insertion.scope_axes = std::shared_ptr<const std::vector<Eigen::Vector3d>>(
      built.wall_routes, &built.wall_routes->axes);
  return options;
}

std::unique_ptr<RobustnessEvaluator> makeEvaluator(const PlanJobOptions& o,
                                                   const std::shared_ptr<const Environment>& env,
                                                   const Eigen::Vector3d& target,
                                                   const PlannerOptions& planner) {
  if (o.evaluator == EvaluatorKind::Funnel)
    return std::make_unique<FunnelEvaluator>(env, o.evaluation);
  SamplingEvaluationOptions sampling = o.sampling;
  sampling.search_budget_s = std::min(sampling.search_budget_s, o.budget_s);
  sampling.insertion = o.evaluation.surface.insertion;
  return std::make_unique<SamplingEvaluator>(env, target, o.planner, planner, sampling);
}

std::shared_ptr<const std::vector<double>> wallPotentialFor(const PlannerOptions& options,
                                                            const Environment& environment,
                                                            int threads) {
  if (options.goal_sampling != GoalSampling::Potential)
    return nullptr;
  return std::make_shared<const std::vector<double>>(wallPotential(environment, threads));
}

std::optional<SearchRegion> searchRegionFor(const PlanJobOptions& options,
                                            const Environment& environment) {
  if (options.evaluator != EvaluatorKind::Funnel)
    return std::nullopt;
  return SearchRegion{options.region, environment.surface.get(), options.evaluation.surface};
}

void finishSearch(TargetSearchResult& search, const Environment& environment,
                  const PlanJobOptions& options) {
  if (search.best_evaluation)
    addHeadingRobustness(*search.best_evaluation, environment,
                         options.evaluation.heading_errors_deg, options.evaluation);
  if (search.region_members && !search.region_members->empty())
    search.start_region = findStartRegion(*search.region_members, environment, options.evaluation,
                                          options.evaluation.heading_errors_deg);
  search.region_members.reset();
}

std::vector<TargetOutcome> planTargets(const BuiltEnvironment& built,
                                       const PlanJobOptions& requested,
                                       const TargetProgress& progress) {
  const PlanJobOptions options = withAimingAxes(requested, built);
  // The planners share one immutable environment; it outlives every worker.
  const std::shared_ptr<const Environment> env(&built.environment, [](const Environment*) {});
  if (options.evaluator == EvaluatorKind::Sampling &&
      options.evaluation.scored_heading_error_deg > 0.0)
    throw InputError("planner.heading_tolerance_deg: needs the funnel evaluator (got " +
                     planOptionsJson(options)["heading_tolerance_deg"].dump() +
                     " with evaluator sampling)");
  std::vector<TargetOutcome> outcomes(built.targets.size());
  const auto potential =
      wallPotentialFor(options.planner_options, built.environment, options.threads);
  std::mutex progress_mutex;
  parallelFor(outcomes.size(), options.threads, [&](std::size_t i) {
    const Target& target = built.targets[i];
    if (!target.unplannable_reason.empty()) {
      TargetSearchResult not_planned;
      not_planned.status = PlannerStatus::InvalidTarget;
      outcomes[i] = {target, std::move(not_planned)};
      return;
    }
    PlannerOptions planner_options = options.planner_options;
    planner_options.seed = Random::derive(options.seed, i);
    PlanningProblem problem{env, target.ras, options.evaluation.surface.insertion, {}, potential};
    auto planner = makePlanner(options.planner, problem, planner_options);
    auto evaluator = makeEvaluator(options, env, target.ras, planner_options);
    const long iterations =
        options.max_iterations > 0 ? options.max_iterations : std::numeric_limits<long>::max();
    const Termination termination = Termination::after(options.budget_s, iterations);
    SearchProgress report;
    if (progress) {
      report = [&, i](double seconds, long plans, double best) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(i, seconds, plans, best);
      };
    }
    const std::optional<SearchRegion> region = searchRegionFor(options, built.environment);
    TargetSearchResult search =
        runAnytimeSearch(*planner, *evaluator, termination, report, region ? &*region : nullptr);
    finishSearch(search, built.environment, options);
    outcomes[i] = {target, std::move(search)};
  });
  return outcomes;
}

json airwayWidthAtStartOrNull(const Environment& environment, const TargetSearchResult& search) {
  if (!search.best_plan)
    return json(nullptr);
  const double width = environment.surface->lumenWidth(search.best_plan->insertionPose().position);
  return std::isfinite(width) ? json(width) : json(nullptr);
}

json resultsJson(const CaseFile& case_file, const BuiltEnvironment& built,
                 const PlanJobOptions& options, const std::vector<TargetOutcome>& outcomes,
                 const LibraryVersions& libraries) {
  const NeedleParameters& needle = built.environment.needle;
  // Each target's record on its own thread, as the targets are planned: the path
  // risks (a distance query per structure around the plan) are 0.1-0.2 s a target
  // on a Med-RAD lung. The records are put in target order whatever the threads.
  std::vector<json> records(outcomes.size());
  std::vector<std::string> names;
  for (const TargetOutcome& o : outcomes)
    names.push_back(o.target.name);
  const std::vector<std::string> stems = uniqueFileStems(names);
  double tree_seconds = 0.0;  // 0 when the tree came from the cache
  for (const StageRecord& stage : built.stages)
    if (stage.name == "airway tree")
      tree_seconds = stage.seconds;
  parallelFor(outcomes.size(), options.threads, [&](std::size_t index) {
    const TargetOutcome& o = outcomes[index];
    json t = searchToJson(o.search, needle, o.target.ras);
    t["name"] = o.target.name;
    t["target_ras"] = toJson(o.target.ras);
    const std::optional<StartRegion>& region = o.search.start_region;
    t["start_region"] = region
                            ? startRegionToJson(*region, needle, o.target.ras,
                                                regionPlanFiles(stems[index], region->plans.size()))
                            : json(nullptr);
    t["target_source"] = o.target.source;
    t["target_clearance_mm"] = o.target.clearance_mm;
    t["target_problem"] =
        o.target.unplannable_reason.empty() ? json(nullptr) : json(o.target.unplannable_reason);
    t["insertion_airway_width_mm"] = airwayWidthAtStartOrNull(built.environment, o.search);
    const double pleura = targetPleuraDistance(built, o.target.ras);
    t["target_pleura_distance_mm"] = std::isfinite(pleura) ? json(pleura) : json(nullptr);
    const std::string lobe = lobeNameAt(built, o.target.ras);
    t["target_lobe"] = lobe.empty() ? json(nullptr) : json(lobe);
    t["path"] = pathRisksJson(case_file, built, o.search);
    t["route"] = routeJson(built, case_file, o.search);
    const TargetCeiling ceiling = targetCeiling(built.environment, o.target.ras);
    t["ceiling_mm"] = ceiling.triangle >= 0 ? json(ceiling.ceiling_mm) : json(nullptr);
    t["insertion_potential_mm"] =
        o.search.best_plan
            ? json(pointPotential(built.environment, o.search.best_plan->insertionPose().position))
            : json(nullptr);
    t["radius_over_ceiling"] = o.search.best_plan && ceiling.ceiling_mm > 0.0
                                   ? json(o.search.best_radius_mm / ceiling.ceiling_mm)
                                   : json(nullptr);
    records[index] = std::move(t);
  });
  json targets = json::array();
  for (json& t : records)
    targets.push_back(std::move(t));
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  json results = {
      {"format", kResultsFormat},
      {"coordinate_system", "RAS"},
      {"units", "mm"},
      {"research_use_only", true},
      {"case_id", case_file.case_id},
      {"case_file", std::filesystem::absolute(case_file.source).string()},
      {"created_utc", stamp},
      {"software", softwareJson(libraries)},
      {"options", planOptionsJson(options)},
      {"needle",
       {{"r_min_mm", needle.min_radius_mm},
        {"max_length_mm", needle.max_length_mm},
        {"diameter_mm", needle.diameter_mm}}},
      {"safety_margin_mm", built.environment.safety_margin_mm},
      {"environment",
       {{"clearance", built.environment.clearance->name()},
        {"resolution_mm", built.environment.clearance->resolution()},
        {"surface_triangles", built.surface.triangles},
        {"surface_area_mm2", built.surface.area_mm2},
        {"bronchoscope_outer_diameter_mm", built.surface.scope_outer_diameter_mm > 0.0
                                               ? json(built.surface.scope_outer_diameter_mm)
                                               : json(nullptr)},
        {"surface_area_before_bronchoscope_mm2", built.surface.area_before_scope_mm2},
        {"surface_open_edges", built.surface.open_edges},
        {"obstacle_volume_ml", built.obstacle_volume_ml},
        {"lung_from", case_file.lung ? "segmentations.lung" : "segmentations.lobes"},
        {"lobes", lobesJson(built.lobes)},
        {"airway_tree",
         built.airway_tree ? airwayTreeJson(*built.airway_tree, tree_seconds) : json(nullptr)},
        {"min_vessel_diameter_mm", case_file.obstacles.min_vessel_diameter_mm},
        {"obstacle_voxel_model", toString(case_file.obstacles.voxel_model)},
        {"ingest_seconds", built.total_seconds},
        {"cache", toString(built.cache.outcome)}}},
      {"placement_tolerance_mm", case_file.report.placement_tolerance_mm},
      {"warning_thresholds", warningThresholdsJson(case_file.report)},
      {"targets", targets}};
  summarizeTargets(results);
  return results;
}

void summarizeTargets(json& results) {
  const double tolerance = results.at("placement_tolerance_mm").get<double>();
  int planned = 0;
  int reaching = 0;
  for (json& t : results.at("targets")) {
    const bool has_plan = t.contains("plan") && t["plan"].is_object();
    const bool reaches = has_plan && t.value("best_radius_mm", 0.0) >= tolerance;
    t["reaches_placement_tolerance"] = reaches;
    planned += has_plan ? 1 : 0;
    reaching += reaches ? 1 : 0;
  }
  addWarnings(results);
  std::size_t warned = 0;
  for (const json& t : results["targets"])
    warned += t["warnings"].empty() ? 0 : 1;
  results["summary"] = {{"targets", results["targets"].size()},
                        {"planned", planned},
                        {"reaching_placement_tolerance", reaching},
                        {"with_warnings", warned}};
}

int writePlanFiles(const std::filesystem::path& folder, const BuiltEnvironment& environment,
                   const std::vector<TargetOutcome>& outcomes) {
  std::vector<std::string> names;
  for (const auto& outcome : outcomes)
    names.push_back(outcome.target.name);
  const std::vector<std::string> stems = uniqueFileStems(names);
  std::filesystem::create_directories(folder / "plans");
  int unplanned = 0;
  for (std::size_t t = 0; t < outcomes.size(); ++t) {
    if (!outcomes[t].search.best_plan) {
      ++unplanned;
      continue;
    }
    writePlanFile(
        folder / "plans" / (stems[t] + ".plan.json"),
        {environment.environment.needle, outcomes[t].target.ras, *outcomes[t].search.best_plan});
    if (const std::optional<StartRegion>& region = outcomes[t].search.start_region) {
      const std::vector<std::string> files = regionPlanFiles(stems[t], region->plans.size());
      std::filesystem::create_directories(folder / "plans" / "region");
      for (std::size_t k = 0; k < files.size(); ++k)
        writePlanFile(folder / files[k],
                      {environment.environment.needle, outcomes[t].target.ras, region->plans[k]});
    }
  }
  return unplanned;
}

}  // namespace bullseye::pipeline
