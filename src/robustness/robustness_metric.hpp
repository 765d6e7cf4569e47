#pragma once

#include "geometry/triangle_mesh.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

// What bounds R: the nearest invalid item seen from p_1 in the tangent plane.
enum class RadiusLimit { None, RejectedTriangle, OpenEdge, EmptySurface, WholeComponentValid };

struct RobustnessRadius {
  double radius_mm = 0.0;  // R
  RadiusLimit limited_by = RadiusLimit::None;
  int limiting_triangle = -1;  // for RejectedTriangle
};

// Metric R (eq. 1 with eq. 2): project the rejected frontier triangles' centroids and
// U's open mesh edges onto the plane through p_1 normal to n_1, and take the largest
// w with ||g' - p_1|| - r_triangle > w for all of them (edges count with r = 0 at
// their nearest projected point). Triangles never reached by the search (the far
// wall of the airway, other branches) say nothing about reachability and are not
// counted (DESIGN.md 3.4). When U has no invalid neighbour at all, R is the extent
// of U in that plane. An empty U gives R = 0.
RobustnessRadius computeRobustnessRadius(const ValidInsertionSurface& surface,
                                         const TriangleMesh& mesh);

// The projection of eq. 2: g' = g - ((g - p_1) . n_1) n_1, n_1 a unit vector.
Eigen::Vector3d projectOntoInsertionPlane(const Eigen::Vector3d& g, const Eigen::Vector3d& p1,
                                          const Eigen::Vector3d& n1);

}  // namespace bullseye
