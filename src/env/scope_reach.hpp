#pragma once

#include <vector>

#include "env/airway_route.hpp"
#include "env/airway_tree.hpp"
#include "env/wall_routes.hpp"

namespace bullseye {

// Which airway wall a bronchoscope can bring the needle to (issue 34, item 2): a wall
// triangle is reached when the scope fits its route (WallRoutes) all the way from the
// trachea's top: the lumen never narrower than the scope's outer diameter (each
// centreline node's radius is the largest free radius of its shell's voxels) and, with a bending
// radius, no bend of the centreline tighter than it. Triangles with no lumen within
// AirwayRouteOptions::exit_search_mm are not reached.
struct ScopeReach {
  std::vector<bool> reached;  // per wall triangle
  bool fits_trachea = false;  // the scope fits the lumen at its superior end
  std::size_t reached_triangles = 0;
};

// Throws std::invalid_argument for a scope that is not limited (no diameter, no
// bending radius), or a tree without nodes.
ScopeReach scopeReach(const AirwayTree& tree, const WallRoutes& routes, const ScopeSize& scope);

}  // namespace bullseye
