#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include <Eigen/Geometry>

#include "geometry/angles.hpp"
#include "robustness/start_region_ceiling.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

// The root of a decreasing `f` on [lo, hi] by bisection.
double rootOf(const std::function<double(double)>& f, double lo, double hi) {
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The insertion angle and the aiming cone about the normal both `degrees`.
InsertionLimits limits(double degrees) {
  InsertionLimits limits;
  limits.max_insertion_angle_deg = degrees;
  limits.aiming_max_angle_deg = degrees;
  return limits;
}

double turnBound(double distance, const NeedleParameters& needle) {
  return 0.5 * std::asin(std::min(1.0, distance / needle.min_radius_mm));
}

// The bound itself: random curves of curvature <= 1/r_min (the tangent turned about a
// random axis normal to it, piecewise), as long as pi r_min / 2, never leave their
// start with a chord more than 1/2 asin(|chord| / r_min) off the start heading; a
// circular arc, the extremal curve, comes within 1% of it.
TEST(StartRegionCeiling, NoCurvatureBoundedPathTurnsItsChordPastTheBound) {
  const NeedleParameters needle;
  const double r = needle.min_radius_mm;
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double step = 0.05;
  const int steps = static_cast<int>(0.5 * kPi * r / step);
  double tightest = 1e9;
  for (int curve = 0; curve < 200; ++curve) {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    double curvature = 1.0 / r;
    for (int i = 1; i <= steps; ++i) {
      if (i % 200 == 1) {  // a new piece: another bending plane and curvature
        axis = Eigen::Vector3d(unit(random), unit(random), unit(random));
        axis = (axis - axis.dot(tangent) * tangent).normalized();
        curvature = curve % 4 == 0 ? 1.0 / r : (0.5 + 0.5 * std::abs(unit(random))) / r;
      }
      axis = (axis - axis.dot(tangent) * tangent).normalized();
      const Eigen::Vector3d before = tangent;
      tangent = Eigen::AngleAxisd(curvature * step, axis) * tangent;
      position += 0.5 * step * (before + tangent);
      const double chord = position.norm();
      const double angle =
          std::acos(std::clamp(position.dot(Eigen::Vector3d::UnitZ()) / chord, -1.0, 1.0));
      ASSERT_LE(angle, turnBound(chord, needle) + 1e-6) << "curve " << curve << " step " << i;
      if (curve % 4 == 0 && i == steps / 8)  // a plain arc of pi/16
        tightest = std::min(tightest, turnBound(chord, needle) / angle);
    }
  }
  EXPECT_LT(tightest, 1.01);
}

TEST(StartRegionCeiling, AWallFacingAwayCannotBeEntered) {
  const NeedleParameters needle;
  const Eigen::Vector3d target(0, 0, 30);
  EXPECT_TRUE(mayReachTargetFrom(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), target, needle,
                                 limits(10.0)));
  EXPECT_FALSE(mayReachTargetFrom(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ(), target,
                                  needle, limits(90.0)));
  // At 90 degrees plus the turn 1/2 asin(30 / 100) = 8.73 degrees, and just past it.
  const double turn = radiansToDegrees(turnBound(30.0, needle));
  const auto tilted = [](double degrees) {
    const double a = degreesToRadians(degrees);
    return Eigen::Vector3d(std::sin(a), 0.0, std::cos(a));
  };
  EXPECT_TRUE(mayReachTargetFrom(Eigen::Vector3d::Zero(), tilted(90.0 + turn - 0.01), target,
                                 needle, limits(90.0)));
  EXPECT_FALSE(mayReachTargetFrom(Eigen::Vector3d::Zero(), tilted(90.0 + turn + 0.01), target,
                                  needle, limits(90.0)));
  // Beyond the needle's length nothing is reached.
  EXPECT_FALSE(mayReachTargetFrom(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(),
                                  Eigen::Vector3d(0, 0, needle.max_length_mm + 1.0), needle,
                                  limits(90.0)));
}

