#pragma once

#include "env/insertion_surface.hpp"
#include "robustness/insertion_plane.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

// What bounds R: the nearest invalid item seen from p_1 in the tangent plane.
// PlanCollides: the plan itself passes closer to an obstacle than the needle radius,
// so it certifies nothing (R = 0, U empty).
enum class RadiusLimit {
  None,
  RejectedTriangle,
  OpenEdge,
  EmptySurface,
  WholeComponentValid,
  PlanCollides
};

struct RobustnessRadius {
  double radius_mm = 0.0;  // R
  RadiusLimit limited_by = RadiusLimit::None;
  int limiting_triangle = -1;  // for RejectedTriangle
};

// Metric R (eq. 1 with eq. 2): the distance, in the plane through p_1 normal to n_1,
// from p_1 to the nearest point of U's frontier: the invalid pieces the closed search
// classified (findValidInsertionSurface; each counts with ||g' - p_1|| - r_piece, a
// lower bound of its points' projected distance since projection is 1-Lipschitz) and
// the open mesh edges of U's triangles, at their nearest projected point. Triangles
// never reached by the search (the far wall of the airway, other branches) say
// nothing about reachability and are not counted (DESIGN.md 3.4): the search stops
// only at invalid pieces and open edges, so every wall point within R of p_1 that is
// reached from p_1 along the wall inside the circle lies in U. When the search
// exhausted its component without either, R is U's extent in that plane
// (WholeComponentValid). An empty U gives R = 0. With U(alpha) from the heading
// certificate's search this is R(alpha).
RobustnessRadius computeRobustnessRadius(const ValidInsertionSurface& valid,
                                         const InsertionSurface& surface);

}  // namespace bullseye
