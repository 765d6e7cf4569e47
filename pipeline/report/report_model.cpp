#include "report/report_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "errors.hpp"
#include "formats/results_document.hpp"
#include "geometry/angles.hpp"
#include "report/report.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

std::string fixed(double value, int digits) {
  if (!std::isfinite(value))
    return std::isinf(value) ? (value > 0 ? "inf" : "-inf") : "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  std::string text = buffer;
  if (text.find_first_not_of("-0.") == std::string::npos && text[0] == '-')
    text.erase(0, 1);  // no "-0.00"
  return text;
}

// A measured number with its precision, or a dash where the results have none.
std::string fixedOrDash(const std::optional<double>& value, int digits) {
  return value ? fixed(*value, digits) : "—";
}

std::string vector3(const Eigen::Vector3d& v, int digits) {
  return "(" + fixed(v.x(), digits) + ", " + fixed(v.y(), digits) + ", " + fixed(v.z(), digits) +
         ")";
}

std::string statusWords(const std::string& status) {
  if (status == "found")
    return "plan found";
  if (status.empty())
    return "unknown";
  std::string words = status;
  std::replace(words.begin(), words.end(), '_', ' ');
  return words;
}

// The per-target facts the summary and the detail share.
struct TargetFacts {
  const TargetRecord* target = nullptr;
  bool has_plan = false;
  bool has_evaluation = false;
  double radius = -std::numeric_limits<double>::infinity();
  const std::string& name() const { return target->name; }
};

json sectionRows(const Plan& plan, double& total_length, double& smallest_radius,
                 bool& any_curved) {
  json rows = json::array();
  total_length = 0.0;
  smallest_radius = std::numeric_limits<double>::infinity();
  any_curved = false;
  int i = 0;
  for (const Arc& arc : plan.sections()) {
    ++i;
    total_length += arc.length;
    std::string radius = "straight";
    if (!arc.isStraight()) {
      smallest_radius = std::min(smallest_radius, arc.radius);
      any_curved = true;
      radius = fixed(arc.radius, 1);
    }
    rows.push_back({{"index", std::to_string(i)},
                    {"start_ras", vector3(arc.start.position, 2)},
                    {"heading_ras", vector3(arc.start.heading(), 3)},
                    {"radius_mm", radius},
                    {"length_mm", fixed(arc.length, 2)},
                    {"gamma_deg", fixed(radiansToDegrees(arc.gamma), 1)}});
  }
  return rows;
}

struct ViewSpec {
  const char* key;
  const char* title;
};
constexpr ViewSpec kViews[] = {
    {"bullseye", "Bullseye view: valid insertion surface U around the planned start point"},
    {"region", "Start region of many plans: U* by the plan that certifies it, R* and R"},
    {"overview", "3D overview: airways, obstacles, plan and funnel"},
    {"slices", "CT slices through the target"},
    {"bronchoscopy",
     "Virtual bronchoscopy along the scope's route: each fork, then the exit point with U and "
     "the needle's heading (in route order, left to right, top to bottom)"},
    {"chart", "Convergence: best R over planning time"},
};

json imageList(const ReportImages& images, const std::string& target) {
  json list = json::array();
  std::vector<std::string> known;
  for (const ViewSpec& v : kViews) {
    known.emplace_back(v.key);
    const std::string* uri = images.find(target, v.key);
    list.push_back({{"title", v.title},
                    {"has_image", uri != nullptr},
                    {"data_uri", uri ? *uri : std::string()},
                    {"alt", std::string(v.key) + " view of " + target}});
  }
  const auto t = images.data_uris.find(target);
  if (t != images.data_uris.end()) {
    for (const auto& [view, uri] : t->second) {
      if (std::find(known.begin(), known.end(), view) != known.end())
        continue;
      list.push_back({{"title", view},
                      {"has_image", true},
                      {"data_uri", uri},
                      {"alt", view + " view of " + target}});
    }
  }
  return list;
}

