#include "jobs/experiment_records.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "env/wall_potential.hpp"
#include "errors.hpp"
#include "formats/file_names.hpp"
#include "formats/plan_json.hpp"
#include "formats/plan_options.hpp"
#include "geometry/angles.hpp"
#include "sha256.hpp"

namespace bullseye::pipeline::experiment_detail {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool isOneStraightSection(const Plan& plan) {
  return plan.sections().size() == 1 && plan.sections().front().isStraight();
}

json bestStartClearanceOrNull(const Environment& env, const TargetSearchResult& result) {
  if (!result.best_plan)
    return json(nullptr);
  return json(env.clearance->clearance(result.best_plan->insertionPose().position));
}

}  // namespace

RunFiles runFiles(const fs::path& out, std::vector<std::string> variant_names,
                  const std::vector<std::string>& target_names) {
  return {out / "runs", std::move(variant_names), uniqueFileStems(target_names)};
}

RunFiles runFilesIn(const fs::path& out, const ExperimentOptions& options,
                    const std::vector<Target>& targets) {
  std::vector<std::string> variant_names;
  for (const ExperimentVariant& variant : options.variants)
    variant_names.push_back(variant.name);
  std::vector<std::string> target_names;
  for (const Target& target : targets)
    target_names.push_back(target.name);
  return runFiles(out, std::move(variant_names), target_names);
}

void removePartialRecords(const fs::path& runs_dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runs_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".json.partial-") != std::string::npos)
      fs::remove(entry.path(), ec);
  }
}

std::string recordProblem(const fs::path& file, const ExpectedRecord& expected) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return "missing";
  json r;
  try {
    r = readJsonFile(file);
  } catch (const InputError& e) {
    return std::string("damaged (") + e.what() + ")";
  }
  if (!r.is_object())
    return "damaged (not a JSON object)";
  const auto damaged = [](const std::string& key, const char* what) {
    return "damaged (" + key + ": " + what + ")";
  };
  if (!r.contains("setup_key"))
    return "made by an earlier bullseye (no setup key)";
  for (const char* key : {"variant", "target", "setup_key"})
    if (!r.contains(key) || !r[key].is_string())
      return damaged(key, "missing or not a string");
  for (const char* key : {"best_radius_mm", "seconds", "budget_s"})
    if (!r.contains(key) || !r[key].is_number())
      return damaged(key, "missing or not a number");
  for (const char* key : {"plans_found", "max_iterations"})
    if (!r.contains(key) || !r[key].is_number_integer())
      return damaged(key, "missing or not an integer");
  if (!r.contains("seed") || !r["seed"].is_number_unsigned())
    return damaged("seed", "missing or not an unsigned integer");
  if (!r.contains("first_plan_seconds") ||
      !(r["first_plan_seconds"].is_number() || r["first_plan_seconds"].is_null()))
    return damaged("first_plan_seconds", "missing or neither a number nor null");
  if (r.contains("ceiling_mm") && !r["ceiling_mm"].is_number())
    return damaged("ceiling_mm", "not a number");
  if (r.contains("best_plan_straight") && !r["best_plan_straight"].is_boolean())
    return damaged("best_plan_straight", "not true or false");
  if (r.contains("heading_radius_mm")) {
    const json& heading = r["heading_radius_mm"];
    bool pairs = heading.is_array();
    for (const json& pair : pairs ? heading : json::array())
      pairs = pairs && pair.is_array() && pair.size() == 2 && pair[0].is_number() &&
              pair[1].is_number();
    if (!pairs)
      return damaged("heading_radius_mm", "not a list of [degrees, mm] pairs");
  }
  if (!r.contains("history") || !r["history"].is_array())
    return damaged("history", "missing or not an array");
  for (const json& point : r["history"]) {
    if (!point.is_array() || point.size() != 3 ||
        !std::all_of(point.begin(), point.end(), [](const json& x) { return x.is_number(); }))
      return damaged("history", "a point is not [seconds, R, iteration]");
  }
  if (r["setup_key"] != expected.setup_key)
    return "made with another setup (anatomy, bullseye build, needle, margin, planning "
           "options, budget or iterations)";
  if (r["variant"] != expected.variant || r["target"] != expected.target ||
      r.value("target_ras", json(nullptr)) != expected.target_ras ||
      r["seed"].get<std::uint64_t>() != expected.seed)
    return "of another variant, target, target position or seed";
  return "";
}

