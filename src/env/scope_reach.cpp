#include "env/scope_reach.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace bullseye {

ScopeReach scopeReach(const AirwayTree& tree, const WallRoutes& routes, const ScopeSize& scope) {
  if (!scope.limited() || !std::isfinite(scope.outer_diameter_mm) ||
      !std::isfinite(scope.min_bend_radius_mm) || scope.outer_diameter_mm < 0.0 ||
      scope.min_bend_radius_mm < 0.0)
    throw std::invalid_argument(
        "scope reach: the scope needs a positive, finite outer diameter or bending radius");
  if (tree.nodes.empty())
    throw std::invalid_argument("scope reach: the airway tree has no node");
  ScopeReach reach;
  for (const AirwayNode& node : tree.nodes)
    reach.fits_trachea =
        reach.fits_trachea ||
        (node.parent < 0 &&
         scopeFits(2.0 * node.radius_mm, std::numeric_limits<double>::infinity(), scope));
  reach.reached.assign(routes.size(), false);
  for (std::size_t t = 0; t < routes.size(); ++t) {
    reach.reached[t] =
        routes.nodes[t] >= 0 && reach.fits_trachea &&
        scopeFits(routes.narrowest_diameter_mm[t], routes.tightest_bend_radius_mm[t], scope);
    reach.reached_triangles += reach.reached[t] ? 1 : 0;
  }
  return reach;
}

}  // namespace bullseye