// Strings as they are; anything else as its JSON text.
std::string valueText(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

std::string textOr(const std::string& text, const std::string& fallback) {
  return text.empty() ? fallback : text;
}

// Which case this is and which build of bullseye planned it.
void addCaseAndSoftware(json& model, const ResultsDocument& results) {
  model["case_id"] = textOr(results.case_id, "(no case id)");
  model["case_file"] = textOr(results.case_file, "n/a");
  model["created_utc"] = textOr(results.created_utc, "n/a");
  model["software_version"] = textOr(results.software.version, "unknown");
  model["software_commit"] = textOr(results.software.commit, "unknown");
  json libraries = json::array();
  for (const auto& [name, version] : results.software.libraries)
    libraries.push_back({{"name", name}, {"version", version}});
  model["has_libraries"] = !libraries.empty();
  model["libraries"] = std::move(libraries);
}

// The placement error to expect at hand-off: the case's, else the report's default.
double placementTolerance(const ResultsDocument& results, const ReportOptions& options) {
  return results.placement_tolerance_mm.value_or(options.placement_tolerance_mm);
}

// The needle, the planner settings and the thresholds the warnings use.
void addPlanningSettings(json& model, const ResultsDocument& results,
                         const ReportOptions& options) {
  const ResultsNeedle& needle = results.needle;
  model["needle"] = {{"r_min_mm", fixed(needle.r_min_mm.value_or(NAN), 1)},
                     {"max_length_mm", fixed(needle.max_length_mm.value_or(NAN), 1)},
                     {"diameter_mm", fixed(needle.diameter_mm.value_or(NAN), 2)},
                     {"safety_margin_mm", fixed(results.safety_margin_mm, 2)}};
  const bool cells = results.environment.obstacle_voxel_model == "cube";
  model["obstacle_model"] =
      cells ? "voxel cells (each obstacle voxel as its whole cell)" : "voxel centres (the paper's)";
  model["distances_to"] =
      cells ? "the nearest voxel cell, as a lower bound" : "the nearest voxel centre";
  json rows = json::array();
  if (results.options) {
    const json recorded = planOptionsJson(*results.options);
    for (const auto& [key, value] : recorded.items())
      rows.push_back({{"key", key}, {"value", valueText(value)}});
    model["planner"] = valueText(recorded["planner"]);
    model["evaluator"] = valueText(recorded["evaluator"]);
    model["budget_s"] = fixed(results.options->budget_s, 1);
    model["aiming_about_scope"] = results.options->aiming_reference == AimingReference::ScopeAxis;
    model["aiming_cone_deg"] =
        fixed(results.options->evaluation.surface.insertion.aiming_max_angle_deg, 0);
  } else {
    model["aiming_about_scope"] = false;
    model["planner"] = "n/a";
    model["evaluator"] = "n/a";
    model["budget_s"] = "n/a";
  }
  model["options"] = std::move(rows);
  model["thresholds"] = {{"placement_tolerance_mm", fixed(placementTolerance(results, options), 2)},
                         {"low_clearance_mm", fixed(options.low_clearance_mm, 2)}};
  // The path warnings' thresholds (results.json warning_thresholds; 0 is off).
  const ResultsWarningThresholds& path = results.warning_thresholds;
  std::string path_warnings;
  if (path.vessel_clearance_mm > 0.0)
    path_warnings += ", vessel clearance < " + fixed(path.vessel_clearance_mm, 1) + " mm";
  if (path.pleura_distance_mm > 0.0)
    path_warnings += ", target within " + fixed(path.pleura_distance_mm, 1) + " mm of the pleura";
  if (path.fissure_crossing)
    path_warnings += ", a fissure crossed";
  model["thresholds"]["path_warnings"] = path_warnings;
}

TargetFacts readTargetFacts(const TargetRecord& target) {
  TargetFacts f;
  f.target = &target;
  f.has_plan = target.plan.has_value();
  f.has_evaluation = target.evaluation.has_value();
  if (f.has_plan && f.has_evaluation)
    f.radius = target.evaluation->radius_mm;
  return f;
}

// The clinician reads the most robust plan first; targets without a plan come last, by name.
std::vector<TargetFacts> targetsMostRobustFirst(const std::vector<TargetRecord>& targets) {
  std::vector<TargetFacts> facts;
  for (const TargetRecord& t : targets)
    facts.push_back(readTargetFacts(t));
  std::stable_sort(facts.begin(), facts.end(), [](const TargetFacts& a, const TargetFacts& b) {
    if (a.has_plan != b.has_plan)
      return a.has_plan;
    if (a.has_plan && a.radius != b.radius)
      return a.radius > b.radius;
    return a.name() < b.name();
  });
  return facts;
}

// What the report derives from one target's plan and evaluation: its warnings, its
// summary row and its detail all read these same numbers.
struct TargetMeasures {
  json sections = json::array();
  double length_mm = 0.0;
  double smallest_radius_mm = 0.0;
  bool any_curved = false;
  std::optional<double> clearance_mm;
  bool plan_collides = false;
};

TargetMeasures measureTarget(const TargetFacts& f) {
  const TargetRecord& t = *f.target;
  TargetMeasures m;
  if (t.plan)
    m.sections = sectionRows(t.plan->plan, m.length_mm, m.smallest_radius_mm, m.any_curved);
  if (t.evaluation) {
    m.clearance_mm = t.evaluation->min_plan_clearance_mm;
    m.plan_collides = t.evaluation->plan_collides;
  }
  return m;
}

json targetWarnings(const TargetFacts& f, const TargetMeasures& m, double needle_radius_mm,
                    double tolerance_mm, const ReportOptions& options) {
  const TargetRecord& t = *f.target;
  json warnings = json::array();
  const auto warn = [&warnings](const std::string& message) {
    warnings.push_back({{"text", message}});
  };
  if (!f.has_plan && !t.target_problem.empty()) {
    warn("Not planned: " + t.target_problem +
         ". Check the target's position against the vessels, or plan it with another needle "
         "or safety margin.");
    return warnings;
  }
  if (!f.has_plan) {
    warn("No plan found (" + statusWords(t.status) +
         "): this target cannot be reached with these needle and planner settings in the time "
         "given.");
    return warnings;  // the plan's own warnings mean nothing without a plan
  }
  if (!f.has_evaluation) {
    warn("The plan was not scored: no robustness evaluation.");
  } else if (f.radius < tolerance_mm) {
    warn("Below the placement tolerance: R = " + fixed(f.radius, 2) + " mm is less than the " +
         fixed(tolerance_mm, 2) +
         " mm placement error to expect at hand-off; the needle must enter within R of the "
         "planned start point.");
  }
  if (m.clearance_mm && *m.clearance_mm < options.low_clearance_mm) {
    warn("Small clearance: the plan passes " + fixed(*m.clearance_mm, 2) +
         " mm from an obstacle (vessel or pleura), below " + fixed(options.low_clearance_mm, 2) +
         " mm.");
  }
  if (m.plan_collides) {
    warn("The plan comes closer to an obstacle than the needle radius (" +
         fixed(needle_radius_mm, 2) + " mm).");
  }
  // The path's own warnings (results.json targets[i].warnings); the placement
  // tolerance's is said above.
  for (const WarningRecord& w : t.warnings) {
    if (w.code != "below_placement_tolerance" && !w.reason.empty())
      warn(
          std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(w.reason[0])))) +
          w.reason.substr(1) + ".");
  }
  return warnings;
}

