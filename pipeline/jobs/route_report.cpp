#include "jobs/route_report.hpp"

#include <algorithm>
#include <cmath>

#include "env/airway_route.hpp"
#include "formats/plan_json.hpp"
#include "geometry/angles.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

json airwayTreeJson(const AirwayTree& tree, double seconds) {
  return {{"nodes", tree.nodes.size()},
          {"branches", tree.branches.size()},
          {"max_generation", tree.maxGeneration()},
          {"traced_voxels", tree.traced_voxels},
          {"disconnected_voxels", tree.disconnected_voxels},
          {"seconds", seconds}};
}

json routeJson(const BuiltEnvironment& built, const CaseFile& case_file,
               const TargetSearchResult& search) {
  if (!search.best_plan)
    return json(nullptr);
  if (!built.airway_tree || !built.wall_routes)
    return {{"found", false}};
  const Pose start = search.best_plan->insertionPose();
  const auto triangle =
      static_cast<std::size_t>(built.environment.surface->closestPoint(start.position).triangle);
  const AirwayTree& tree = *built.airway_tree;
  const AirwayRoute route = routeToNode(tree, built.wall_routes->nodes.at(triangle));
  if (!route.found)
    return {{"found", false}};
  const double exit_offset =
      (start.position - tree.nodes[static_cast<std::size_t>(route.node)].ras).norm();
  const double cosine = std::clamp(route.arrival_direction.dot(start.heading()), -1.0, 1.0);
  const double narrowest_diameter = 2.0 * route.narrowest_radius_mm;
  const ScopeSize scope{case_file.bronchoscope.outer_diameter_mm,
                        case_file.bronchoscope.min_bend_radius_mm};
  // The centreline of the way and its forks (where the generation grows), for the
  // virtual bronchoscopy.
  json centreline = json::array();
  json forks = json::array();
  int generation = -1;
  for (std::size_t k = 0; k < route.path.size(); ++k) {
    const AirwayNode& node = tree.nodes[static_cast<std::size_t>(route.path[k])];
    centreline.push_back(toJson(node.ras));
    const int g = tree.branches[static_cast<std::size_t>(node.branch)].generation;
    if (k > 0 && g > generation)
      forks.push_back({{"index", k}, {"generation", g}});
    generation = g;
  }
  return {{"found", true},
          {"generation", route.generation},
          {"branch", route.branch},
          {"nodes", route.path.size()},
          {"length_mm", route.length_mm},
          {"exit_offset_mm", exit_offset},
          {"narrowest_lumen_diameter_mm", narrowest_diameter},
          {"tightest_bend_radius_mm", std::isfinite(route.tightest_bend_radius_mm)
                                          ? json(route.tightest_bend_radius_mm)
                                          : json(nullptr)},
          {"arrival_direction_ras", toJson(route.arrival_direction)},
          {"scope_to_needle_angle_deg", radiansToDegrees(std::acos(cosine))},
          {"scope_fits", scope.limited() ? json(scopeFits(narrowest_diameter,
                                                          route.tightest_bend_radius_mm, scope))
                                         : json(nullptr)},
          {"centreline_ras", centreline},
          {"forks", forks}};
}

}  // namespace bullseye::pipeline
