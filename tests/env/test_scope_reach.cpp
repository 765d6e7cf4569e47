#include "env/scope_reach.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "geometry/angles.hpp"

namespace bullseye {
namespace {

// An analytic airway at 0.5 mm voxels (z superior): a trachea of radius 6 mm from
// the top down to z = 20, a wide bronchus (radius 4.5) leaving it along +x, and a
// narrow one (radius 1.5) along -x that opens into a wide chamber (a ball of radius
// 6): wide enough for the scope, but only through the narrow neck.
struct Airway {
  LabelVolume lumen;
  TriangleMesh wall;
  std::vector<int> part;  // of each wall triangle
};
enum Part { kTrachea = 0, kWideBronchus, kNeck, kChamber, kParts };

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

Airway analyticAirway() {
  GridGeometry g;
  g.spacing = {0.5, 0.5, 0.5};
  g.origin = {-32.0, -10.0, 14.0};
  g.size = {137, 41, 93};
  Airway a;
  a.lumen = LabelVolume(g, 0);
  const Eigen::Vector3d junction(0, 0, 25);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d p = g.rasFromIndex(Eigen::Vector3d(i, j, k));
        const bool inside =
            segmentDistance(p, Eigen::Vector3d(0, 0, 20), Eigen::Vector3d(0, 0, 70)) < 6.0 ||
            segmentDistance(p, junction, Eigen::Vector3d(30, 0, 25)) < 4.5 ||
            segmentDistance(p, junction, Eigen::Vector3d(-17, 0, 25)) < 1.5 ||
            (p - Eigen::Vector3d(-22, 0, 25)).norm() < 6.0;
        a.lumen.at(i, j, k) = inside ? 1 : 0;
      }
  // Tiny wall triangles at known places of each part.
  auto add = [&](const Eigen::Vector3d& p, int part) {
    const int v = static_cast<int>(a.wall.vertices.size());
    a.wall.vertices.push_back(p);
    a.wall.vertices.push_back(p + Eigen::Vector3d(0.05, 0, 0));
    a.wall.vertices.push_back(p + Eigen::Vector3d(0, 0.05, 0));
    a.wall.triangles.push_back({v, v + 1, v + 2});
    a.part.push_back(part);
  };
  for (int n = 0; n < 12; ++n) {
    const double t = 2.0 * kPi * n / 12;
    add(Eigen::Vector3d(6.0 * std::cos(t), 6.0 * std::sin(t), 45.0), kTrachea);
    add(Eigen::Vector3d(15.0, 4.5 * std::cos(t), 25.0 + 4.5 * std::sin(t)), kWideBronchus);
    add(Eigen::Vector3d(-10.0, 1.5 * std::cos(t), 25.0 + 1.5 * std::sin(t)), kNeck);
    add(Eigen::Vector3d(-22.0 - 6.0 * std::abs(std::cos(t)), 6.0 * std::sin(t) * 0.5, 25.0),
        kChamber);
  }
  return a;
}

std::vector<int> reachedPerPart(const Airway& a, double diameter) {
  ScopeReachOptions options;
  options.outer_diameter_mm = diameter;
  const ScopeReach reach = scopeReach(a.lumen, a.wall, options);
  EXPECT_EQ(reach.reached.size(), a.wall.triangleCount());
  std::vector<int> count(kParts, 0);
  for (std::size_t t = 0; t < reach.reached.size(); ++t)
    count[static_cast<std::size_t>(a.part[t])] += reach.reached[t] ? 1 : 0;
  return count;
}

// A 6 mm scope passes the trachea into the wide bronchus; the narrow neck stops it,
// so the wide chamber behind the neck is out of reach too. A 2 mm scope passes
// everywhere; one wider than the trachea enters nowhere.
TEST(ScopeReach, TheScopeReachesWhatIsWideEnoughAllTheWay) {
  const Airway a = analyticAirway();
  EXPECT_EQ(reachedPerPart(a, 6.0), (std::vector<int>{12, 12, 0, 0}));
  EXPECT_EQ(reachedPerPart(a, 2.0), (std::vector<int>{12, 12, 12, 12}));
  ScopeReachOptions too_wide;
  too_wide.outer_diameter_mm = 13.0;
  const ScopeReach none = scopeReach(a.lumen, a.wall, too_wide);
  EXPECT_EQ(none.seed_voxels, 0U);
  EXPECT_EQ(none.reached_voxels, 0U);
  for (bool r : none.reached)
    EXPECT_FALSE(r);
}

// A wider scope never reaches more wall.
TEST(ScopeReach, ReachShrinksAsTheScopeWidens) {
  const Airway a = analyticAirway();
  std::vector<bool> previous(a.wall.triangleCount(), true);
  for (double d : {1.0, 2.5, 4.0, 6.0, 8.0, 9.5, 11.0}) {
    SCOPED_TRACE(d);
    ScopeReachOptions options;
    options.outer_diameter_mm = d;
    const ScopeReach reach = scopeReach(a.lumen, a.wall, options);
    for (std::size_t t = 0; t < previous.size(); ++t)
      EXPECT_TRUE(previous[t] || !reach.reached[t]) << "triangle " << t;
    previous = reach.reached;
  }
}

TEST(ScopeReach, BadInputsAreRefused) {
  const Airway a = analyticAirway();
  ScopeReachOptions options;
  EXPECT_THROW(scopeReach(a.lumen, a.wall, options), std::invalid_argument);
  options.outer_diameter_mm = 3.0;
  EXPECT_THROW(scopeReach(LabelVolume(a.lumen.grid, 0), a.wall, options), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