// The path's risks per structure (results.json targets[i].path), as the report's
// rows: clearance and where, or why there is none.
struct PathFacts {
  bool has_path = false;
  json clearances = json::array();
  std::string vessel_clearance_mm = "—";
  std::string fissure_crossings = "—";
  std::string fissure_crossings_where;
  std::string depth_mm = "—";
  std::string target_across_fissure = "—";
  std::string lobes;  // "enters lung tissue in X, target in Y", or "" without lobes
  bool fissures_from_lobes = false;
};

PathFacts pathFacts(const TargetRecord& target) {
  PathFacts p;
  if (!target.path)
    return p;
  const PathRecord& path = *target.path;
  p.has_path = true;
  for (const ClearanceRecord& c : path.clearances) {
    std::string value = "not segmented";
    std::string where = "—";
    if (c.clearance_mm) {
      value = fixed(*c.clearance_mm, 2);
      where = fixedOrDash(c.at_mm, 1);
    } else if (c.more_than_mm) {
      value = "> " + fixed(*c.more_than_mm, 1);
    }
    if (c.structure == "vessels")
      p.vessel_clearance_mm = value;
    std::string label = c.structure == "extra_obstacles" ? "extra obstacles"
                        : c.structure == "pleura"        ? "pleura (outside the lung)"
                                                         : c.structure;
    if (c.structure == "vessels" && c.min_diameter_mm.value_or(0.0) > 0.0)
      label = "vessels of " + fixed(*c.min_diameter_mm, 1) + " mm and wider";  // thinner: free
    p.clearances.push_back({{"structure", label},
                            {"clearance_mm", value},
                            {"at_mm", where},
                            {"obstacle", c.obstacle ? "yes" : "no"}});
  }
  if (path.fissures_segmented || path.fissures_from == "lobes") {
    p.fissure_crossings = std::to_string(path.fissure_crossings.size());
    for (const FissureCrossingRecord& c : path.fissure_crossings) {
      std::string where = fixed(c.at_mm, 1) + " mm from the insertion point";
      if (!c.from_lobe.empty() || !c.to_lobe.empty())
        where += ", from " + (c.from_lobe.empty() ? "?" : c.from_lobe) + " into " +
                 (c.to_lobe.empty() ? "?" : c.to_lobe);
      p.fissure_crossings_where += (p.fissure_crossings_where.empty() ? "" : "; ") + where;
    }
    p.fissures_from_lobes = path.fissures_from == "lobes";
  } else {
    p.fissure_crossings = "not segmented";
  }
  p.depth_mm = fixedOrDash(path.parenchyma_depth_mm, 1);
  if (path.target_across_fissure)
    p.target_across_fissure = *path.target_across_fissure ? "yes" : "no";
  if (!path.entry_lobe.empty() || !path.target_lobe.empty())
    p.lobes = "enters lung tissue in " + (path.entry_lobe.empty() ? "?" : path.entry_lobe) +
              ", target in " + (path.target_lobe.empty() ? "?" : path.target_lobe);
  return p;
}

