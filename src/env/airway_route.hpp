#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "env/airway_tree.hpp"

namespace bullseye {

// The bronchoscope's way to an exit point on the airway wall along the airway tree
// (issue 34, item 2): the centreline from the trachea's top to the node of the lumen
// nearest the exit point.
struct AirwayRouteOptions {
  double exit_search_mm = 3.0;  // the lumen voxel nearest the exit point, within this
  double axis_span_mm = 5.0;    // the arrival direction: over this much centreline
  double bend_span_mm = 5.0;    // a bend: the circle through points this far either side
};

struct AirwayRoute {
  bool found = false;  // false: no lumen within exit_search_mm of the exit point
  int node = -1;       // the exit point's node
  int branch = -1;
  int generation = 0;
  std::vector<int> path;        // nodes from the trachea's top to `node`
  double length_mm = 0.0;       // along the centreline polyline of `path`
  double exit_offset_mm = 0.0;  // from the last node to the exit point
  // The smallest node radius on the way to the exit's node (the node itself left out:
  // at a branch's rounded end it is a thin cap the needle crosses, not the scope).
  double narrowest_radius_mm = 0.0;
  // The smallest radius of the circle through three centreline points bend_span_mm
  // apart along the way; +infinity when the way is straighter or shorter than that.
  double tightest_bend_radius_mm = std::numeric_limits<double>::infinity();
  // Unit, RAS: the centreline's direction over its last axis_span_mm, the way the
  // scope arrives.
  Eigen::Vector3d arrival_direction = Eigen::Vector3d::Zero();
};

AirwayRoute routeTo(const AirwayTree& tree, const Eigen::Vector3d& exit_ras,
                    const AirwayRouteOptions& options = {});
// The same way to a node of the tree (exit_offset_mm 0); not found for -1.
AirwayRoute routeToNode(const AirwayTree& tree, int node, const AirwayRouteOptions& options = {});

// What a bronchoscope fits through: a lumen at least its outer diameter wide all the way
// and no bend tighter than its bending radius (either 0: not limited).
struct ScopeSize {
  double outer_diameter_mm = 0.0;
  double min_bend_radius_mm = 0.0;
  bool limited() const { return outer_diameter_mm > 0.0 || min_bend_radius_mm > 0.0; }
};
bool scopeFits(double narrowest_diameter_mm, double tightest_bend_radius_mm,
               const ScopeSize& scope);

}  // namespace bullseye
