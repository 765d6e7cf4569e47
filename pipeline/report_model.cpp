#include "report_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "errors.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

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
                    {"gamma_deg", fixed(number(s, "gamma_rad", 0.0) * 180.0 / kPi, 1)}});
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

}  // namespace

json buildReportModel(const json& results, const ReportImages& images, const ReportOptions& options,
                      const std::string& source) {
  if (!results.is_object())
    throw InputError(source + ": not a JSON object");
  if (text(results, "format") != "bullseye-results/1")
    throw InputError(source + ": format: expected \"bullseye-results/1\", got " +
                     (results.contains("format") ? results["format"].dump() : "nothing"));
  if (!results.contains("targets") || !results["targets"].is_array())
    throw InputError(source + ": targets: missing or not a list");

  const json empty = json::object();
  const json& software = object(results, "software") ? results["software"] : empty;
  const json& needle = object(results, "needle") ? results["needle"] : empty;
  const json& opts = object(results, "options") ? results["options"] : empty;
  const double needle_radius = 0.5 * number(needle, "diameter_mm", 0.0);

  json model;
  model["case_id"] = text(results, "case_id", "(no case id)");
  model["case_file"] = text(results, "case_file", "n/a");
  model["created_utc"] = text(results, "created_utc", "n/a");
  model["software_version"] = text(software, "version", "unknown");
  model["software_commit"] = text(software, "commit", "unknown");
  json libraries = json::array();
  if (const json* libs = object(software, "libraries")) {
    for (const auto& [name, version] : libs->items())
      libraries.push_back(
          {{"name", name},
           {"version", version.is_string() ? version.get<std::string>() : version.dump()}});
  }
  model["libraries"] = libraries;
  model["has_libraries"] = !libraries.empty();
  model["needle"] = {{"r_min_mm", fixed(number(needle, "r_min_mm", NAN), 1)},
                     {"max_length_mm", fixed(number(needle, "max_length_mm", NAN), 1)},
                     {"diameter_mm", fixed(number(needle, "diameter_mm", NAN), 2)},
                     {"safety_margin_mm", fixed(number(results, "safety_margin_mm", 0.0), 2)}};
  json option_rows = json::array();
  for (const auto& [key, value] : opts.items())
    option_rows.push_back(
        {{"key", key}, {"value", value.is_string() ? value.get<std::string>() : value.dump()}});
  model["options"] = option_rows;
  model["planner"] = text(opts, "planner", "n/a");
  model["evaluator"] = text(opts, "evaluator", "n/a");
  model["budget_s"] = fixed(number(opts, "budget_s", NAN), 1);
  model["thresholds"] = {{"low_radius_mm", fixed(options.low_radius_mm, 2)},
                         {"low_clearance_mm", fixed(options.low_clearance_mm, 2)}};
  model["images_note"] = images.note;
  model["has_images_note"] = !images.note.empty();

  // Order: most robust first; targets without a plan last, by name.
  std::vector<TargetFacts> facts;
  std::size_t index = 0;
  for (const json& t : results["targets"]) {
    if (!t.is_object())
      throw InputError(source + ": targets[" + std::to_string(index) + "]: not an object");
    TargetFacts f;
    f.target = &t;
    f.index = index++;
    f.name = text(t, "name", "target " + std::to_string(f.index + 1));
    f.has_plan = t.contains("plan") && t["plan"].is_object();
    f.has_evaluation = t.contains("evaluation") && t["evaluation"].is_object();
    if (f.has_plan && f.has_evaluation)
      f.radius = number(t["evaluation"], "robustness_radius_mm", number(t, "best_radius_mm", 0.0));
    facts.push_back(f);
  }
  std::stable_sort(facts.begin(), facts.end(), [](const TargetFacts& a, const TargetFacts& b) {
    if (a.has_plan != b.has_plan)
      return a.has_plan;
    if (a.has_plan && a.radius != b.radius)
      return a.radius > b.radius;
    return a.name < b.name;
  });

  json rows = json::array();
  json targets = json::array();
  int position = 0;
  int with_warnings = 0;
  for (const TargetFacts& f : facts) {
    const json& t = *f.target;
    ++position;
    const std::string anchor = "target-" + std::to_string(position);
    const json& evaluation = f.has_evaluation ? t["evaluation"] : empty;
    const json& plan = f.has_plan ? t["plan"] : empty;
    const json* funnel = object(evaluation, "funnel");

    double length = 0.0, smallest_radius = 0.0;
    bool any_curved = false;
    json sections = sectionRows(plan, length, smallest_radius, any_curved);
    const bool has_clearance = funnel && isNumber(*funnel, "min_plan_clearance_mm");
    const double clearance = has_clearance ? (*funnel)["min_plan_clearance_mm"].get<double>() : NAN;
    const std::string status = text(t, "status", "unknown");

    json warnings = json::array();
    if (!f.has_plan) {
      warnings.push_back({{"text", "No plan found (" + statusWords(status) +
                                       "): this target cannot be reached with these needle and "
                                       "planner settings in the time given."}});
    } else {
      if (!f.has_evaluation) {
        warnings.push_back({{"text", "The plan was not scored: no robustness evaluation."}});
      } else if (f.radius < options.low_radius_mm) {
        warnings.push_back(
            {{"text", "Low robustness: R = " + fixed(f.radius, 2) + " mm is below " +
                          fixed(options.low_radius_mm, 2) +
                          " mm; the needle must enter within R of the planned start point."}});
      }
      if (has_clearance && clearance < options.low_clearance_mm) {
        warnings.push_back({{"text", "Small clearance: the plan passes " + fixed(clearance, 2) +
                                         " mm from an obstacle (vessel or pleura), below " +
                                         fixed(options.low_clearance_mm, 2) + " mm."}});
      }
      if (funnel && funnel->value("plan_collides", false)) {
        warnings.push_back(
            {{"text", "The plan comes closer to an obstacle than the needle radius (" +
                          fixed(needle_radius, 2) + " mm)."}});
      }
    }
    if (!warnings.empty())
      ++with_warnings;

    const std::string r_text = f.has_evaluation && f.has_plan ? fixed(f.radius, 2) : "—";
    const std::string area_text = isNumber(evaluation, "valid_area_mm2")
                                      ? fixed(evaluation["valid_area_mm2"].get<double>(), 1)
                                      : "—";
    const std::string length_text = f.has_plan ? fixed(length, 1) : "—";
    const std::string min_radius_text =
        !f.has_plan ? "—" : (any_curved ? fixed(smallest_radius, 1) : "straight");
    const std::string clearance_text = has_clearance ? fixed(clearance, 2) : "—";
    const std::string seconds_text =
        isNumber(t, "seconds") ? fixed(t["seconds"].get<double>(), 1) : "—";
    const std::string first_text =
        isNumber(t, "first_plan_seconds") ? fixed(t["first_plan_seconds"].get<double>(), 3) : "—";

    json row = {{"name", f.name},
                {"anchor", anchor},
                {"target_ras", vector3(t.contains("target_ras") ? t["target_ras"] : json(), 1)},
                {"status", statusWords(status)},
                {"radius_mm", r_text},
                {"valid_area_mm2", area_text},
                {"length_mm", length_text},
                {"min_radius_mm", min_radius_text},
                {"min_clearance_mm", clearance_text},
                {"seconds", seconds_text},
                {"has_warnings", !warnings.empty()},
                {"warning_count", std::to_string(warnings.size())}};
    rows.push_back(row);

    json detail = row;
    detail["warnings"] = warnings;
    detail["has_plan"] = f.has_plan;
    detail["has_evaluation"] = f.has_evaluation;
    detail["sections"] = sections;
    detail["plans_found"] = text(t, "plans_found", "0");
    detail["first_plan_seconds"] = first_text;
    detail["target_ras_precise"] = vector3(t.contains("target_ras") ? t["target_ras"] : json(), 2);
    detail["target_source"] = text(t, "target_source", "");
    detail["has_target_source"] = !detail["target_source"].get<std::string>().empty();
    detail["target_clearance_mm"] =
        isNumber(t, "target_clearance_mm") ? fixed(t["target_clearance_mm"].get<double>(), 2) : "—";
    if (f.has_evaluation) {
      const json* p =
          evaluation.contains("insertion_point_ras") ? &evaluation["insertion_point_ras"] : nullptr;
      const json* d = evaluation.contains("insertion_direction_ras")
                          ? &evaluation["insertion_direction_ras"]
                          : nullptr;
      const json* n = evaluation.contains("insertion_normal_ras")
                          ? &evaluation["insertion_normal_ras"]
                          : nullptr;
      std::string angle = "n/a";
      if (d && n && isVector3(*d) && isVector3(*n)) {
        double dot = 0.0, dd = 0.0, nn = 0.0;
        for (int k = 0; k < 3; ++k) {
          dot += (*d)[k].get<double>() * (*n)[k].get<double>();
          dd += (*d)[k].get<double>() * (*d)[k].get<double>();
          nn += (*n)[k].get<double>() * (*n)[k].get<double>();
        }
        if (dd > 0.0 && nn > 0.0)
          angle =
              fixed(std::acos(std::clamp(dot / std::sqrt(dd * nn), -1.0, 1.0)) * 180.0 / kPi, 1);
      }
      detail["insertion"] = {
          {"point_ras", p ? vector3(*p, 2) : "n/a"},
          {"direction_ras", d ? vector3(*d, 4) : "n/a"},
          {"normal_ras", n ? vector3(*n, 4) : "n/a"},
          {"angle_to_normal_deg", angle},
          {"radius_limited_by", statusWords(text(evaluation, "radius_limited_by", "unknown"))},
          {"valid_triangles",
           evaluation.contains("valid_triangles") && evaluation["valid_triangles"].is_array()
               ? std::to_string(evaluation["valid_triangles"].size())
               : std::string("—")},
          {"funnel_radius_at_insertion_mm",
           isNumber(evaluation, "funnel_radius_at_insertion_mm")
               ? fixed(evaluation["funnel_radius_at_insertion_mm"].get<double>(), 2)
               : std::string("—")}};
    }
    detail["images"] = imageList(images, f.name);
    targets.push_back(detail);
  }
  model["summary"] = rows;
  model["targets"] = targets;
  model["target_count"] = std::to_string(rows.size());
  model["planned_count"] = std::to_string(
      std::count_if(facts.begin(), facts.end(), [](const TargetFacts& f) { return f.has_plan; }));
  model["warning_target_count"] = std::to_string(with_warnings);
  return model;
}

}  // namespace bullseye::pipeline