json summaryRow(const TargetFacts& f, const TargetMeasures& m, const std::string& anchor,
                const json& warnings, double tolerance_mm) {
  const TargetRecord& t = *f.target;
  const std::string min_radius_text =
      !f.has_plan ? "—" : (m.any_curved ? fixed(m.smallest_radius_mm, 1) : "straight");
  const bool scored = f.has_evaluation && f.has_plan;
  const PathFacts path = pathFacts(t);
  return {{"name", f.name()},
          {"anchor", anchor},
          {"target_ras", vector3(t.target_ras, 1)},
          {"status", statusWords(t.status)},
          {"radius_mm", scored ? fixed(f.radius, 2) : "—"},
          {"reaches_tolerance", !scored ? "—" : (f.radius >= tolerance_mm ? "yes" : "no")},
          {"valid_area_mm2",
           fixedOrDash(t.evaluation ? t.evaluation->valid_area_mm2 : std::nullopt, 1)},
          {"length_mm", f.has_plan ? fixed(m.length_mm, 1) : "—"},
          {"min_radius_mm", min_radius_text},
          {"min_clearance_mm", fixedOrDash(m.clearance_mm, 2)},
          {"vessel_clearance_mm", path.vessel_clearance_mm},
          {"fissure_crossings", path.fissure_crossings},
          {"pleura_distance_mm", fixedOrDash(t.target_pleura_distance_mm, 1)},
          {"seconds", fixedOrDash(t.seconds, 1)},
          {"has_warnings", !warnings.empty()},
          {"warning_count", std::to_string(warnings.size())}};
}

json insertionFacts(const EvaluationRecord& e) {
  return {{"point_ras", vector3(e.insertion_point, 2)},
          {"direction_ras", vector3(e.insertion_direction, 4)},
          {"normal_ras", vector3(e.insertion_normal, 4)},
          {"angle_to_normal_deg", fixedOrDash(e.insertion_angle_deg, 1)},
          {"radius_limited_by", statusWords(e.radius_limited_by)},
          {"valid_triangles", std::to_string(e.valid_triangles.size())},
          {"funnel_radius_at_insertion_mm", fixedOrDash(e.funnel_radius_at_insertion_mm, 2)}};
}

// R(alpha) for each heading error evaluated, R itself first (alpha = 0).
json headingRows(const EvaluationRecord& e) {
  json rows = json::array();
  rows.push_back({{"heading_error_deg", "0"},
                  {"radius_mm", fixed(e.radius_mm, 2)},
                  {"valid_area_mm2", fixedOrDash(e.valid_area_mm2, 1)}});
  for (const HeadingRecord& h : e.heading)
    rows.push_back({{"heading_error_deg", fixed(h.heading_error_deg, 1)},
                    {"radius_mm", fixed(h.radius_mm, 2)},
                    {"valid_area_mm2", fixedOrDash(h.valid_area_mm2, 1)}});
  return rows;
}

// What bounds every start region about c (StartRegionCeiling), in words.
std::string wallCeilingReason(const std::string& limited_by) {
  if (limited_by == "faces_away")
    return "farther out the airway wall faces away from the target: no needle entering it can "
           "reach it";
  if (limited_by == "near_obstacle")
    return "farther out the airway wall lies nearer an obstacle than the needle may pass";
  if (limited_by == "open_edge")
    return "the airway wall model ends there";
  if (limited_by == "whole_component")
    return "the whole wall reached from the centre";
  return statusWords(limited_by);
}

