#include "report/report_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "errors.hpp"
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

bool isNumber(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number();
}
double number(const json& j, const char* key, double fallback) {
  return isNumber(j, key) ? j[key].get<double>() : fallback;
}
std::string text(const json& j, const char* key, const std::string& fallback = "") {
  if (!j.is_object() || !j.contains(key))
    return fallback;
  const json& v = j[key];
  if (v.is_string())
    return v.get<std::string>();
  if (v.is_null())
    return fallback;
  return v.dump();
}

bool isVector3(const json& v) {
  return v.is_array() && v.size() == 3 && v[0].is_number() && v[1].is_number() && v[2].is_number();
}
std::string vector3(const json& v, int digits) {
  if (!isVector3(v))
    return "n/a";
  return "(" + fixed(v[0].get<double>(), digits) + ", " + fixed(v[1].get<double>(), digits) + ", " +
         fixed(v[2].get<double>(), digits) + ")";
}

const json* object(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_object() ? &j[key] : nullptr;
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
  const json* target = nullptr;
  std::size_t index = 0;
  bool has_plan = false;
  bool has_evaluation = false;
  double radius = -std::numeric_limits<double>::infinity();
  std::string name;
};

json sectionRows(const json& plan, double& total_length, double& smallest_radius,
                 bool& any_curved) {
  json rows = json::array();
  total_length = 0.0;
  smallest_radius = std::numeric_limits<double>::infinity();
  any_curved = false;
  if (!plan.is_object() || !plan.contains("sections") || !plan["sections"].is_array())
    return rows;
  int i = 0;
  for (const json& s : plan["sections"]) {
    ++i;
    const double length = number(s, "length_mm", 0.0);
    total_length += length;
    std::string radius = "straight";
    if (isNumber(s, "radius_mm")) {
      const double r = s["radius_mm"].get<double>();
      smallest_radius = std::min(smallest_radius, r);
      any_curved = true;
      radius = fixed(r, 1);
    }
    json start = nullptr, heading = nullptr;
    if (s.contains("pose") && s["pose"].is_array() && s["pose"].size() >= 3) {
      const json& m = s["pose"];
      bool ok = true;
      for (int row = 0; row < 3; ++row)
        ok = ok && m[row].is_array() && m[row].size() == 4;
      if (ok) {
        start = json::array({m[0][3], m[1][3], m[2][3]});
        heading = json::array({m[0][2], m[1][2], m[2][2]});
      }
    }
    rows.push_back({{"index", std::to_string(i)},
                    {"start_ras", vector3(start, 2)},
                    {"heading_ras", vector3(heading, 3)},
                    {"radius_mm", radius},
                    {"length_mm", fixed(length, 2)},
                    {"gamma_deg", fixed(radiansToDegrees(number(s, "gamma_rad", 0.0)), 1)}});
  }
  return rows;
}

