#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "env/airway_route.hpp"
#include "env/airway_tree.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// Each wall triangle's place on the airway tree (issue 34, item 1): the node of the
// lumen nearest its centroid, and the bronchoscope's route there (routeToNode): the
// narrowest lumen and the tightest bend on the way, and the direction the scope
// arrives in, the local airway axis. A triangle's route is the one every point of it
// is given: what the scope reaches (scopeReach) and the axis the aiming device's cone
// is about with planner.aiming_reference: scope_axis.
struct WallRoutes {
  std::vector<int> nodes;  // per triangle: -1 where no lumen lies within exit_search_mm
  // Per triangle: unit, RAS; zero where there is no node or the way has no length.
  std::vector<Eigen::Vector3d> axes;
  std::vector<double> narrowest_diameter_mm;    // 0 where there is no node
  std::vector<double> tightest_bend_radius_mm;  // +infinity: straighter than bend_span_mm

  std::size_t size() const { return nodes.size(); }
  // The routes of the kept triangles, in order (as keepTriangles keeps them).
  WallRoutes kept(const std::vector<bool>& keep) const;
};

// Throws std::invalid_argument for a tree without nodes.
WallRoutes wallRoutes(const AirwayTree& tree, const TriangleMesh& wall,
                      const AirwayRouteOptions& options = {}, int threads = 0);

}  // namespace bullseye