// U* and R* (issue 33): the centre, R* and each R*(alpha), and every plan it names
// with its own R, its start and how many of U*'s triangles and pieces it certifies.
json regionFacts(const StartRegionRecord& r) {
  std::vector<int> certified(r.plans.size(), 0);
  for (const int k : r.surface.triangle_plans)
    ++certified[static_cast<std::size_t>(k)];
  for (const RegionPieceRecord& piece : r.surface.valid_pieces)
    ++certified[static_cast<std::size_t>(piece.plan)];
  json plans = json::array();
  for (std::size_t k = 0; k < r.plans.size(); ++k)
    plans.push_back({{"index", std::to_string(k)},
                     {"is_centre", static_cast<int>(k) == r.centre_plan},
                     {"radius_mm", fixed(r.plans[k].radius_mm, 2)},
                     {"start_ras", vector3(r.plans[k].insertion_point, 2)},
                     {"file", r.plans[k].file},
                     {"certified", std::to_string(certified[k])}});
  json heading = json::array();
  for (const RegionHeadingRecord& h : r.heading)
    heading.push_back({{"heading_error_deg", fixed(h.heading_error_deg, 1)},
                       {"radius_mm", fixed(h.surface.radius_mm, 2)},
                       {"valid_area_mm2", fixedOrDash(h.surface.valid_area_mm2, 1)}});
  return {{"radius_mm", fixed(r.surface.radius_mm, 2)},
          {"radius_limited_by", statusWords(r.surface.radius_limited_by)},
          {"valid_area_mm2", fixedOrDash(r.surface.valid_area_mm2, 1)},
          {"centre_ras", vector3(r.centre, 2)},
          {"centre_plan", std::to_string(r.centre_plan)},
          {"plan_count", std::to_string(r.plans.size())},
          {"centre_plan_own", r.surface.centre_plan_own},
          {"has_wall_ceiling", r.ceiling_mm.has_value()},
          {"wall_ceiling_mm", fixedOrDash(r.ceiling_mm, 2)},
          {"wall_ceiling_reason", wallCeilingReason(r.ceiling_limited_by)},
          {"heading", heading},
          {"plans", plans}};
}

