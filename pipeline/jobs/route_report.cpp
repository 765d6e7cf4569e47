#include "jobs/route_report.hpp"

#include <algorithm>
#include <cmath>

#include "env/airway_route.hpp"
#include "env/structure_mask.hpp"
#include "formats/plan_json.hpp"
#include "geometry/angles.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

AirwayTree airwayTreeOf(const BuiltEnvironment& built) {
  if (!built.structures)
    return {};
  const LabelVolume lumen = structureMask(*built.structures, structure::kAirway);
  if (std::none_of(lumen.data.begin(), lumen.data.end(), [](std::uint8_t v) { return v != 0; }))
    return {};  // a case whose insertion surface is a mesh may have no lumen in the domain
  return extractAirwayTree(lumen);
}

json airwayTreeJson(const AirwayTree& tree, double seconds) {
  return {{"nodes", tree.nodes.size()},
          {"branches", tree.branches.size()},
          {"max_generation", tree.maxGeneration()},
          {"traced_voxels", tree.traced_voxels},
          {"disconnected_voxels", tree.disconnected_voxels},
          {"seconds", seconds}};
}

json routeJson(const AirwayTree& tree, const CaseFile& case_file,
               const TargetSearchResult& search) {
  if (!search.best_plan)
    return json(nullptr);
  const Pose start = search.best_plan->insertionPose();
  const AirwayRoute route = routeTo(tree, start.position);
  if (!route.found)
    return {{"found", false}};
  const double cosine = std::clamp(route.arrival_direction.dot(start.heading()), -1.0, 1.0);
  const double narrowest_diameter = 2.0 * route.narrowest_radius_mm;
  const BronchoscopeSettings& scope = case_file.bronchoscope;
  json fits = nullptr;
  if (scope.outer_diameter_mm > 0.0 || scope.min_bend_radius_mm > 0.0) {
    fits = (scope.outer_diameter_mm <= 0.0 || narrowest_diameter >= scope.outer_diameter_mm) &&
           (scope.min_bend_radius_mm <= 0.0 ||
            route.tightest_bend_radius_mm >= scope.min_bend_radius_mm);
  }
  return {{"found", true},
          {"generation", route.generation},
          {"branch", route.branch},
          {"nodes", route.path.size()},
          {"length_mm", route.length_mm},
          {"exit_offset_mm", route.exit_offset_mm},
          {"narrowest_lumen_diameter_mm", narrowest_diameter},
          {"tightest_bend_radius_mm", std::isfinite(route.tightest_bend_radius_mm)
                                          ? json(route.tightest_bend_radius_mm)
                                          : json(nullptr)},
          {"arrival_direction_ras", toJson(route.arrival_direction)},
          {"scope_to_needle_angle_deg", radiansToDegrees(std::acos(cosine))},
          {"scope_fits", fits}};
}

}  // namespace bullseye::pipeline
