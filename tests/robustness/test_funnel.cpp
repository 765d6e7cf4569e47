#include "robustness/funnel.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "geometry/angles.hpp"
#include "robustness/funnel_growth.hpp"
#include "support/analytic_clearance.hpp"

namespace bullseye {
namespace {

using testing::SphereClearance;

Environment freeSpace() {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(std::vector<SphereClearance::Sphere>{});
  return env;
}

Plan straightPlan(double length) {
  Plan plan;
  plan.append(Arc{Pose(), kStraight, length, 0.0});
  return plan;
}

TEST(Funnel, StraightPlanInFreeSpaceFollowsTheClosedForm) {
  const Environment env = freeSpace();
  FunnelOptions options;
  options.extension_mm = 10.0;
  const Plan plan = straightPlan(60.0);
  const Funnel funnel = computeFunnel(plan, env, options);
  ASSERT_FALSE(funnel.samples.empty());
  EXPECT_DOUBLE_EQ(funnel.samples.back().arc_length, 60.0);
  EXPECT_DOUBLE_EQ(funnel.samples.back().radius, 0.0);
  EXPECT_NEAR(funnel.samples.front().arc_length, -10.0, 1e-9);
  EXPECT_DOUBLE_EQ(funnel.extension_length, 10.0);
  for (const FunnelSample& s : funnel.samples) {
    EXPECT_NEAR(s.radius, straightFunnelRadius(60.0 - s.arc_length, 100.0), 1e-9) << s.arc_length;
    EXPECT_FALSE(s.shrunk);
  }
  EXPECT_NEAR(funnel.atInsertion().radius, 20.0, 1e-9);
  // Discs are at most half a voxel apart.
  for (std::size_t i = 1; i < funnel.samples.size(); ++i) {
    EXPECT_LE(funnel.samples[i].arc_length - funnel.samples[i - 1].arc_length, 0.25 + 1e-9);
  }
  EXPECT_FALSE(funnel.plan_collides);
}

// An obstacle on the straight extension stops the extension; it is not the plan's
// clearance (the report once said the plan passed 0.00 mm from an obstacle).
TEST(Funnel, PlanClearanceLeavesOutTheExtensionThatAnObstacleStopped) {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(
      std::vector<SphereClearance::Sphere>{{Eigen::Vector3d(0.0, 0.0, -6.0), 1.0}});
  FunnelOptions options;
  options.extension_mm = 10.0;
  const Funnel funnel = computeFunnel(straightPlan(60.0), env, options);
  EXPECT_TRUE(funnel.extension_blocked);
  EXPECT_FALSE(funnel.plan_collides);
  // The plan's nearest point to the sphere is q_1, 6 mm from its centre.
  EXPECT_NEAR(funnel.min_plan_clearance, 5.0, 0.01);
}

TEST(Funnel, ExtensionIsCappedByTheSpareNeedleLength) {
  const Environment env = freeSpace();
  FunnelOptions options;
  options.extension_mm = 10.0;
  const Funnel funnel = computeFunnel(straightPlan(146.0), env, options);
  EXPECT_NEAR(funnel.extension_length, 4.0, 1e-9);
}

TEST(Funnel, SphereBesideAStraightPlanShrinksItExactlyWhereExpected) {
  // A sphere of radius 4 centred 8 mm beside the plan at arc length 20.
  const Eigen::Vector3d centre(8.0, 0.0, 20.0);
  Environment env;
  env.clearance =
      std::make_shared<SphereClearance>(std::vector<SphereClearance::Sphere>{{centre, 4.0}});
  const Funnel funnel = computeFunnel(straightPlan(60.0), env, FunnelOptions{});
  bool shrank = false;
  double first_shrink = 0.0;
  for (auto it = funnel.samples.rbegin(); it != funnel.samples.rend(); ++it) {
    const double distance = (it->centre - centre).norm() - 4.0;
    const double allowed = env.coveredRadius(distance, env.checkStep()) - 0.5;
    // The rule itself: the disc and the needle fit in the ball the clearance
    // certifies around the centre, with a step's reach along the plan, everywhere.
    EXPECT_LE(it->radius, allowed + 1e-9) << it->arc_length;
    const double free_growth = straightFunnelRadius(60.0 - it->arc_length, 100.0);
    if (!shrank && free_growth > allowed) {
      shrank = true;
      first_shrink = it->arc_length;
      EXPECT_TRUE(it->shrunk);
      EXPECT_NEAR(it->radius, allowed, 1e-9);
      // The boundary upstream continues the arc that lands on the plan from there.
      EXPECT_NEAR(it->beta, std::acos(1.0 - allowed / 100.0), 1e-9);
    }
    if (!shrank) {
      EXPECT_NEAR(it->radius, free_growth, 1e-9);
      EXPECT_FALSE(it->shrunk);
    }
  }
  ASSERT_TRUE(shrank);
  // Where free growth first reaches the sphere: solve d(60 - s) = |(8, 0, 20 - s)| - 4.5.
  double lo = 0.0;
  double hi = 60.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double gap =
        env.coveredRadius(Eigen::Vector3d(8.0, 0.0, 20.0 - mid).norm() - 4.0, env.checkStep()) -
        0.5 - straightFunnelRadius(60.0 - mid, 100.0);
    (gap < 0.0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(first_shrink, hi, 0.25 + 1e-9);  // within one funnel step
  EXPECT_GT(funnel.split_plan.sections().size(), 1U);
  EXPECT_NEAR(funnel.split_plan.totalLength(), 60.0, 1e-9);
}

TEST(Funnel, DiscsNeverTouchAnObstacle) {
  // Several spheres around a curved plan; sample every disc's rim and check the
  // exact distance to each sphere (the clearance oracle) against the needle radius.
  Plan plan;
  Arc a{Pose(), 300.0, 40.0, 0.7};
  plan.append(a);
  plan.append(Arc{a.end(), kStraight, 15.0, 0.0});
  plan.append(Arc{plan.endPose(), 150.0, 35.0, 2.5});
  // Spheres placed a known distance beside plan points, in different directions.
  auto beside = [&plan](double s, double angle, double gap, double radius) {
    const Pose at = plan.poseAt(s);
    const Eigen::Vector3d side =
        std::cos(angle) * at.rotation.col(0) + std::sin(angle) * at.rotation.col(1);
    return SphereClearance::Sphere{at.position + (gap + radius) * side, radius};
  };
  const std::vector<SphereClearance::Sphere> spheres = {
      beside(20.0, 0.3, 2.0, 3.0), beside(45.0, 2.0, 3.5, 4.0), beside(70.0, 4.0, 1.5, 2.0),
      beside(60.0, 5.5, 6.0, 5.0)};
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(spheres);
  const Funnel funnel = computeFunnel(plan, env, FunnelOptions{});
  int shrunk = 0;
  for (const FunnelSample& s : funnel.samples) {
    shrunk += s.shrunk ? 1 : 0;
    Eigen::Vector3d u = s.tangent.unitOrthogonal();
    const Eigen::Vector3d v = s.tangent.cross(u);
    for (int k = 0; k < 64; ++k) {
      const double angle = 2.0 * kPi * k / 64.0;
      const Eigen::Vector3d rim = s.centre + s.radius * (std::cos(angle) * u + std::sin(angle) * v);
      for (const auto& sphere : spheres) {
        EXPECT_GE((rim - sphere.centre).norm() - sphere.radius, 0.5 - 1e-9) << s.arc_length;
      }
    }
  }
  EXPECT_GT(shrunk, 0);
}

TEST(Funnel, CollidingPlanIsFlagged) {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(
      std::vector<SphereClearance::Sphere>{{Eigen::Vector3d(0.0, 0.2, 20.0), 1.0}});
  const Funnel funnel = computeFunnel(straightPlan(40.0), env, FunnelOptions{});
  EXPECT_TRUE(funnel.plan_collides);
  EXPECT_LT(funnel.min_plan_clearance, 0.5);
}

TEST(Funnel, EmptyPlanIsAnError) {
  EXPECT_THROW(computeFunnel(Plan(), freeSpace(), FunnelOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