// The summary row plus everything the target's own section shows.
json targetDetail(const json& row, const TargetFacts& f, const TargetMeasures& m,
                  const json& warnings, const ReportImages& images) {
  const TargetRecord& t = *f.target;
  json detail = row;
  detail["warnings"] = warnings;
  detail["has_plan"] = f.has_plan;
  detail["has_evaluation"] = f.has_evaluation;
  detail["sections"] = m.sections;
  detail["plans_found"] = std::to_string(t.plans_found.value_or(0));
  detail["first_plan_seconds"] = fixedOrDash(t.first_plan_seconds, 3);
  detail["target_ras_precise"] = vector3(t.target_ras, 2);
  detail["target_source"] = t.target_source;
  detail["has_target_source"] = !t.target_source.empty();
  detail["target_clearance_mm"] = fixedOrDash(t.target_clearance_mm, 2);
  detail["insertion_airway_width_mm"] = fixedOrDash(t.insertion_airway_width_mm, 1);
  detail["ceiling_mm"] = fixedOrDash(t.ceiling_mm, 2);
  detail["radius_over_ceiling_percent"] =
      t.radius_over_ceiling ? fixed(100.0 * *t.radius_over_ceiling, 0) : std::string("—");
  if (t.evaluation) {
    detail["insertion"] = insertionFacts(*t.evaluation);
    detail["heading_rows"] = headingRows(*t.evaluation);
    detail["has_heading_errors"] = detail["heading_rows"].size() > 1;
  }
  detail["has_region"] = t.start_region.has_value();
  if (t.start_region)
    detail["region"] = regionFacts(*t.start_region);
  const PathFacts path = pathFacts(t);
  detail["has_path"] = path.has_path;
  detail["path"] = {{"clearances", path.clearances},
                    {"fissure_crossings", path.fissure_crossings},
                    {"fissure_crossings_where", path.fissure_crossings_where},
                    {"has_fissure_crossings_where", !path.fissure_crossings_where.empty()},
                    {"depth_mm", path.depth_mm},
                    {"target_across_fissure", path.target_across_fissure},
                    {"lobes", path.lobes},
                    {"fissures_from_lobes", path.fissures_from_lobes},
                    {"has_lobes", !path.lobes.empty()}};
  detail["has_route"] = t.route.has_value() && t.route->found;
  if (t.route && t.route->found) {
    const RouteRecord& r = *t.route;
    detail["route"] = {
        {"generation", std::to_string(r.generation)},
        {"length_mm", fixed(r.length_mm, 0)},
        {"narrowest_mm", fixed(r.narrowest_lumen_diameter_mm, 1)},
        {"bend_mm", fixedOrDash(r.tightest_bend_radius_mm, 0)},
        {"angle_deg", fixed(r.scope_to_needle_angle_deg, 0)},
        {"fits", !r.scope_fits   ? std::string("no bronchoscope set in the case")
                 : *r.scope_fits ? std::string("the bronchoscope of the case fits")
                                 : std::string("the bronchoscope of the case does not fit")}};
  }
  detail["target_lobe"] = t.target_lobe;
  detail["has_target_lobe"] = !t.target_lobe.empty();
  detail["images"] = imageList(images, f.name());
  const auto scene = images.scenes.find(f.name());
  detail["has_scene"] = scene != images.scenes.end() && reportHas3dViewer();
  detail["no_viewer"] = scene != images.scenes.end() && !reportHas3dViewer();
  if (detail["has_scene"].get<bool>()) {
    detail["scene_json"] = scene->second;
    json layers = json::array();
    const json parsed = json::parse(scene->second, nullptr, false);
    static const std::map<std::string, std::string> kLabels = {
        {"airway", "airway wall"}, {"vessels", "vessels"}, {"lung", "lung surface"},
        {"valid_surface", "U"},    {"funnel", "funnel"},   {"plan", "plan"}};
    if (parsed.is_object() && parsed.contains("layers") && parsed["layers"].is_array()) {
      for (const json& layer : parsed["layers"]) {
        const std::string name =
            layer.is_object() ? layer.value("name", std::string()) : std::string();
        const auto label = kLabels.find(name);
        layers.push_back(
            {{"name", name}, {"label", label != kLabels.end() ? label->second : name}});
      }
    }
    detail["scene_layers"] = layers;
  }
  return detail;
}

void addTargetSections(json& model, const std::vector<TargetFacts>& facts, double needle_radius_mm,
                       double tolerance_mm, const ReportImages& images,
                       const ReportOptions& options) {
  json rows = json::array();
  json targets = json::array();
  int with_warnings = 0;
  int reaching = 0;
  for (const TargetFacts& f : facts) {
    const TargetMeasures m = measureTarget(f);
    const json warnings = targetWarnings(f, m, needle_radius_mm, tolerance_mm, options);
    if (!warnings.empty())
      ++with_warnings;
    if (f.has_plan && f.has_evaluation && f.radius >= tolerance_mm)
      ++reaching;
    const std::string anchor = "target-" + std::to_string(rows.size() + 1);
    const json row = summaryRow(f, m, anchor, warnings, tolerance_mm);
    rows.push_back(row);
    targets.push_back(targetDetail(row, f, m, warnings, images));
  }
  model["summary"] = rows;
  model["has_scenes"] = std::any_of(targets.begin(), targets.end(),
                                    [](const json& t) { return t.value("has_scene", false); });
  model["targets"] = targets;
  model["target_count"] = std::to_string(rows.size());
  model["planned_count"] = std::to_string(
      std::count_if(facts.begin(), facts.end(), [](const TargetFacts& f) { return f.has_plan; }));
  model["warning_target_count"] = std::to_string(with_warnings);
  model["tolerance_target_count"] = std::to_string(reaching);
}

}  // namespace

json buildReportModel(const json& results, const ReportImages& images, const ReportOptions& options,
                      const std::string& source) {
  const ResultsDocument document = readResultsDocument(results, source);
  json model;
  addCaseAndSoftware(model, document);
  addPlanningSettings(model, document, options);
  model["images_note"] = images.note;
  model["has_images_note"] = !images.note.empty();
  const std::vector<TargetFacts> facts = targetsMostRobustFirst(document.targets);
  const double needle_radius_mm = 0.5 * document.needle.diameter_mm.value_or(0.0);
  addTargetSections(model, facts, needle_radius_mm, placementTolerance(document, options), images,
                    options);
  return model;
}

}  // namespace bullseye::pipeline