// A flat wall under the target at height H, an insertion angle of 30 degrees: the
// wall can be entered out to the radius rho* where atan(rho / H) = 30 degrees plus the
// turn at sqrt(rho^2 + H^2); the ceiling lies within a cell beyond it.
TEST(StartRegionCeiling, AFlatWallAllowsTheRadiusWhereItFacesAwayTooFar) {
  const double cell = 0.25;
  const InsertionSurface surface(testing::flatWall(20.0, cell));
  const NeedleParameters needle;
  const double height = 15.0;
  const Eigen::Vector3d target(0, 0, height);
  const double exact = rootOf(
      [&](double rho) {
        return degreesToRadians(30.0) + turnBound(std::hypot(rho, height), needle) -
               std::atan(rho / height);
      },
      0.0, 20.0);
  ASSERT_GT(exact, 10.0);
  ASSERT_LT(exact, 19.0);
  const StartRegionCeiling ceiling =
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(30.0));
  EXPECT_EQ(ceiling.limited_by, StartRegionCeiling::Limit::FacesAway);
  EXPECT_GE(ceiling.radius_mm, exact);
  EXPECT_LE(ceiling.radius_mm, exact + 2.0 * cell);
  EXPECT_FALSE(mayReachTargetFrom(ceiling.limiting_point, Eigen::Vector3d::UnitZ(), target, needle,
                                  limits(30.0)));
  // Several centres at once, each as alone.
  const std::vector<Eigen::Vector3d> centres = {Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 3, 0)};
  const std::vector<StartRegionCeiling> both =
      startRegionCeilings(surface, centres, target, needle, limits(30.0));
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].radius_mm, ceiling.radius_mm);
  EXPECT_EQ(both[1].radius_mm,
            startRegionCeiling(surface, centres[1], target, needle, limits(30.0)).radius_mm);
  EXPECT_LT(both[1].radius_mm, ceiling.radius_mm);  // off centre the wall faces away sooner
  // Aiming about the normal, the aiming cone bounds the certified heading too.
  InsertionLimits aimed;
  aimed.aiming_max_angle_deg = 30.0;
  EXPECT_EQ(startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, aimed).radius_mm,
            ceiling.radius_mm);
  // With 90 degrees the whole square may be entered: its nearest edge at 20 mm.
  const StartRegionCeiling open =
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(90.0));
  EXPECT_EQ(open.limited_by, StartRegionCeiling::Limit::OpenEdge);
  EXPECT_GE(open.radius_mm, 20.0);
  EXPECT_LE(open.radius_mm, 20.0 + cell);
  // A needle too long for the turn bound gets no ceiling.
  NeedleParameters long_needle;
  long_needle.max_length_mm = 0.6 * kPi * long_needle.min_radius_mm;
  const StartRegionCeiling none =
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, long_needle, limits(30.0));
  EXPECT_EQ(none.limited_by, StartRegionCeiling::Limit::NotApplicable);
  EXPECT_TRUE(std::isinf(none.radius_mm));
}

// A bronchus of radius a, the target straight out from its top: around the bronchus
// the wall turns away, and at the angle phi* where its normal is 60 degrees plus the
// turn off the target the circle must stop, at a sin(phi*) in the tangent plane,
// however many plans certify the wall before it. The mesh's facets carry the normals
// of their middles (a facet straddles the top, so the tangent plane is the smooth
// one's), so the ceiling lies within a facet's size of the smooth bronchus's.
TEST(StartRegionCeiling, ANarrowBronchusCapsTheCircleWhereItsWallTurnsAway) {
  const double a = 1.5;
  const double cell = 0.05;
  const InsertionSurface surface(testing::airwayCylinder(a, 3.0 * a + 0.5 * cell, cell));
  const Eigen::Vector3d top(0, 0, a);
  ASSERT_GT(surface.normal(surface.closestPoint(top).triangle).z(), 1.0 - 1e-12);
  const NeedleParameters needle;
  const Eigen::Vector3d target(0, 0, a + 25.0);
  const auto point = [&](double phi) {
    return Eigen::Vector3d(0, a * std::sin(phi), a * std::cos(phi));
  };
  const double phi = rootOf(
      [&](double p) {
        const Eigen::Vector3d normal(0, std::sin(p), std::cos(p));
        const Eigen::Vector3d chord = target - point(p);
        return degreesToRadians(60.0) + turnBound(chord.norm(), needle) -
               std::acos(normal.dot(chord.normalized()));
      },
      0.0, 0.5 * kPi);
  const double exact = a * std::sin(phi);
  ASSERT_LT(exact, 0.95 * a);
  const StartRegionCeiling ceiling = startRegionCeiling(surface, top, target, needle, limits(60.0));
  EXPECT_EQ(ceiling.limited_by, StartRegionCeiling::Limit::FacesAway);
  EXPECT_NEAR(ceiling.radius_mm, exact, 2.0 * cell);
  // With 90 degrees the wall turns away just past the bronchus's side, whose
  // projection, a, every way around must cross.
  const StartRegionCeiling side = startRegionCeiling(surface, top, target, needle, limits(90.0));
  EXPECT_EQ(side.limited_by, StartRegionCeiling::Limit::FacesAway);
  EXPECT_NEAR(side.radius_mm, a, cell);
  EXPECT_GT(std::atan2(std::abs(side.limiting_point.y()), side.limiting_point.z()), 0.5 * kPi);
}

