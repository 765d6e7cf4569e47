#include "env/airway_route.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace bullseye {

namespace {

// The radius of the circle through a, b, c; +infinity for collinear points.
double circumradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double twice_area = (b - a).cross(c - a).norm();
  if (!(twice_area > 1e-12))
    return std::numeric_limits<double>::infinity();
  return (b - a).norm() * (c - b).norm() * (a - c).norm() / (2.0 * twice_area);
}

}  // namespace

AirwayRoute routeTo(const AirwayTree& tree, const Eigen::Vector3d& exit_ras,
                    const AirwayRouteOptions& options) {
  AirwayRoute route = routeToNode(tree, tree.nodeNear(exit_ras, options.exit_search_mm), options);
  if (route.found)
    route.exit_offset_mm = (exit_ras - tree.nodes[static_cast<std::size_t>(route.node)].ras).norm();
  return route;
}

bool scopeFits(double narrowest_diameter_mm, double tightest_bend_radius_mm,
               const ScopeSize& scope) {
  return (scope.outer_diameter_mm <= 0.0 || narrowest_diameter_mm >= scope.outer_diameter_mm) &&
         (scope.min_bend_radius_mm <= 0.0 || tightest_bend_radius_mm >= scope.min_bend_radius_mm);
}

AirwayRoute routeToNode(const AirwayTree& tree, int exit_node, const AirwayRouteOptions& options) {
  AirwayRoute route;
  if (exit_node < 0 || static_cast<std::size_t>(exit_node) >= tree.nodes.size())
    return route;
  route.node = exit_node;
  route.found = true;
  const AirwayNode& exit = tree.nodes[static_cast<std::size_t>(route.node)];
  route.branch = exit.branch;
  route.generation = tree.branches[static_cast<std::size_t>(exit.branch)].generation;
  for (int n = route.node; n >= 0; n = tree.nodes[static_cast<std::size_t>(n)].parent)
    route.path.push_back(n);
  std::reverse(route.path.begin(), route.path.end());
  // Arc length along the polyline at each node of the way.
  std::vector<Eigen::Vector3d> points;
  std::vector<double> along;
  route.narrowest_radius_mm = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < route.path.size(); ++k) {
    const AirwayNode& node = tree.nodes[static_cast<std::size_t>(route.path[k])];
    along.push_back(points.empty() ? 0.0 : along.back() + (node.ras - points.back()).norm());
    points.push_back(node.ras);
    // The lumen the scope passes to reach the exit's piece: the piece itself may be the
    // thin cap of a branch's rounded end, which the needle crosses, not the scope.
    if (k + 1 < route.path.size() || route.path.size() == 1)
      route.narrowest_radius_mm = std::min(route.narrowest_radius_mm, node.radius_mm);
  }
  route.length_mm = along.back();
  // The point of the way at arc length s (linear between nodes).
  const auto at = [&](double s) {
    const auto upper = std::lower_bound(along.begin(), along.end(), s);
    if (upper == along.begin())
      return points.front();
    if (upper == along.end())
      return points.back();
    const auto k = static_cast<std::size_t>(upper - along.begin());
    const double gap = along[k] - along[k - 1];
    const double t = gap > 0.0 ? (s - along[k - 1]) / gap : 0.0;
    return Eigen::Vector3d(points[k - 1] + t * (points[k] - points[k - 1]));
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double s = along[k];
    if (s - options.bend_span_mm < 0.0 || s + options.bend_span_mm > route.length_mm)
      continue;
    route.tightest_bend_radius_mm = std::min(
        route.tightest_bend_radius_mm,
        circumradius(at(s - options.bend_span_mm), points[k], at(s + options.bend_span_mm)));
  }
  const Eigen::Vector3d back = at(std::max(0.0, route.length_mm - options.axis_span_mm));
  const Eigen::Vector3d way = points.back() - back;
  if (way.norm() > 1e-9)
    route.arrival_direction = way.normalized();
  return route;
}

}  // namespace bullseye
