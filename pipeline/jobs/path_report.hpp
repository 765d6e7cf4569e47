#pragma once

#include <nlohmann/json.hpp>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "planning/anytime_search.hpp"

namespace bullseye::pipeline {

// What a target's best plan passes near and through (issue 16), as results.json
// records it under targets[i].path (docs/results-format.md, "Path risks"): the
// clearance to each obstacle kind separately and where along the plan it is least,
// the fissures crossed, the depth through parenchyma, the insertion angle to the
// airway wall. Null without a plan.
nlohmann::json pathRisksJson(const CaseFile& case_file, const BuiltEnvironment& built,
                             const TargetSearchResult& search);

// The distance from a target to the pleura (the nearest voxel outside the lung), mm.
double targetPleuraDistance(const BuiltEnvironment& built, const Eigen::Vector3d& target_ras);

// The case's warning thresholds, as results.json records them ("warning_thresholds").
nlohmann::json warningThresholdsJson(const ReportSettings& report);

// Each target's "warnings" from its path, R and target_pleura_distance_mm against
// results["warning_thresholds"] and results["placement_tolerance_mm"]: a list of
// {code, reason, value, threshold}. summarizeTargets calls it.
void addWarnings(nlohmann::json& results);

}  // namespace bullseye::pipeline
