#pragma once

#include <nlohmann/json.hpp>

#include "report/report_images.hpp"

namespace bullseye::pipeline {

// What the report warns about.
struct ReportOptions {
  double low_radius_mm = 2.0;     // R below this: "the start point must be hit within R"
  double low_clearance_mm = 1.0;  // plan centreline closer than this to an obstacle
};

// results.json ("bullseye-results/1") + images -> the report's view model: plain JSON
// of strings (numbers already formatted with their units), booleans, objects and
// lists, which the template renders with escaping {{ }} only. Targets are ordered
// most robust first (largest R; targets without a plan last, by name).
// Throws bullseye::InputError "<source>: <field>: <problem>" for a results document
// that is not bullseye-results/1.
nlohmann::json buildReportModel(const nlohmann::json& results, const ReportImages& images,
                                const ReportOptions& options = {},
                                const std::string& source = "results.json");

}  // namespace bullseye::pipeline
