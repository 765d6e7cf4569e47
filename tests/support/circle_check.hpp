#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "robustness/plan_evaluation.hpp"
#include "robustness/radius_claim.hpp"
#include "robustness/union_region.hpp"

namespace bullseye::testing {

// Every point strictly inside a circle of the wall, to `spacing_mm`: each triangle
// the wall reached from the centre inside the circle holds is covered by a barycentric
// grid of points at most spacing_mm apart, and `check(point, triangle)` is asked of
// every grid point inside the circle; it returns false for a point that fails. Open
// edges inside the circle fail too. Returns the number of points checked.
template <typename Check>
long expectEveryCirclePoint(const InsertionSurface& surface, int start_triangle,
                            const InsertionPlane& plane, double radius_mm, double spacing_mm,
                            const std::string& what, Check check) {
  const RadiusCircle circle = findRadiusCircle(surface, start_triangle, plane, radius_mm);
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
        const Eigen::Vector3d p =
            a + static_cast<double>(i) / n * (b - a) + static_cast<double>(j) / n * (c - a);
        if (!(plane.distance(p) < radius_mm))
          continue;
        ++checked;
        if (!check(p, triangle) && ++failures <= 5)
          ADD_FAILURE() << what << " " << radius_mm << " mm covers wall point " << p.transpose()
                        << " (triangle " << triangle << ", " << plane.distance(p)
                        << " mm from the centre) that is not certified";
      }
    }
  }
  EXPECT_EQ(failures, 0) << what << ": uncertified points inside the circle";
  return checked;
}

// The claim R makes, checked at every point of its circle to `spacing_mm`: every grid
// point strictly inside the circle must be certified by the funnel's test of that
// point alone.
inline long expectCircleCertified(const PlanEvaluation& e, const InsertionSurface& surface,
                                  double radius_mm, double spacing_mm,
                                  const ValidSurfaceOptions& options = {},
                                  HeadingCertificate* heading = nullptr,
                                  const std::string& what = "R") {
  LandingCertificate own(e.funnel);
  LandingCertificate& certificate = heading != nullptr ? heading->landing() : own;
  return expectEveryCirclePoint(
      surface, e.surface.start_triangle,
      InsertionPlane{e.surface.insertion_point, e.surface.insertion_normal}, radius_mm, spacing_mm,
      what, [&](const Eigen::Vector3d& p, int triangle) {
        return isCertifiedPoint(certificate, p, triangle, surface.normal(triangle), options,
                                heading);
      });
}

// The claim R* makes (union_region.hpp), checked the same way: every grid point
// strictly inside the circle about U*'s centre must lie in a piece of U*, and the
// member U* names there must certify it (its landing certificate, and its heading
// certificate when the members have one).
inline long expectUnionCircleCertified(const UnionRegion& region,
                                       const std::vector<RegionMember>& members,
                                       const InsertionSurface& surface, double spacing_mm,
                                       const ValidSurfaceOptions& options = {},
                                       const std::string& what = "R*") {
  const ValidInsertionSurface& u = region.surface;
  return expectEveryCirclePoint(
      surface, u.start_triangle, InsertionPlane{u.insertion_point, u.insertion_normal},
      region.radius.radius_mm, spacing_mm, what, [&](const Eigen::Vector3d& p, int triangle) {
        const int member = namedMember(u, triangle, p);
        if (member < 0 || static_cast<std::size_t>(member) >= members.size())
          return false;
        const WallCertifier& c = members[static_cast<std::size_t>(member)].certifier;
        return isCertifiedPoint(*c.landing, p, triangle, surface.normal(triangle), options,
                                c.heading);
      });
}

}  // namespace bullseye::testing
