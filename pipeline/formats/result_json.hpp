#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "env/insertion_surface.hpp"
#include "planning/anytime_search.hpp"
#include "robustness/plan_evaluation.hpp"

namespace bullseye::pipeline {

// The pieces of results.json and evaluate's RESULT.json (docs/results-format.md).
// Every coordinate is RAS mm.

// Funnel discs, U (valid triangle ids with their bullseye distance), R, p_1, n_1,
// and the time of each stage.
nlohmann::json evaluationToJson(const PlanEvaluation& evaluation);

// One target's search: status, best plan (plan format), its evaluation, history.
nlohmann::json searchToJson(const TargetSearchResult& result, const NeedleParameters& needle,
                            const Eigen::Vector3d& target);

// U*, R* and R*(alpha) of a search's kept plans (docs/results-format.md,
// "start_region"): each plan with its own R and the plan file written for it
// (`plan_files`, one per plan), and every piece of U* with the plan that certifies it.
nlohmann::json startRegionToJson(const StartRegion& region, const NeedleParameters& needle,
                                 const Eigen::Vector3d& target,
                                 const std::vector<std::string>& plan_files);

// Where a target's region plans are written, relative to the output folder: one
// file per plan of its start region, under plans/region/.
std::vector<std::string> regionPlanFiles(const std::string& target_stem, std::size_t plans);

std::string toString(RadiusLimit limit);

// Name and version of each library a build was made with; the command knows them
// (cli/versions.hpp) and hands them down.
using LibraryVersions = std::vector<std::pair<std::string, std::string>>;

// Software identity and library versions, written into every result.
nlohmann::json softwareJson(const LibraryVersions& libraries);

}  // namespace bullseye::pipeline
