#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "env/insertion_surface.hpp"
#include "robustness/heading_certificate.hpp"
#include "robustness/insertion_plane.hpp"
#include "robustness/landing_certificate.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

// The claim R makes (DESIGN.md 3.4): every point of the wall within R of p_1 in the
// insertion plane (eq. 2), reached from p_1 along the wall without leaving that
// circle, is a certified insertion point. These functions look at that claim from
// outside the search that made it.

// The wall inside R's circle: the triangles reached from the start triangle across
// edges that pass inside the circle. A triangle meets the circle's cylinder in one
// convex piece, so these are exactly the triangles the wall inside the circle
// touches (a path through a vertex inside the circle also crosses the edges next to
// it inside the circle).
struct RadiusCircle {
  InsertionPlane plane;
  double radius_mm = 0.0;
  std::vector<int> triangles;
  double area_mm2 = 0.0;  // of `triangles`, whole
  // The nearest point of an open edge of `triangles` when it lies inside the
  // circle: the wall ends there, so a physician aiming within R may miss the wall.
  std::optional<Eigen::Vector3d> open_edge_point;
};
// An empty circle for start_triangle < 0 or radius_mm <= 0.
RadiusCircle findRadiusCircle(const InsertionSurface& surface, int start_triangle,
                              const InsertionPlane& plane, double radius_mm);

struct CirclePoint {
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the wall, RAS mm
  double projected_mm = 0.0;                        // its distance from p_1 in the plane
};
// Up to `count` points uniform by area over the circle's wall: drawn from its
// triangles and kept when strictly inside the circle (at most 100 draws a point).
std::vector<CirclePoint> sampleRadiusCircle(const RadiusCircle& circle,
                                            const InsertionSurface& surface, int count,
                                            std::uint64_t seed);

// Whether one wall point is certified: the funnel's test of the point alone (no
// extent) with its triangle's normal (and aiming axis), under the heading certificate too when
// given.
bool isCertifiedPoint(LandingCertificate& certificate, const Eigen::Vector3d& point, int triangle,
                      const Eigen::Vector3d& normal, const ValidSurfaceOptions& options,
                      HeadingCertificate* heading = nullptr);

}  // namespace bullseye
