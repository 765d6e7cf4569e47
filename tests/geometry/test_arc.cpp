#include "geometry/arc.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geometry/angles.hpp"

namespace bullseye {
namespace {

TEST(Arc, StraightSectionAdvancesAlongHeading) {
  Arc arc{Pose(), kStraight, 25.0, 1.2};
  EXPECT_TRUE(arc.isStraight());
  EXPECT_DOUBLE_EQ(arc.curvature(), 0.0);
  EXPECT_TRUE(arc.end().position.isApprox(Eigen::Vector3d(0, 0, 25)));
  EXPECT_TRUE(arc.end().heading().isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(Arc, QuarterCircleEndsAtTheExpectedPose) {
  const double r = 100.0;
  Arc arc{Pose(), r, r * kPi / 2.0, 0.0};
  const Pose end = arc.end();
  // From the origin heading +z, bending toward -y: the quarter circle ends at
  // (0, -r, r) heading -y.
  EXPECT_NEAR((end.position - Eigen::Vector3d(0, -r, r)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((end.heading() - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(arc.curvature(), 0.01, 1e-15);
  EXPECT_TRUE(arc.circleCentre().isApprox(Eigen::Vector3d(0, -r, 0)));
}

TEST(Arc, EveryPointLiesOnTheCircleAtTheRadius) {
  const Pose start(
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix(),
      Eigen::Vector3d(3, -7, 11));
  Arc arc{start, 130.0, 90.0, 2.1};
  const Eigen::Vector3d c = arc.circleCentre();
  for (double s = 0.0; s <= arc.length; s += 7.5) {
    const Pose p = arc.poseAt(s);
    EXPECT_NEAR((p.position - c).norm(), 130.0, 1e-9);
    // The tangent is perpendicular to the radius, and the bend points to the centre.
    EXPECT_NEAR(p.heading().dot(p.position - c), 0.0, 1e-9);
    EXPECT_TRUE(p.bendDirection().isApprox((c - p.position).normalized(), 1e-9));
  }
}

TEST(Arc, GammaRotatesTheBendingPlane) {
  const double r = 100.0;
  const double l = 30.0;
  for (double gamma : {0.0, kPi / 2.0, kPi, 3.0 * kPi / 2.0, 0.4}) {
    Arc arc{Pose(), r, l, gamma};
    const Eigen::Vector3d bend(std::sin(gamma), -std::cos(gamma), 0.0);  // -y rotated by gamma
    const double lateral = r * (1.0 - std::cos(l / r));
    const Eigen::Vector3d expected = lateral * bend + Eigen::Vector3d(0, 0, r * std::sin(l / r));
    EXPECT_NEAR((arc.end().position - expected).norm(), 0.0, 1e-9) << "gamma " << gamma;
  }
}

TEST(Arc, TangentIsTheDerivativeOfPosition) {
  Arc arc{Pose(), 150.0, 60.0, 0.8};
  const double h = 1e-5;
  for (double s = 1.0; s < 60.0; s += 9.0) {
    const Eigen::Vector3d numeric = (arc.positionAt(s + h) - arc.positionAt(s - h)) / (2.0 * h);
    EXPECT_NEAR((numeric - arc.tangentAt(s)).norm(), 0.0, 1e-8);
  }
}

TEST(Arc, LongCompositionsStayOrthonormal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi);
  std::uniform_real_distribution<double> radius(100.0, 500.0);
  Pose tip;
  for (int i = 0; i < 10000; ++i) {
    Arc arc{tip, radius(rng), 5.0, angle(rng)};
    tip = arc.end();
  }
  EXPECT_TRUE(isRotation(tip.rotation, 1e-9));
}

TEST(Arc, ReversedTwiceIsTheIdentity) {
  const Pose start(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix(),
                   Eigen::Vector3d(1, 2, 3));
  Arc arc{start, 120.0, 40.0, 0.6};
  Arc twice = arc.reversed().reversed();
  EXPECT_TRUE(twice.start.rotation.isApprox(arc.start.rotation, 1e-12));
  EXPECT_TRUE(twice.start.position.isApprox(arc.start.position, 1e-12));
  EXPECT_DOUBLE_EQ(twice.gamma, arc.gamma);
  EXPECT_DOUBLE_EQ(twice.radius, arc.radius);
  EXPECT_DOUBLE_EQ(twice.length, arc.length);
}

TEST(Arc, ReversedFollowsTheSamePointsBackward) {
  Arc arc{Pose(), 110.0, 50.0, 2.5};
  Arc back = arc.reversed();
  for (double s = 0.0; s <= 50.0; s += 5.0) {
    EXPECT_NEAR((back.positionAt(s) - arc.positionAt(50.0 - s)).norm(), 0.0, 1e-9);
    EXPECT_NEAR((back.tangentAt(s) + arc.tangentAt(50.0 - s)).norm(), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace bullseye