ExpectedRecord expectedRecord(const Job& j, const ExperimentOptions& options,
                              const std::vector<std::string>& target_names,
                              const std::vector<json>& target_ras, const std::string& setup_key) {
  return {options.variants[j.variant].name, target_names[j.target], target_ras[j.target],
          runSeed(options.seed, j), setup_key};
}

PendingJobs pendingJobs(const std::vector<Job>& jobs, const RunFiles& files,
                        const ExperimentOptions& options, const std::vector<Target>& targets,
                        const std::string& setup_key) {
  std::vector<std::string> names;
  std::vector<json> positions;
  for (const Target& target : targets) {
    names.push_back(target.name);
    positions.push_back(toJson(target.ras));
  }
  PendingJobs pending;
  for (const Job& j : jobs) {
    const std::string problem =
        recordProblem(files.of(j), expectedRecord(j, options, names, positions, setup_key));
    if (problem.empty())
      continue;
    pending.jobs.push_back(j);
    if (problem.rfind("made ", 0) == 0 || problem.rfind("of another", 0) == 0)
      ++pending.of_another_setup;
  }
  return pending;
}

json experimentSetup(const CaseFile& case_file, const std::string& anatomy_key,
                     const ExperimentOptions& options) {
  json planning = planOptionsJson(planJobOptionsFromCase(case_file));
  for (const char* per_run : {"budget_s", "iterations", "seed", "threads"})
    planning.erase(per_run);  // the experiment's own, or irrelevant to the result
  json setup = {{"anatomy_key", anatomy_key},
                {"needle",
                 {{"r_min_mm", case_file.needle.min_radius_mm},
                  {"max_length_mm", case_file.needle.max_length_mm},
                  {"diameter_mm", case_file.needle.diameter_mm}}},
                {"safety_margin_mm", case_file.obstacles.safety_margin_mm},
                {"planning", planning},
                {"budget_s", options.budget_s},
                {"max_iterations", options.max_iterations}};
  // Only when asked, so the records of every other experiment keep their key; a
  // resume that asks for it runs again the records made without it.
  if (options.largest_region_ceiling || options.aim_at_largest_ceiling)
    setup["largest_region_ceiling"] = true;
  if (options.aim_at_largest_ceiling)
    setup["aim_at_largest_ceiling"] = true;
  return setup;
}

std::string setupKey(const json& setup) {
  Sha256 hash;
  hash.update(setup.dump());
  return hash.hexDigest();
}

// The angle between the best plan's heading at p_1 and the aiming cone's axis there
// (the wall's normal, or the scope's arrival direction), degrees; null without a plan
// or an axis.
json bestStartAimingAngleOrNull(const Environment& env, const InsertionLimits& insertion,
                                const TargetSearchResult& result) {
  if (!result.best_plan)
    return json(nullptr);
  const Pose start = result.best_plan->insertionPose();
  const int triangle = env.surface->closestPoint(start.position).triangle;
  const Eigen::Vector3d axis = insertion.aimingAxis(triangle, env.surface->normal(triangle));
  if (!(axis.squaredNorm() > 0.0))
    return json(nullptr);
  return json(
      radiansToDegrees(std::acos(std::clamp(axis.normalized().dot(start.heading()), -1.0, 1.0))));
}

// Null when not asked for; its radius null where the turn bound does not hold. The
// lumen and the potential at its centre say what wall it is (env/wall_potential.hpp).
json largestRegionCeilingOrNull(const Environment& env, const TargetBounds& bounds) {
  if (!bounds.largest_region_ceiling)
    return nullptr;
  const LargestStartRegionCeiling& c = *bounds.largest_region_ceiling;
  const auto finiteOrNull = [](double value) {
    return std::isfinite(value) ? json(value) : json(nullptr);
  };
  const bool centred = c.centres > 0;
  return {{"radius_mm", finiteOrNull(c.ceiling.radius_mm)},
          {"limited_by", toString(c.ceiling.limited_by)},
          {"centre_ras", centred ? toJson(c.centre) : json(nullptr)},
          {"centre_lumen_mm",
           centred ? finiteOrNull(env.surface->lumenWidth(c.centre)) : json(nullptr)},
          {"centre_potential_mm", centred ? json(pointPotential(env, c.centre)) : json(nullptr)},
          {"centres", c.centres},
          {"aimed_triangles", bounds.aimed_triangles.size()},
          {"seconds", c.seconds}};
}

