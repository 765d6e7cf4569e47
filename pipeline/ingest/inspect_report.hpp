#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"

namespace bullseye::pipeline {

// What `bullseye inspect` prints: as one JSON object (keys in docs/case-format.md)
// or as text for a person.
nlohmann::json gridJson(const GridGeometry& grid);
nlohmann::json inspectJson(const CaseFile& case_file, const BuiltEnvironment& env);
std::string inspectText(const CaseFile& case_file, const BuiltEnvironment& env);

}  // namespace bullseye::pipeline
