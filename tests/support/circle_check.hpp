#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "robustness/plan_evaluation.hpp"
#include "robustness/radius_claim.hpp"
#include "robustness/union_region.hpp"

namespace bullseye::testing {

// The claim R makes, checked at every point of its circle to `spacing_mm`: each
// triangle of the wall reached from p_1 inside the circle is covered by a barycentric
// grid of points at most spacing_mm apart, and every grid point strictly inside the
// circle must be certified by the funnel's test of that point alone. Open edges
// inside the circle fail too. Returns the number of points checked.
inline long expectCircleCertified(const PlanEvaluation& e, const InsertionSurface& surface,
                                  double radius_mm, double spacing_mm,
                                  const ValidSurfaceOptions& options = {},
                                  HeadingCertificate* heading = nullptr,
                                  const std::string& what = "R") {
  LandingCertificate own(e.funnel);
  LandingCertificate& certificate = heading != nullptr ? heading->landing() : own;
  const RadiusCircle circle = findRadiusCircle(
      surface, e.surface.start_triangle,
      InsertionPlane{e.surface.insertion_point, e.surface.insertion_normal}, radius_mm);
  EXPECT_FALSE(circle.open_edge_point.has_value())
      << what << " " << radius_mm << " mm reaches past an open edge at "
      << circle.open_edge_point.value_or(Eigen::Vector3d::Zero()).transpose();
  const TriangleMesh& mesh = surface.mesh();
  long checked = 0;
  int failures = 0;
  for (const int triangle : circle.triangles) {
    const auto t = static_cast<std::size_t>(triangle);
    const Eigen::Vector3d a = mesh.corner(t, 0);
    const Eigen::Vector3d b = mesh.corner(t, 1);
    const Eigen::Vector3d c = mesh.corner(t, 2);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing_mm)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const double u = static_cast<double>(i) / n;
        const double v = static_cast<double>(j) / n;
        const Eigen::Vector3d p = a + u * (b - a) + v * (c - a);
        if (!(circle.plane.distance(p) < radius_mm))
          continue;
        ++checked;
        if (!isCertifiedPoint(certificate, p, surface.normal(triangle), options, heading) &&
            ++failures <= 5)
          ADD_FAILURE() << what << " " << radius_mm << " mm covers an uncertified wall point "
                        << p.transpose() << " (triangle " << triangle << ", "
                        << circle.plane.distance(p) << " mm from p_1)";
      }
    }
  }
  EXPECT_EQ(failures, 0) << what << ": uncertified points inside the circle";
  return checked;
}

// The claim R* makes (union_region.hpp), checked like expectCircleCertified: every
// grid point strictly inside the circle about U*'s centre must lie in a piece of U*,
// and the member U* names there must certify it (its landing certificate, and its
// heading certificate when the members have one). Returns the number of points.
inline long expectUnionCircleCertified(const UnionRegion& region,
                                       const std::vector<RegionMember>& members,
                                       const InsertionSurface& surface, double spacing_mm,
                                       const ValidSurfaceOptions& options = {},
                                       const std::string& what = "R*") {
  const ValidInsertionSurface& u = region.surface;
  const double radius = region.radius.radius_mm;
  const RadiusCircle circle = findRadiusCircle(
      surface, u.start_triangle, InsertionPlane{u.insertion_point, u.insertion_normal}, radius);
  EXPECT_FALSE(circle.open_edge_point.has_value()) << what << " reaches past an open edge";
  const TriangleMesh& mesh = surface.mesh();
  long checked = 0;
  int failures = 0;
  for (const int triangle : circle.triangles) {
    const auto t = static_cast<std::size_t>(triangle);
    const Eigen::Vector3d a = mesh.corner(t, 0);
    const Eigen::Vector3d b = mesh.corner(t, 1);
    const Eigen::Vector3d c = mesh.corner(t, 2);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing_mm)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p =
            a + static_cast<double>(i) / n * (b - a) + static_cast<double>(j) / n * (c - a);
        if (!(circle.plane.distance(p) < radius))
          continue;
        ++checked;
        const int member = namedMember(u, triangle, p);
        const bool certified =
            member >= 0 && static_cast<std::size_t>(member) < members.size() &&
            isCertifiedPoint(*members[static_cast<std::size_t>(member)].certifier.landing, p,
                             surface.normal(triangle), options,
                             members[static_cast<std::size_t>(member)].certifier.heading);
        if (!certified && ++failures <= 5)
          ADD_FAILURE() << what << " " << radius << " mm covers wall point " << p.transpose()
                        << " (triangle " << triangle << ", " << circle.plane.distance(p)
                        << " mm from c) that "
                        << (member < 0
                                ? "U* names no member for"
                                : "its member " + std::to_string(member) + " does not certify");
      }
    }
  }
  EXPECT_EQ(failures, 0) << what << ": uncertified points inside the circle";
  return checked;
}

}  // namespace bullseye::testing
