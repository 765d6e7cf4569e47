#include "planning_job.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <mutex>
#include <stdexcept>

#include "errors.hpp"
#include "geometry/random.hpp"
#include "parallel_for.hpp"
#include "plan_json.hpp"
#include "result_json.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

EvaluatorKind parseEvaluatorKind(const std::string& name) {
  if (name == "funnel")
    return EvaluatorKind::Funnel;
  if (name == "sampling")
    return EvaluatorKind::Sampling;
  throw InputError("unknown evaluator '" + name + "' (expected funnel or sampling)");
}

std::string toString(EvaluatorKind kind) {
  return kind == EvaluatorKind::Funnel ? "funnel" : "sampling";
}

namespace {

double parseNumber(const CaseFile& c, const std::string& key, const std::string& text, double lo,
                   double hi) {
  const std::string where = c.source.string() + ": planner." + key;
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw InputError(where + ": expected a number, got '" + text + "'");
  }
  if (used != text.size())
    throw InputError(where + ": expected a number, got '" + text + "'");
  if (!(value >= lo && value <= hi)) {
    throw InputError(where + ": " + text + " is out of range [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  }
  return value;
}

}  // namespace

PlanJobOptions planJobOptionsFromCase(const CaseFile& c) {
  PlanJobOptions o;
  for (const auto& [key, value] : c.planner) {
    const std::string where = c.source.string() + ": planner." + key;
    try {
      if (key == "algorithm") {
        o.planner = parsePlannerKind(value);
      } else if (key == "evaluator") {
        o.evaluator = parseEvaluatorKind(value);
      } else if (key == "budget_s") {
        o.budget_s = parseNumber(c, key, value, 0.0, 86400.0);
      } else if (key == "iterations") {
        o.max_iterations = static_cast<long>(parseNumber(c, key, value, 0.0, 1e12));
      } else if (key == "seed") {
        o.seed = static_cast<std::uint64_t>(parseNumber(c, key, value, 0.0, 1.8e19));
      } else if (key == "threads") {
        o.threads = static_cast<int>(parseNumber(c, key, value, 0.0, 256.0));
      } else if (key == "new_tree_probability") {
        o.planner_options.new_tree_probability = parseNumber(c, key, value, 0.0, 1.0);
      } else if (key == "goal_bias") {
        o.planner_options.goal_bias = parseNumber(c, key, value, 0.0, 1.0);
      } else if (key == "max_step_mm") {
        o.planner_options.max_step_mm = parseNumber(c, key, value, 0.1, 100.0);
      } else if (key == "max_insertion_angle_deg") {
        o.evaluation.surface.max_insertion_angle_deg = parseNumber(c, key, value, 1.0, 90.0);
      } else if (key == "extension_mm") {
        o.evaluation.funnel.extension_mm = parseNumber(c, key, value, 0.0, 100.0);
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(where + ": " + e.what());
    }
  }
  return o;
}

std::unique_ptr<RobustnessEvaluator> makeEvaluator(const PlanJobOptions& o,
                                                   const std::shared_ptr<const Environment>& env,
                                                   const Eigen::Vector3d& target,
                                                   const PlannerOptions& planner) {
  if (o.evaluator == EvaluatorKind::Funnel)
    return std::make_unique<FunnelEvaluator>(env, o.evaluation);
  SamplingEvaluationOptions sampling = o.sampling;
  sampling.search_budget_s = std::min(sampling.search_budget_s, o.budget_s);
  sampling.max_insertion_angle_deg = o.evaluation.surface.max_insertion_angle_deg;
  return std::make_unique<SamplingEvaluator>(env, target, o.planner, planner, sampling);
}

std::vector<TargetOutcome> planTargets(const BuiltEnvironment& built, const PlanJobOptions& options,
                                       const TargetProgress& progress) {
  // The planners share one immutable environment; it outlives every worker.
  const std::shared_ptr<const Environment> env(&built.environment, [](const Environment*) {});
  std::vector<TargetOutcome> outcomes(built.targets.size());
  std::mutex progress_mutex;
  parallelFor(outcomes.size(), options.threads, [&](std::size_t i) {
    const Target& target = built.targets[i];
    PlannerOptions planner_options = options.planner_options;
    planner_options.seed = Random::derive(options.seed, i);
    PlanningProblem problem{
        env, target.ras, options.evaluation.surface.max_insertion_angle_deg, {}};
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
    outcomes[i] = {target, runAnytimeSearch(*planner, *evaluator, termination, report)};
  });
  return outcomes;
}

json optionsJson(const PlanJobOptions& o) {
  return {{"planner", toString(o.planner)},
          {"evaluator", toString(o.evaluator)},
          {"budget_s", o.budget_s},
          {"iterations", o.max_iterations},
          {"seed", o.seed},
          {"threads", o.threads},
          {"goal_bias", o.planner_options.goal_bias},
          {"new_tree_probability", o.planner_options.new_tree_probability},
          {"max_step_mm", o.planner_options.max_step_mm},
          {"max_insertion_angle_deg", o.evaluation.surface.max_insertion_angle_deg},
          {"extension_mm", o.evaluation.funnel.extension_mm},
          {"funnel_step_mm", o.evaluation.funnel.step_mm}};
}

json resultsJson(const CaseFile& case_file, const BuiltEnvironment& built,
                 const PlanJobOptions& options, const std::vector<TargetOutcome>& outcomes) {
  const NeedleParameters& needle = built.environment.needle;
  json targets = json::array();
  for (const TargetOutcome& o : outcomes) {
    json t = searchToJson(o.search, needle, o.target.ras);
    t["name"] = o.target.name;
    t["target_ras"] = toJson(o.target.ras);
    t["target_source"] = o.target.source;
    t["target_clearance_mm"] = o.target.clearance_mm;
    targets.push_back(std::move(t));
  }
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"format", "bullseye-results/1"},
          {"coordinate_system", "RAS"},
          {"units", "mm"},
          {"research_use_only", true},
          {"case_id", case_file.case_id},
          {"case_file", std::filesystem::absolute(case_file.source).string()},
          {"created_utc", stamp},
          {"software", softwareJson()},
          {"options", optionsJson(options)},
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
            {"surface_open_edges", built.surface.open_edges},
            {"obstacle_volume_ml", built.obstacle_volume_ml},
            {"min_vessel_diameter_mm", case_file.obstacles.min_vessel_diameter_mm},
            {"ingest_seconds", built.total_seconds}}},
          {"targets", targets}};
}

}  // namespace bullseye::pipeline
