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

struct Reach {
  AirwayTree tree;
  WallRoutes routes;
};

Reach routesOf(const Airway& a) {
  Reach r;
  r.tree = extractAirwayTree(a.lumen);
  r.routes = wallRoutes(r.tree, a.wall);
  return r;
}

std::vector<int> reachedPerPart(const Airway& a, const ScopeSize& scope) {
  const Reach r = routesOf(a);
  const ScopeReach reach = scopeReach(r.tree, r.routes, scope);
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
  EXPECT_EQ(reachedPerPart(a, {6.0, 0.0}), (std::vector<int>{12, 12, 0, 0}));
  EXPECT_EQ(reachedPerPart(a, {2.0, 0.0}), (std::vector<int>{12, 12, 12, 12}));
  const Reach r = routesOf(a);
  const ScopeReach none = scopeReach(r.tree, r.routes, {13.0, 0.0});
  EXPECT_FALSE(none.fits_trachea);
  EXPECT_EQ(none.reached_triangles, 0U);
  for (bool reached : none.reached)
    EXPECT_FALSE(reached);
}

// The trachea is straight; every way into a bronchus turns through a right angle at
// the junction, a bend of a few millimetres' radius: a scope that cannot bend that
// tightly stays in the trachea.
TEST(ScopeReach, AStiffScopeStaysWhereTheWayIsStraight) {
  const Airway a = analyticAirway();
  EXPECT_EQ(reachedPerPart(a, {0.0, 100.0}), (std::vector<int>{12, 0, 0, 0}));
  EXPECT_EQ(reachedPerPart(a, {0.0, 0.5}), (std::vector<int>{12, 12, 12, 12}));
}

// Each wall triangle's route arrives along its airway: down the trachea, out along
// the bronchi; the routes of kept triangles are theirs.
TEST(WallRoutes, EachTriangleArrivesAlongItsAirway) {
  const Airway a = analyticAirway();
  const Reach r = routesOf(a);
  ASSERT_EQ(r.routes.size(), a.wall.triangleCount());
  const Eigen::Vector3d expected[kParts] = {-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
                                            -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX()};
  for (std::size_t t = 0; t < r.routes.size(); ++t) {
    SCOPED_TRACE(t);
    ASSERT_GE(r.routes.nodes[t], 0);
    EXPECT_NEAR(r.routes.axes[t].norm(), 1.0, 1e-9);
    const auto part = static_cast<std::size_t>(a.part[t]);
    if (part == kChamber)
      continue;  // the way into the ball ends anywhere in it
    EXPECT_GT(r.routes.axes[t].dot(expected[part]), std::cos(0.35)) << r.routes.axes[t].transpose();
  }
  std::vector<bool> keep(r.routes.size(), false);
  keep[3] = keep[7] = true;
  const WallRoutes kept = r.routes.kept(keep);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept.nodes[1], r.routes.nodes[7]);
  EXPECT_EQ(kept.axes[0], r.routes.axes[3]);
  EXPECT_THROW(r.routes.kept({true}), std::invalid_argument);
}

// A wider scope never reaches more wall.
TEST(ScopeReach, ReachShrinksAsTheScopeWidens) {
  const Airway a = analyticAirway();
  const Reach r = routesOf(a);
  std::vector<bool> previous(a.wall.triangleCount(), true);
  for (double d : {1.0, 2.5, 4.0, 6.0, 8.0, 9.5, 11.0}) {
    SCOPED_TRACE(d);
    const ScopeReach reach = scopeReach(r.tree, r.routes, {d, 0.0});
    for (std::size_t t = 0; t < previous.size(); ++t)
      EXPECT_TRUE(previous[t] || !reach.reached[t]) << "triangle " << t;
    previous = reach.reached;
  }
}

TEST(ScopeReach, BadInputsAreRefused) {
  const Airway a = analyticAirway();
  const Reach r = routesOf(a);
  EXPECT_THROW(scopeReach(r.tree, r.routes, {0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(scopeReach(r.tree, r.routes, {-1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(scopeReach(AirwayTree{}, r.routes, {3.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(wallRoutes(AirwayTree{}, a.wall), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