// A closed box every face of which may be entered: the ceiling is its extent.
TEST(StartRegionCeiling, AClosedWallWithoutAFrontierGivesItsExtent) {
  TriangleMesh box;
  for (int i = 0; i < 8; ++i)
    box.vertices.emplace_back(i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0);
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  const InsertionSurface surface(box);
  ASSERT_EQ(surface.adjacency().openEdgeCount(), 0u);
  const StartRegionCeiling ceiling =
      startRegionCeiling(surface, Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(0, 0, 10),
                         NeedleParameters{}, limits(180.0));
  EXPECT_EQ(ceiling.limited_by, StartRegionCeiling::Limit::WholeComponent);
  EXPECT_NEAR(ceiling.radius_mm, std::hypot(1.1, 1.2), 1e-9);
}

// On the flat wall no centre holds more than the one under the target, whose circle
// reaches the radius where the wall faces away too far; the largest ceiling finds it
// within a cell (its centre a triangle's centroid).
TEST(LargestStartRegionCeiling, OnAFlatWallItIsTheCircleUnderTheTarget) {
  const double cell = 1.0;
  const InsertionSurface surface(testing::flatWall(20.0, cell));
  const NeedleParameters needle;
  const Eigen::Vector3d target(0, 0, 15.0);
  const StartRegionCeiling under =
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(30.0));
  const LargestStartRegionCeiling largest =
      largestStartRegionCeiling(surface, target, needle, limits(30.0));
  EXPECT_EQ(largest.ceiling.limited_by, StartRegionCeiling::Limit::FacesAway);
  EXPECT_NEAR(largest.ceiling.radius_mm, under.radius_mm, cell);
  EXPECT_LT(largest.centre.head<2>().norm(), cell);
  EXPECT_GT(largest.centres, 0);
  EXPECT_LT(largest.centres, static_cast<int>(surface.triangleCount()));  // the rim faces away
  // Below the wall the target is out of every needle's reach: nothing to centre on.
  const LargestStartRegionCeiling behind =
      largestStartRegionCeiling(surface, Eigen::Vector3d(0, 0, -15.0), needle, limits(30.0));
  EXPECT_EQ(behind.centres, 0);
  EXPECT_EQ(behind.ceiling.radius_mm, 0.0);
  // A needle too long for the turn bound: no ceiling anywhere.
  NeedleParameters long_needle;
  long_needle.max_length_mm = 0.6 * kPi * long_needle.min_radius_mm;
  EXPECT_TRUE(std::isinf(
      largestStartRegionCeiling(surface, target, long_needle, limits(30.0)).ceiling.radius_mm));
}

// Against brute force: the ceiling about every centroid, each searched alone, on a
// bronchus whose target lies off its axis and past its end (so the best centre is
// not where the symmetry would put it); and no centre tried at random holds more than
// a triangle's size above the largest.
TEST(LargestStartRegionCeiling, IsTheLargestOfEveryCentroidsCeiling) {
  const double a = 2.0;
  const double cell = 0.4;
  const InsertionSurface surface(testing::airwayCylinder(a, 6.0, cell));
  const TriangleMesh& mesh = surface.mesh();
  const NeedleParameters needle;
  const Eigen::Vector3d target(4.0, 1.0, a + 20.0);
  for (const double degrees : {45.0, 90.0}) {
    // Each centroid alone, in a fresh search (no workspace shared between centres).
    double brute = 0.0;
    int entered = 0;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      const Eigen::Vector3d centroid = mesh.centroid(t);
      if (!mayReachTargetFrom(centroid, surface.normal(static_cast<int>(t)), target, needle,
                              limits(degrees)))
        continue;
      ++entered;
      brute = std::max(
          brute, startRegionCeiling(surface, centroid, target, needle, limits(degrees)).radius_mm);
    }
    const LargestStartRegionCeiling largest =
        largestStartRegionCeiling(surface, target, needle, limits(degrees));
    EXPECT_EQ(largest.centres, entered) << degrees;
    EXPECT_EQ(largest.ceiling.radius_mm, brute) << degrees;
    EXPECT_GT(largest.ceiling.radius_mm, 0.5 * a) << degrees;
    std::mt19937_64 random(3);
    std::uniform_real_distribution<double> along(-6.0, 6.0);
    std::uniform_real_distribution<double> around(-kPi, kPi);
    for (int i = 0; i < 200; ++i) {
      const double phi = around(random);
      const Eigen::Vector3d centre(along(random), a * std::sin(phi), a * std::cos(phi));
      EXPECT_LE(startRegionCeiling(surface, centre, target, needle, limits(degrees)).radius_mm,
                largest.ceiling.radius_mm + 2.0 * cell)
          << degrees << " deg, centre " << centre.transpose();
    }
  }
}

