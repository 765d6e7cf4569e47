#include "geometry/steering.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/angles.hpp"

namespace bullseye {
namespace {

TEST(Steering, StraightAhead) {
  const SteeringArc arc = steerToPoint(Pose(), Eigen::Vector3d(0, 0, 42));
  EXPECT_TRUE(arc.ahead);
  EXPECT_FALSE(arc.radius < kStraight);
  EXPECT_DOUBLE_EQ(arc.length, 42.0);
  EXPECT_TRUE(arc.feasible(100.0));
}

TEST(Steering, QuarterCircleToAKnownPoint) {
  const double r = 100.0;
  const SteeringArc arc = steerToPoint(Pose(), Eigen::Vector3d(r, 0, r));
  EXPECT_NEAR(arc.radius, r, 1e-9);
  EXPECT_NEAR(arc.length, r * kPi / 2.0, 1e-9);
  EXPECT_NEAR(arc.turn_angle, kPi / 2.0, 1e-12);
  EXPECT_TRUE(arc.feasible(r));
  EXPECT_FALSE(arc.feasible(r + 1.0));
}

TEST(Steering, PassesThroughThePointWithTheRightTangent) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-80.0, 80.0);
  const Pose tip(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix(),
                 Eigen::Vector3d(10, -20, 30));
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d point =
        tip.position + Eigen::Vector3d(coord(rng), coord(rng), coord(rng));
    const SteeringArc steer = steerToPoint(tip, point);
    const Arc arc = steer.fromPose(tip);
    EXPECT_NEAR((arc.end().position - point).norm(), 0.0, 1e-8);
    // Tangent at the start is the tip's heading, by construction of Arc.
    EXPECT_NEAR((arc.tangentAt(0.0) - tip.heading()).norm(), 0.0, 1e-12);
    // The end tangent obeys the chord reflection law of a circle: it mirrors the
    // start heading about the chord direction.
    const Eigen::Vector3d chord = (point - tip.position).normalized();
    const Eigen::Vector3d mirrored = 2.0 * chord.dot(tip.heading()) * chord - tip.heading();
    EXPECT_NEAR((arc.end().heading() - mirrored).norm(), 0.0, 1e-8);
    EXPECT_EQ(steer.ahead, (point - tip.position).dot(tip.heading()) > 0.0);
  }
}

TEST(Steering, PointsBehindOrTooTightAreInfeasible) {
  EXPECT_FALSE(steerToPoint(Pose(), Eigen::Vector3d(5, 0, -10)).feasible(100.0));
  EXPECT_FALSE(steerToPoint(Pose(), Eigen::Vector3d(0, 0, -10)).feasible(100.0));
  // 10 mm sideways at 10 mm ahead needs r = 10 mm.
  const SteeringArc tight = steerToPoint(Pose(), Eigen::Vector3d(10, 0, 10));
  EXPECT_NEAR(tight.radius, 10.0, 1e-9);
  EXPECT_FALSE(tight.feasible(100.0));
}

// The planner filters nodes with canSteerTo and builds arcs only for those that
// pass: the two must agree everywhere, the straight, behind and coincident cases too.
TEST(Steering, CanSteerToAgreesWithTheArcsFeasibility) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> coord(-60.0, 60.0);
  const Pose tip(Eigen::AngleAxisd(-1.1, Eigen::Vector3d(2, -1, 3).normalized()).toRotationMatrix(),
                 Eigen::Vector3d(-5, 7, 12));
  const double radii[] = {0.0, 20.0, 60.0, 100.0, 400.0};
  int feasible = 0;
  for (int i = 0; i < 4000; ++i) {
    Eigen::Vector3d point = tip.position + Eigen::Vector3d(coord(rng), coord(rng), coord(rng));
    if (i % 10 == 0)
      point = tip.position + coord(rng) * tip.heading();  // on the heading line, ahead or behind
    if (i == 1)
      point = tip.position;
    for (double r : radii) {
      const bool expected = steerToPoint(tip, point).feasible(r);
      EXPECT_EQ(canSteerTo(tip, point, r), expected) << "point " << i << ", r_min " << r;
      feasible += expected ? 1 : 0;
    }
  }
  EXPECT_GT(feasible, 2000);  // both outcomes occur
  EXPECT_LT(feasible, 18000);
}

// An arc's end tangents are mirror images about its chord, at every point of it: the
// heading at x is the arrival at p reflected about the chord from x to p. Reflection
// is an isometry, so the angle between an arc's heading and any direction reflected
// about the same chord is the same at every point (docs/funnel.md section 3, the
// heading error carried along an arc between disc planes).
TEST(Steering, EveryPointOfAnArcSeesItsArrivalMirroredAboutItsChord) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto reflect = [](const Eigen::Vector3d& v, const Eigen::Vector3d& chord) {
    return Eigen::Vector3d(2.0 * v.dot(chord) * chord - v);
  };
  int arcs = 0;
  for (int n = 0; n < 200 && arcs < 50; ++n) {
    const Eigen::Vector3d heading =
        Eigen::Vector3d(unit(rng), unit(rng), 1.0 + std::abs(unit(rng))).normalized();
    const Eigen::Vector3d x_axis = heading.unitOrthogonal();
    Eigen::Matrix3d rotation;
    rotation << x_axis, heading.cross(x_axis), heading;
    const Pose tip(rotation, Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const Eigen::Vector3d point =
        tip.position + 40.0 * Eigen::Vector3d(unit(rng), unit(rng), 1.5).normalized();
    const SteeringArc steer = steerToPoint(tip, point);
    if (!steer.feasible(20.0))
      continue;
    ++arcs;
    const Arc arc = steer.fromPose(tip);
    const Eigen::Vector3d arrival = arc.end().heading();
    const Eigen::Vector3d reference = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
    const auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return std::atan2(a.cross(b).norm(), a.dot(b));
    };
    for (int i = 0; i < 10; ++i) {
      const Pose at = arc.poseAt(arc.length * i / 10.0);
      const Eigen::Vector3d chord = (point - at.position).normalized();
      EXPECT_LT((at.heading() - reflect(arrival, chord)).norm(), 1e-9) << "arc " << arcs;
      EXPECT_NEAR(angle(at.heading(), reflect(reference, chord)), angle(arrival, reference), 1e-9);
    }
  }
  EXPECT_GE(arcs, 20);
}

TEST(Steering, CoincidentPointIsAZeroLengthArc) {
  const SteeringArc arc = steerToPoint(Pose(), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(arc.length, 0.0);
}

}  // namespace
}  // namespace bullseye
