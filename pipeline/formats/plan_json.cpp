#include "formats/plan_json.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "errors.hpp"
#include "formats/staged_output.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

json toJson(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json toJson(const Eigen::Matrix4d& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r)
    rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
  return rows;
}

json planToJson(const Plan& plan, const NeedleParameters& needle,
                const Eigen::Vector3d& target_ras) {
  json sections = json::array();
  for (const Arc& arc : plan.sections()) {
    sections.push_back({{"pose", toJson(arc.start.matrix())},
                        {"radius_mm", arc.isStraight() ? json(nullptr) : json(arc.radius)},
                        {"length_mm", arc.length},
                        {"gamma_rad", arc.gamma}});
  }
  return {{"format", "bullseye-plan/1"},
          {"coordinate_system", "RAS"},
          {"units", "mm"},
          {"needle",
           {{"r_min_mm", needle.min_radius_mm},
            {"max_length_mm", needle.max_length_mm},
            {"diameter_mm", needle.diameter_mm}}},
          {"target_ras", toJson(target_ras)},
          {"sections", std::move(sections)}};
}

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& field,
                       const std::string& problem) {
  throw InputError(source + ": " + field + ": " + problem);
}

const json& member(const json& object, const char* key, const std::string& source,
                   const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end())
    fail(source, where + key, "missing");
  return *it;
}

double number(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_number())
    fail(source, field, "expected a number, got " + std::string(value.type_name()));
  const double x = value.get<double>();
  if (!std::isfinite(x))
    fail(source, field, "not a finite number");
  return x;
}

std::string text(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_string())
    fail(source, field, "expected a string");
  return value.get<std::string>();
}

Eigen::Vector3d vector3(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_array() || value.size() != 3)
    fail(source, field, "expected [x, y, z]");
  return {number(value[0], source, field + "[0]"), number(value[1], source, field + "[1]"),
          number(value[2], source, field + "[2]")};
}

Eigen::Matrix4d matrix4(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_array() || value.size() != 4)
    fail(source, field, "expected 4 rows of 4 numbers");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const json& row = value[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4)
      fail(source, field, "expected 4 rows of 4 numbers");
    for (int c = 0; c < 4; ++c) {
      m(r, c) = number(row[static_cast<std::size_t>(c)], source,
                       field + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  }
  return m;
}

}  // namespace

PlanFile planFromJson(const json& j, const std::string& source, double target_tolerance_mm) {
  if (!j.is_object())
    fail(source, "(top level)", "expected a JSON object");
  const std::string format = text(member(j, "format", source, ""), source, "format");
  if (format != "bullseye-plan/1")
    fail(source, "format", "expected \"bullseye-plan/1\", got \"" + format + "\"");
  const std::string frame =
      text(member(j, "coordinate_system", source, ""), source, "coordinate_system");
  if (frame != "RAS")
    fail(source, "coordinate_system", "expected \"RAS\", got \"" + frame + "\"");
  const std::string units = text(member(j, "units", source, ""), source, "units");
  if (units != "mm")
    fail(source, "units", "expected \"mm\", got \"" + units + "\"");

  PlanFile file;
  const json& needle = member(j, "needle", source, "");
  file.needle.min_radius_mm =
      number(member(needle, "r_min_mm", source, "needle."), source, "needle.r_min_mm");
  file.needle.max_length_mm =
      number(member(needle, "max_length_mm", source, "needle."), source, "needle.max_length_mm");
  file.needle.diameter_mm =
      number(member(needle, "diameter_mm", source, "needle."), source, "needle.diameter_mm");
  try {
    validateNeedleParameters(file.needle);
  } catch (const std::invalid_argument& e) {
    fail(source, "needle", e.what());
  }
  file.target_ras = vector3(member(j, "target_ras", source, ""), source, "target_ras");

  const json& sections = member(j, "sections", source, "");
  if (!sections.is_array() || sections.empty())
    fail(source, "sections", "expected a non-empty list");
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const std::string where = "sections[" + std::to_string(i) + "].";
    const json& s = sections[i];
    if (!s.is_object())
      fail(source, "sections[" + std::to_string(i) + "]", "expected an object");
    Arc arc;
    try {
      arc.start =
          Pose::fromMatrix(matrix4(member(s, "pose", source, where), source, where + "pose"), 1e-5);
    } catch (const std::invalid_argument& e) {
      fail(source, where + "pose", e.what());
    }
    const json& radius = member(s, "radius_mm", source, where);
    arc.radius = radius.is_null() ? kStraight : number(radius, source, where + "radius_mm");
    arc.length = number(member(s, "length_mm", source, where), source, where + "length_mm");
    arc.gamma = number(member(s, "gamma_rad", source, where), source, where + "gamma_rad");
    file.plan.append(arc);
  }
  try {
    file.plan.validate(file.needle, PlanTolerances{1e-3, 1e-4, 1e-6, 1e-6});
  } catch (const std::invalid_argument& e) {
    fail(source, "sections", e.what());
  }
  const double miss = (file.plan.target() - file.target_ras).norm();
  if (miss > target_tolerance_mm) {
    std::ostringstream msg;
    msg << "the last section ends " << miss << " mm from target_ras (tolerance "
        << target_tolerance_mm << " mm)";
    fail(source, "sections", msg.str());
  }
  return file;
}

namespace {

// JSON has no NaN or infinity, but a number too large for a double (1e999) parses
// to one: refuse it rather than plan with it.
void requireFiniteNumbers(const json& j, const std::string& file, const std::string& path) {
  if (j.is_number_float() && !std::isfinite(j.get<double>()))
    throw InputError(file + ": " + (path.empty() ? "/" : path) + ": not a finite number");
  if (j.is_object()) {
    for (const auto& [key, value] : j.items())
      requireFiniteNumbers(value, file, path + "/" + key);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      requireFiniteNumbers(j[i], file, path + "/" + std::to_string(i));
  }
}

}  // namespace

json parseJsonText(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e999).
    throw InputError(source + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  requireFiniteNumbers(j, source, "");
  return j;
}

json readJsonFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw InputError(file.string() + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parseJsonText(text.str(), file.string());
}

PlanFile readPlanFile(const std::filesystem::path& file) {
  return planFromJson(readJsonFile(file), file.string());
}

void writePlanFile(const std::filesystem::path& file, const PlanFile& plan) {
  writeFileAtomically(file, planToJson(plan.plan, plan.needle, plan.target_ras).dump(2) + "\n");
}

}  // namespace bullseye::pipeline
