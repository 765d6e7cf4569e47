#include "env/wall_routes.hpp"

#include <limits>
#include <stdexcept>

#include "parallel_for.hpp"

namespace bullseye {

WallRoutes WallRoutes::kept(const std::vector<bool>& keep) const {
  if (keep.size() != size())
    throw std::invalid_argument("wall routes: one flag per triangle is needed");
  WallRoutes out;
  for (std::size_t t = 0; t < size(); ++t) {
    if (!keep[t])
      continue;
    out.nodes.push_back(nodes[t]);
    out.axes.push_back(axes[t]);
    out.narrowest_diameter_mm.push_back(narrowest_diameter_mm[t]);
    out.tightest_bend_radius_mm.push_back(tightest_bend_radius_mm[t]);
  }
  return out;
}

WallRoutes wallRoutes(const AirwayTree& tree, const TriangleMesh& wall,
                      const AirwayRouteOptions& options, int threads) {
  if (tree.nodes.empty())
    throw std::invalid_argument("wall routes: the airway tree has no node");
  const std::size_t count = wall.triangleCount();
  WallRoutes routes;
  routes.nodes.assign(count, -1);
  parallelFor(count, threads, [&](std::size_t t) {
    const Eigen::Vector3d centroid =
        (wall.corner(t, 0) + wall.corner(t, 1) + wall.corner(t, 2)) / 3.0;
    routes.nodes[t] = tree.nodeNear(centroid, options.exit_search_mm);
  });
  // One route per node that some triangle is nearest to.
  std::vector<char> used(tree.nodes.size(), 0);
  for (int n : routes.nodes)
    if (n >= 0)
      used[static_cast<std::size_t>(n)] = 1;
  std::vector<AirwayRoute> per_node(tree.nodes.size());
  parallelFor(tree.nodes.size(), threads, [&](std::size_t n) {
    if (used[n]) {
      per_node[n] = routeToNode(tree, static_cast<int>(n), options);
      per_node[n].path.clear();
      per_node[n].path.shrink_to_fit();
    }
  });
  routes.axes.assign(count, Eigen::Vector3d::Zero());
  routes.narrowest_diameter_mm.assign(count, 0.0);
  routes.tightest_bend_radius_mm.assign(count, std::numeric_limits<double>::infinity());
  for (std::size_t t = 0; t < count; ++t) {
    if (routes.nodes[t] < 0)
      continue;
    const AirwayRoute& route = per_node[static_cast<std::size_t>(routes.nodes[t])];
    routes.axes[t] = route.arrival_direction;
    routes.narrowest_diameter_mm[t] = 2.0 * route.narrowest_radius_mm;
    routes.tightest_bend_radius_mm[t] = route.tightest_bend_radius_mm;
  }
  return routes;
}

}  // namespace bullseye
