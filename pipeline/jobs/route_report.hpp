#pragma once

#include <nlohmann/json.hpp>

#include "env/airway_tree.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "planning/anytime_search.hpp"

namespace bullseye::pipeline {

// results.json environment.airway_tree: nodes, branches, max_generation,
// traced_voxels, disconnected_voxels, seconds.
nlohmann::json airwayTreeJson(const AirwayTree& tree, double seconds);

// results.json targets[i].route (docs/results-format.md, "The route"): the scope's way
// along the tree to the best plan's p_1 (its triangle's route, env/wall_routes.hpp),
// its generation there, length, narrowest lumen, tightest bend, arrival direction and
// its angle to the needle's heading, and whether the case's bronchoscope fits. Null
// without a plan; {"found": false} when no lumen lies within 3 mm of p_1's triangle.
nlohmann::json routeJson(const BuiltEnvironment& built, const CaseFile& case_file,
                         const TargetSearchResult& search);

}  // namespace bullseye::pipeline
