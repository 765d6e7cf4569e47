#pragma once

#include <nlohmann/json.hpp>

#include "report/report_images.hpp"

namespace bullseye::pipeline {

// What the report warns about.
struct ReportOptions {
  // R below this warns; results.json's placement_tolerance_mm (the case's
  // report.placement_tolerance_mm) takes its place when present.
  double placement_tolerance_mm = 2.7;
  double low_clearance_mm = 1.0;  // plan centreline closer than this to an obstacle
};

// results.json ("bullseye-results/1") + images -> the report's view model: plain JSON
// of strings (numbers already formatted with their units), booleans, objects and
// lists, which the template renders with escaping {{ }} only. Targets are ordered
// most robust first (largest R; targets without a plan last, by name).
// Reads `results` through readResultsDocument: throws bullseye::InputError
// "<source>: <key path>: <problem>" for the first field that breaks the format.
nlohmann::json buildReportModel(const nlohmann::json& results, const ReportImages& images,
                                const ReportOptions& options = {},
                                const std::string& source = "results.json");

}  // namespace bullseye::pipeline