// One obstacle point a height h above the wall (its clearance exact both ways): the
// wall within sqrt(d^2 - h^2) of its foot is nearer it than the needle may come (d,
// the needle's radius plus the margin), so no start region about a centre s away
// from the foot holds more than s - sqrt(d^2 - h^2).
struct PointObstacle final : ClearanceField {
  Eigen::Vector3d point;
  explicit PointObstacle(const Eigen::Vector3d& p) : point(p) {}
  double clearance(const Eigen::Vector3d& ras) const override { return (ras - point).norm(); }
  double clearanceAtMost(const Eigen::Vector3d& ras, double) const override {
    return (ras - point).norm();
  }
  double resolution() const override { return 0.5; }
  std::string name() const override { return "point"; }
};

TEST(StartRegionCeiling, WallNearerAnObstacleThanTheNeedleMayComeStopsTheCircle) {
  const double cell = 0.25;
  const InsertionSurface surface(testing::flatWall(20.0, cell));
  const NeedleParameters needle;
  const Eigen::Vector3d target(0, 0, 15.0);
  const double h = 0.3;
  const double d = 1.0;
  const PointObstacle vessel(Eigen::Vector3d(6.0, 0.0, h));
  const CeilingObstacles obstacles{&vessel, d};
  const double exact = 6.0 - std::sqrt(d * d - h * h);
  const StartRegionCeiling ceiling =
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(90.0), obstacles);
  EXPECT_EQ(ceiling.limited_by, StartRegionCeiling::Limit::NearObstacle);
  EXPECT_GE(ceiling.radius_mm, exact - 1e-9);
  EXPECT_LE(ceiling.radius_mm, exact + 2.0 * cell);
  EXPECT_LT((ceiling.limiting_point - vessel.point).norm(), d);
  EXPECT_TRUE(ceiling.hasLimitingPoint());
  // The same wall without the obstacle, or with a field that proves nothing near,
  // goes on to the square's edge.
  const StartRegionCeiling free =
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(90.0));
  EXPECT_EQ(free.limited_by, StartRegionCeiling::Limit::OpenEdge);
  struct Silent final : ClearanceField {
    double clearance(const Eigen::Vector3d&) const override { return 0.0; }
    double resolution() const override { return 0.5; }
    std::string name() const override { return "silent"; }
  } silent;
  EXPECT_EQ(startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(90.0),
                               {&silent, d})
                .radius_mm,
            free.radius_mm);
  // An obstacle farther from the wall than the needle may come blocks nothing.
  const PointObstacle far(Eigen::Vector3d(6.0, 0.0, 1.2 * d));
  EXPECT_EQ(
      startRegionCeiling(surface, Eigen::Vector3d::Zero(), target, needle, limits(90.0), {&far, d})
          .radius_mm,
      free.radius_mm);
  // Anywhere on a smaller wall (every centre searches it all): the best centre lies
  // away from the vessel, and no centroid nearer it than the needle may come is one.
  const InsertionSurface small(testing::flatWall(6.0, 0.5));
  const PointObstacle near_middle(Eigen::Vector3d(2.0, 0.0, h));
  const LargestStartRegionCeiling largest =
      largestStartRegionCeiling(small, target, needle, limits(90.0), {&near_middle, d});
  const LargestStartRegionCeiling largest_free =
      largestStartRegionCeiling(small, target, needle, limits(90.0));
  EXPECT_EQ(largest.ceiling.limited_by, StartRegionCeiling::Limit::NearObstacle);
  EXPECT_LT(largest.ceiling.radius_mm, largest_free.ceiling.radius_mm);
  EXPECT_LT(largest.centres, largest_free.centres);
  EXPECT_GE((largest.centre - near_middle.point).norm(), d);
  EXPECT_GE(largest.ceiling.radius_mm,
            startRegionCeiling(small, Eigen::Vector3d(-2.0, 0.0, 0.0), target, needle, limits(90.0),
                               {&near_middle, d})
                    .radius_mm -
                0.5);
}

}  // namespace
}  // namespace bullseye
