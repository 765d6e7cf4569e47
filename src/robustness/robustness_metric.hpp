#pragma once

#include "env/insertion_surface.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

// What bounds R: the nearest invalid item seen from p_1 in the tangent plane.
enum class RadiusLimit { None, RejectedTriangle, OpenEdge, EmptySurface, WholeComponentValid };

struct RobustnessRadius {
  double radius_mm = 0.0;  // R
  RadiusLimit limited_by = RadiusLimit::None;
  int limiting_triangle = -1;  // for RejectedTriangle
};

struct RadiusOptions {
  // Frontier triangles are refined until the invalid pieces that bound R are at most
  // this large (enclosing radius), so R does not depend on the tessellation.
  double refine_to_mm = 0.05;
  int max_depth = 16;  // 4^depth pieces at most per triangle
};

// Metric R (eq. 1 with eq. 2): the distance, in the plane through p_1 normal to n_1,
// from p_1 to the nearest point of the frontier that is not a valid insertion point.
// The frontier is the rejected triangles next to U and U's open mesh edges;
// triangles never reached by the search (the far wall of the airway, other
// branches) say nothing about reachability and are not counted (DESIGN.md 3.4).
// A rejected triangle is the paper's ||g' - p_1|| - r_triangle only as a first bound:
// it is split into four (edge midpoints) while it could still bound R, the pieces
// that pass classifyPatch are valid points, and a piece at most refine_to_mm large
// that fails counts with ||g' - p_1|| - r_piece (projection is 1-Lipschitz, so every
// bound is conservative). Edges count at their nearest projected point. When U has
// no invalid neighbour at all, R is the extent of U in that plane. An empty U gives
// R = 0. With `heading`, `valid` is U(alpha) and the pieces are tested for it too:
// R(alpha).
RobustnessRadius computeRobustnessRadius(const ValidInsertionSurface& valid,
                                         const InsertionSurface& surface,
                                         LandingCertificate& certificate,
                                         const ValidSurfaceOptions& surface_options = {},
                                         const RadiusOptions& options = {},
                                         HeadingCertificate* heading = nullptr);

// The projection of eq. 2: g' = g - ((g - p_1) . n_1) n_1, n_1 a unit vector.
Eigen::Vector3d projectOntoInsertionPlane(const Eigen::Vector3d& g, const Eigen::Vector3d& p1,
                                          const Eigen::Vector3d& n1);

}  // namespace bullseye
