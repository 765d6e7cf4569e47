#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "geometry/needle_parameters.hpp"
#include "geometry/plan.hpp"

namespace bullseye::pipeline {

// The plan file format "bullseye-plan/1" (docs/plan-format.md), RAS millimetres.
struct PlanFile {
  NeedleParameters needle;
  Eigen::Vector3d target_ras = Eigen::Vector3d::Zero();
  Plan plan;
};

nlohmann::json planToJson(const Plan& plan, const NeedleParameters& needle,
                          const Eigen::Vector3d& target_ras);

// Parses and validates (format, frame, units, rigid poses, continuity, r >= r_min,
// total length, end at the target within `target_tolerance_mm`). Throws
// bullseye::InputError "<source>: <field>: <problem>".
PlanFile planFromJson(const nlohmann::json& json, const std::string& source,
                      double target_tolerance_mm = 0.01);

PlanFile readPlanFile(const std::filesystem::path& file);
void writePlanFile(const std::filesystem::path& file, const PlanFile& plan);

// JSON text -> document; throws bullseye::InputError naming `source` for text that is
// not JSON, holds a number beyond a double (1e999) or one that is not finite.
nlohmann::json parseJsonText(const std::string& text, const std::string& source);
// The same for a file; also when it is missing.
nlohmann::json readJsonFile(const std::filesystem::path& file);

// Small JSON helpers shared by the result writers.
nlohmann::json toJson(const Eigen::Vector3d& v);
nlohmann::json toJson(const Eigen::Matrix4d& m);

}  // namespace bullseye::pipeline