struct ViewSpec {
  const char* key;
  const char* title;
};
constexpr ViewSpec kViews[] = {
    {"bullseye", "Bullseye view: valid insertion surface U around the planned start point"},
    {"overview", "3D overview: airways, obstacles, plan and funnel"},
    {"slices", "CT slices through the target"},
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

// Absent or mistyped sections read as empty, so one missing part never hides the rest.
const json& objectOrEmpty(const json& j, const char* key) {
  static const json empty = json::object();
  const json* found = object(j, key);
  return found ? *found : empty;
}

const json* member(const json& j, const char* key) {
  return j.contains(key) ? &j[key] : nullptr;
}

// A measured number with its precision, or a dash where the results have none.
std::string fixedOrDash(const json& j, const char* key, int digits) {
  return isNumber(j, key) ? fixed(j[key].get<double>(), digits) : "—";
}

// Strings as they are; anything else as its JSON text.
std::string valueText(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

json keyValueRows(const json& entries, const char* key_field, const char* value_field) {
  json rows = json::array();
  for (const auto& [key, value] : entries.items())
    rows.push_back({{key_field, key}, {value_field, valueText(value)}});
  return rows;
}

void requireResultsDocument(const json& results, const std::string& source) {
  if (!results.is_object())
    throw InputError(source + ": not a JSON object");
  if (text(results, "format") != "bullseye-results/1")
    throw InputError(source + ": format: expected \"bullseye-results/1\", got " +
                     (results.contains("format") ? results["format"].dump() : "nothing"));
  if (!results.contains("targets") || !results["targets"].is_array())
    throw InputError(source + ": targets: missing or not a list");
}

// Which case this is and which build of bullseye planned it.
void addCaseAndSoftware(json& model, const json& results) {
  const json& software = objectOrEmpty(results, "software");
  model["case_id"] = text(results, "case_id", "(no case id)");
  model["case_file"] = text(results, "case_file", "n/a");
  model["created_utc"] = text(results, "created_utc", "n/a");
  model["software_version"] = text(software, "version", "unknown");
  model["software_commit"] = text(software, "commit", "unknown");
  const json libraries = keyValueRows(objectOrEmpty(software, "libraries"), "name", "version");
  model["libraries"] = libraries;
  model["has_libraries"] = !libraries.empty();
}

// The placement error to expect at hand-off: the case's, else the report's default.
double placementTolerance(const json& results, const ReportOptions& options) {
  return number(results, "placement_tolerance_mm", options.placement_tolerance_mm);
}

// The needle, the planner settings and the thresholds the warnings use.
void addPlanningSettings(json& model, const json& results, const ReportOptions& options) {
  const json& needle = objectOrEmpty(results, "needle");
  const json& planning = objectOrEmpty(results, "options");
  model["needle"] = {{"r_min_mm", fixed(number(needle, "r_min_mm", NAN), 1)},
                     {"max_length_mm", fixed(number(needle, "max_length_mm", NAN), 1)},
                     {"diameter_mm", fixed(number(needle, "diameter_mm", NAN), 2)},
                     {"safety_margin_mm", fixed(number(results, "safety_margin_mm", 0.0), 2)}};
  // Older results predate the choice: their obstacles were voxel centres.
  const std::string voxel_model =
      text(objectOrEmpty(results, "environment"), "obstacle_voxel_model", "centre");
  model["obstacle_model"] = voxel_model == "cube"
                                ? "voxel cells (each obstacle voxel as its whole cell)"
                                : "voxel centres (the paper's)";
  model["distances_to"] = voxel_model == "cube" ? "the nearest voxel cell, as a lower bound"
                                                : "the nearest voxel centre";
  model["options"] = keyValueRows(planning, "key", "value");
  model["planner"] = text(planning, "planner", "n/a");
  model["evaluator"] = text(planning, "evaluator", "n/a");
  model["budget_s"] = fixed(number(planning, "budget_s", NAN), 1);
  model["thresholds"] = {{"placement_tolerance_mm", fixed(placementTolerance(results, options), 2)},
                         {"low_clearance_mm", fixed(options.low_clearance_mm, 2)}};
  // The path warnings' thresholds (results.json warning_thresholds; 0 is off).
  const json& path = objectOrEmpty(results, "warning_thresholds");
  std::string path_warnings;
  if (number(path, "vessel_clearance_mm", 0.0) > 0.0)
    path_warnings +=
        ", vessel clearance < " + fixed(number(path, "vessel_clearance_mm", 0.0), 1) + " mm";
  if (number(path, "pleura_distance_mm", 0.0) > 0.0)
    path_warnings += ", target within " + fixed(number(path, "pleura_distance_mm", 0.0), 1) +
                     " mm of the pleura";
  if (path.contains("fissure_crossing") && path["fissure_crossing"].is_boolean() &&
      path["fissure_crossing"].get<bool>())
    path_warnings += ", a fissure crossed";
  model["thresholds"]["path_warnings"] = path_warnings;
}

TargetFacts readTargetFacts(const json& target, std::size_t index, const std::string& source) {
  if (!target.is_object())
    throw InputError(source + ": targets[" + std::to_string(index) + "]: not an object");
  TargetFacts f;
  f.target = &target;
  f.index = index;
  f.name = text(target, "name", "target " + std::to_string(f.index + 1));
  f.has_plan = target.contains("plan") && target["plan"].is_object();
  f.has_evaluation = target.contains("evaluation") && target["evaluation"].is_object();
  if (f.has_plan && f.has_evaluation)
    f.radius =
        number(target["evaluation"], "robustness_radius_mm", number(target, "best_radius_mm", 0.0));
  return f;
}

// The clinician reads the most robust plan first; targets without a plan come last, by name.
std::vector<TargetFacts> targetsMostRobustFirst(const json& targets, const std::string& source) {
  std::vector<TargetFacts> facts;
  std::size_t index = 0;
  for (const json& t : targets)
    facts.push_back(readTargetFacts(t, index++, source));
  std::stable_sort(facts.begin(), facts.end(), [](const TargetFacts& a, const TargetFacts& b) {
    if (a.has_plan != b.has_plan)
      return a.has_plan;
    if (a.has_plan && a.radius != b.radius)
      return a.radius > b.radius;
    return a.name < b.name;
  });
  return facts;
}

// What the report derives from one target's plan and evaluation: its warnings, its
// summary row and its detail all read these same numbers.
struct TargetMeasures {
  const json* evaluation = nullptr;  // an empty object when the target has none
  const json* funnel = nullptr;
  json sections;
  double length_mm = 0.0;
  double smallest_radius_mm = 0.0;
  bool any_curved = false;
  bool has_clearance = false;
  double clearance_mm = NAN;
  std::string status;
};

TargetMeasures measureTarget(const TargetFacts& f) {
  const json& t = *f.target;
  TargetMeasures m;
  m.evaluation = &objectOrEmpty(t, "evaluation");
  m.funnel = object(*m.evaluation, "funnel");
  m.sections =
      sectionRows(objectOrEmpty(t, "plan"), m.length_mm, m.smallest_radius_mm, m.any_curved);
  m.has_clearance = m.funnel && isNumber(*m.funnel, "min_plan_clearance_mm");
  if (m.has_clearance)
    m.clearance_mm = (*m.funnel)["min_plan_clearance_mm"].get<double>();
  m.status = text(t, "status", "unknown");
  return m;
}

json targetWarnings(const TargetFacts& f, const TargetMeasures& m, double needle_radius_mm,
                    double tolerance_mm, const ReportOptions& options) {
  json warnings = json::array();
  const auto warn = [&warnings](const std::string& message) {
    warnings.push_back({{"text", message}});
  };
  const std::string problem = text(*f.target, "target_problem", "");
  if (!f.has_plan && !problem.empty()) {
    warn("Not planned: " + problem +
         ". Check the target's position against the vessels, or plan it with another needle "
         "or safety margin.");
    return warnings;
  }
  if (!f.has_plan) {
    warn("No plan found (" + statusWords(m.status) +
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
  if (m.has_clearance && m.clearance_mm < options.low_clearance_mm) {
    warn("Small clearance: the plan passes " + fixed(m.clearance_mm, 2) +
         " mm from an obstacle (vessel or pleura), below " + fixed(options.low_clearance_mm, 2) +
         " mm.");
  }
  if (m.funnel && m.funnel->value("plan_collides", false)) {
    warn("The plan comes closer to an obstacle than the needle radius (" +
         fixed(needle_radius_mm, 2) + " mm).");
  }
  // The path's own warnings (results.json targets[i].warnings); the placement
  // tolerance's is said above.
  const json* path_warnings = member(*f.target, "warnings");
  if (path_warnings && path_warnings->is_array()) {
    for (const json& w : *path_warnings) {
      if (w.is_object() && text(w, "code", "") != "below_placement_tolerance" &&
          !text(w, "reason", "").empty()) {
        const std::string reason = text(w, "reason", "");
        warn(
            std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(reason[0])))) +
            reason.substr(1) + ".");
      }
    }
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
  std::string insertion_angle_deg = "—";
};

PathFacts pathFacts(const json& target) {
  PathFacts p;
  const json* path = member(target, "path");
  if (!path || !path->is_object())
    return p;
  p.has_path = true;
  const json* clearances = member(*path, "clearances");
  if (clearances && clearances->is_array()) {
    for (const json& c : *clearances) {
      if (!c.is_object())
        continue;
      const std::string structure = text(c, "structure", "");
      std::string value = "not segmented";
      std::string where = "—";
      if (isNumber(c, "clearance_mm")) {
        value = fixed(c["clearance_mm"].get<double>(), 2);
        where = fixedOrDash(c, "at_mm", 1);
      } else if (isNumber(c, "more_than_mm")) {
        value = "> " + fixed(c["more_than_mm"].get<double>(), 1);
      }
      if (structure == "vessels")
        p.vessel_clearance_mm = value;
      std::string label = structure == "extra_obstacles" ? "extra obstacles"
                          : structure == "pleura"        ? "pleura (outside the lung)"
                                                         : structure;
      if (structure == "vessels" && isNumber(c, "min_diameter_mm") &&
          c["min_diameter_mm"].get<double>() > 0.0)  // thinner ones were not obstacles
        label = "vessels of " + fixed(c["min_diameter_mm"].get<double>(), 1) + " mm and wider";
      p.clearances.push_back({{"structure", label},
                              {"clearance_mm", value},
                              {"at_mm", where},
                              {"obstacle", c.value("obstacle", false) ? "yes" : "no"}});
    }
  }
  const json* crossings = member(*path, "fissure_crossings");
  if (path->value("fissures_segmented", false) && crossings && crossings->is_array()) {
    p.fissure_crossings = std::to_string(crossings->size());
    for (const json& c : *crossings)
      if (isNumber(c, "at_mm"))
        p.fissure_crossings_where += (p.fissure_crossings_where.empty() ? "" : ", ") +
                                     fixed(c["at_mm"].get<double>(), 1) + " mm";
  } else {
    p.fissure_crossings = "not segmented";
  }
  p.depth_mm = fixedOrDash(*path, "parenchyma_depth_mm", 1);
  const json* across = member(*path, "target_across_fissure");
  if (across && across->is_boolean())
    p.target_across_fissure = across->get<bool>() ? "yes" : "no";
  p.insertion_angle_deg = fixedOrDash(*path, "insertion_angle_deg", 1);
  return p;
}

std::string targetRas(const json& target, int digits) {
  return vector3(target.contains("target_ras") ? target["target_ras"] : json(), digits);
}

json summaryRow(const TargetFacts& f, const TargetMeasures& m, const std::string& anchor,
                const json& warnings, double tolerance_mm) {
  const json& t = *f.target;
  const std::string min_radius_text =
      !f.has_plan ? "—" : (m.any_curved ? fixed(m.smallest_radius_mm, 1) : "straight");
  return {{"name", f.name},
          {"anchor", anchor},
          {"target_ras", targetRas(t, 1)},
          {"status", statusWords(m.status)},
          {"radius_mm", f.has_evaluation && f.has_plan ? fixed(f.radius, 2) : "—"},
          {"reaches_tolerance",
           !(f.has_evaluation && f.has_plan) ? "—" : (f.radius >= tolerance_mm ? "yes" : "no")},
          {"valid_area_mm2", fixedOrDash(*m.evaluation, "valid_area_mm2", 1)},
          {"length_mm", f.has_plan ? fixed(m.length_mm, 1) : "—"},
          {"min_radius_mm", min_radius_text},
          {"min_clearance_mm", m.has_clearance ? fixed(m.clearance_mm, 2) : "—"},
          {"vessel_clearance_mm", pathFacts(t).vessel_clearance_mm},
          {"fissure_crossings", pathFacts(t).fissure_crossings},
          {"pleura_distance_mm", fixedOrDash(t, "target_pleura_distance_mm", 1)},
          {"seconds", fixedOrDash(t, "seconds", 1)},
          {"has_warnings", !warnings.empty()},
          {"warning_count", std::to_string(warnings.size())}};
}

// Degrees between the insertion direction and the surface normal, or "n/a".
std::string angleToNormal(const json* direction, const json* normal) {
  if (!direction || !normal || !isVector3(*direction) || !isVector3(*normal))
    return "n/a";
  double dot = 0.0, dd = 0.0, nn = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = (*direction)[k].get<double>();
    const double n = (*normal)[k].get<double>();
    dot += d * n;
    dd += d * d;
    nn += n * n;
  }
  if (!(dd > 0.0 && nn > 0.0))
    return "n/a";
  return fixed(radiansToDegrees(std::acos(std::clamp(dot / std::sqrt(dd * nn), -1.0, 1.0))), 1);
}

json insertionFacts(const json& evaluation) {
  const json* point = member(evaluation, "insertion_point_ras");
  const json* direction = member(evaluation, "insertion_direction_ras");
  const json* normal = member(evaluation, "insertion_normal_ras");
  const json* triangles = member(evaluation, "valid_triangles");
  return {{"point_ras", point ? vector3(*point, 2) : "n/a"},
          {"direction_ras", direction ? vector3(*direction, 4) : "n/a"},
          {"normal_ras", normal ? vector3(*normal, 4) : "n/a"},
          {"angle_to_normal_deg", angleToNormal(direction, normal)},
          {"radius_limited_by", statusWords(text(evaluation, "radius_limited_by", "unknown"))},
          {"valid_triangles", triangles && triangles->is_array() ? std::to_string(triangles->size())
                                                                 : std::string("—")},
          {"funnel_radius_at_insertion_mm",
           fixedOrDash(evaluation, "funnel_radius_at_insertion_mm", 2)}};
}

// R(alpha) for each heading error evaluated, R itself first (alpha = 0).
json headingRows(const json& evaluation) {
  json rows = json::array();
  rows.push_back({{"heading_error_deg", "0"},
                  {"radius_mm", fixedOrDash(evaluation, "robustness_radius_mm", 2)},
                  {"valid_area_mm2", fixedOrDash(evaluation, "valid_area_mm2", 1)}});
  const json* entries = member(evaluation, "heading_robustness");
  if (entries == nullptr || !entries->is_array())
    return rows;
  for (const json& h : *entries) {
    if (!h.is_object())
      continue;
    rows.push_back({{"heading_error_deg", fixedOrDash(h, "heading_error_deg", 1)},
                    {"radius_mm", fixedOrDash(h, "robustness_radius_mm", 2)},
                    {"valid_area_mm2", fixedOrDash(h, "valid_area_mm2", 1)}});
  }
  return rows;
}

// The summary row plus everything the target's own section shows.
json targetDetail(const json& row, const TargetFacts& f, const TargetMeasures& m,
                  const json& warnings, const ReportImages& images) {
  const json& t = *f.target;
  json detail = row;
  detail["warnings"] = warnings;
  detail["has_plan"] = f.has_plan;
  detail["has_evaluation"] = f.has_evaluation;
  detail["sections"] = m.sections;
  detail["plans_found"] = text(t, "plans_found", "0");
  detail["first_plan_seconds"] = fixedOrDash(t, "first_plan_seconds", 3);
  detail["target_ras_precise"] = targetRas(t, 2);
  detail["target_source"] = text(t, "target_source", "");
  detail["has_target_source"] = !detail["target_source"].get<std::string>().empty();
  detail["target_clearance_mm"] = fixedOrDash(t, "target_clearance_mm", 2);
  detail["insertion_airway_width_mm"] = fixedOrDash(t, "insertion_airway_width_mm", 1);
  detail["ceiling_mm"] = fixedOrDash(t, "ceiling_mm", 2);
  detail["radius_over_ceiling_percent"] =
      isNumber(t, "radius_over_ceiling") ? fixed(100.0 * t["radius_over_ceiling"].get<double>(), 0)
                                         : std::string("—");
  if (f.has_evaluation) {
    detail["insertion"] = insertionFacts(*m.evaluation);
    detail["heading_rows"] = headingRows(*m.evaluation);
    detail["has_heading_errors"] = detail["heading_rows"].size() > 1;
  }
  const PathFacts path = pathFacts(t);
  detail["has_path"] = path.has_path;
  detail["path"] = {{"clearances", path.clearances},
                    {"fissure_crossings", path.fissure_crossings},
                    {"fissure_crossings_where", path.fissure_crossings_where},
                    {"has_fissure_crossings_where", !path.fissure_crossings_where.empty()},
                    {"depth_mm", path.depth_mm},
                    {"target_across_fissure", path.target_across_fissure},
                    {"insertion_angle_deg", path.insertion_angle_deg}};
  detail["images"] = imageList(images, f.name);
  const auto scene = images.scenes.find(f.name);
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
        const std::string name = text(layer, "name", "");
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
  requireResultsDocument(results, source);
  json model;
  addCaseAndSoftware(model, results);
  addPlanningSettings(model, results, options);
  model["images_note"] = images.note;
  model["has_images_note"] = !images.note.empty();
  const std::vector<TargetFacts> facts = targetsMostRobustFirst(results["targets"], source);
  const double needle_radius_mm =
      0.5 * number(objectOrEmpty(results, "needle"), "diameter_mm", 0.0);
  addTargetSections(model, facts, needle_radius_mm, placementTolerance(results, options), images,
                    options);
  return model;
}

}  // namespace bullseye::pipeline