json runRecord(const Job& j, const ExperimentVariant& variant, const Target& target,
               const PlanJobOptions& variant_options, std::uint64_t seed,
               const ExperimentOptions& options, const std::string& setup_key,
               const TargetSearchResult& result, const Environment& env,
               const TargetBounds& bounds) {
  json history = json::array();
  for (const HistoryPoint& h : result.history)
    history.push_back({h.seconds, h.best_radius_mm, h.iteration});
  // R(alpha) of the plan kept, for the rings' heading errors (funnel evaluator).
  json heading = json::array();
  if (result.best_evaluation) {
    for (const HeadingRobustness& h : result.best_evaluation->heading)
      heading.push_back({h.heading_error_deg, h.radius.radius_mm});
  }
  // U* and R* of the plans the search kept, and R*(alpha) (funnel evaluator).
  json region = nullptr;
  if (result.start_region) {
    const StartRegion& u = *result.start_region;
    json region_heading = json::array();
    for (const StartRegion::Heading& h : u.heading)
      region_heading.push_back({h.heading_error_deg, h.region.radius.radius_mm});
    region = {
        {"radius_mm", u.region.radius.radius_mm},
        {"area_mm2", u.region.surface.valid_area_mm2},
        {"best_plan_area_mm2", result.best_evaluation
                                   ? json(result.best_evaluation->surface.valid_area_mm2)
                                   : json(nullptr)},
        {"plans", u.plans.size()},
        {"candidates", u.candidates},
        {"seconds", u.seconds},
        {"keep_seconds", u.keep_seconds},
        {"kept_bytes", u.kept_bytes},
        {"updates", result.region_updates},
        {"heading_radius_mm", region_heading},
        {"ceiling_mm",
         std::isfinite(u.ceiling.radius_mm) ? json(u.ceiling.radius_mm) : json(nullptr)},
        {"ceiling_limited_by", toString(u.ceiling.limited_by)},
        {"candidate_ceiling_mm",
         std::isfinite(u.candidate_ceiling_mm) ? json(u.candidate_ceiling_mm) : json(nullptr)}};
  }
  return {{"variant", variant.name},
          {"region_mode", toString(variant_options.region.mode)},
          {"goal_sampling", toString(variant_options.planner_options.goal_sampling)},
          {"aiming_reference", planOptionsJson(variant_options)["aiming_reference"]},
          {"direct_connections", variant_options.planner_options.direct_connections},
          {"target", target.name},
          {"target_ras", toJson(target.ras)},
          {"run", j.run},
          {"seed", seed},
          {"setup_key", setup_key},
          {"budget_s", options.budget_s},
          {"max_iterations", options.max_iterations},
          {"status", toString(result.status)},
          {"plans_found", result.plans_found},
          {"skipped_plans", result.statistics.skipped_plans},
          {"direct_plans", result.statistics.direct_plans},
          // A direct connection: one straight section from the wall to the target.
          {"best_plan_straight", result.best_plan && isOneStraightSection(*result.best_plan)},
          {"iterations", result.statistics.iterations},
          {"first_plan_seconds",
           result.first_plan_seconds < 0.0 ? json(nullptr) : json(result.first_plan_seconds)},
          {"seconds", result.seconds},
          {"best_radius_mm", result.best_radius_mm},
          {"best_start_ras",
           result.best_plan ? toJson(result.best_plan->insertionPose().position) : json(nullptr)},
          // Both evaluators are capped by the clearance at the start point (the
          // sampling one by its eligible disc, the funnel by its first disc), so
          // it is kept to explain the numbers.
          {"best_start_clearance_mm", bestStartClearanceOrNull(env, result)},
          // On a bronchus the valid surface cannot reach around it farther than its
          // lumen allows, which caps the funnel's R too.
          {"best_start_lumen_mm", airwayWidthAtStartOrNull(env, result)},
          // What the anatomy offers this target at most (env/wall_potential.hpp).
          {"ceiling_mm", bounds.ceiling_mm},
          // What any start region anywhere on the wall can promise at most, whatever
          // its centre and plans (robustness/start_region_ceiling.hpp).
          {"largest_region_ceiling", largestRegionCeilingOrNull(env, bounds)},
          // What the potential promised at the best start, to measure how far the
          // funnel's R may exceed it (BackwardForest::kPotentialOvershoot).
          {"best_start_potential_mm",
           result.best_plan ? json(pointPotential(env, result.best_plan->insertionPose().position))
                            : json(nullptr)},
          {"best_start_aiming_angle_deg",
           bestStartAimingAngleOrNull(env, variant_options.evaluation.surface.insertion, result)},
          {"heading_radius_mm", heading},
          {"start_region", region},
          {"history", history}};
}

}  // namespace bullseye::pipeline::experiment_detail
