#include "planning/sampling_evaluator.hpp"

#include <gtest/gtest.h>

#include "support/analytic_clearance.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

using testing::SphereClearance;

TEST(SamplingEvaluator, IsAtLeastTheFunnelOnAnOpenWall) {
  // No obstacle near the plan; one far away bounds p_1's clearance to 12 mm, so
  // the sampling evaluation has a finite set of triangles to reach.
  auto env = std::make_shared<Environment>();
  env->clearance = std::make_shared<SphereClearance>(
      std::vector<SphereClearance::Sphere>{{Eigen::Vector3d(0.0, 0.0, -32.0), 20.0}});
  env->surface = std::make_shared<InsertionSurface>(testing::flatWall(30.0, 1.0));
  const Eigen::Vector3d target(0.0, 0.0, 40.0);
  Plan plan;
  plan.append(Arc{Pose(), kStraight, 40.0, 0.0});

  FunnelEvaluator funnel(env, EvaluationOptions{});
  const double funnel_r = funnel.score(plan, 0.1).radius_mm;

  PlannerOptions planner;
  planner.seed = 3;
  SamplingEvaluationOptions generous;
  // An iteration budget only: the result must not depend on the machine's speed
  // (under a sanitizer a time-based patience reached fewer triangles).
  generous.min_patience_s = 1e9;
  generous.max_seconds = 1e9;
  generous.max_iterations = 800000;
  SamplingEvaluator sampling(env, target, PlannerKind::Rrt, planner, generous);
  const double sampling_r = sampling.score(plan, 0.1).radius_mm;
  EXPECT_GT(sampling.lastEligible(), 100U);
  EXPECT_GT(sampling.lastReached(), sampling.lastEligible() / 2);
  RecordProperty("funnel_R_mm", std::to_string(funnel_r));
  RecordProperty("sampling_R_mm", std::to_string(sampling_r));
  std::cout << "flat wall, L = 40 mm: funnel R = " << funnel_r << " mm, sampling R = " << sampling_r
            << " mm (" << sampling.lastReached() << " of " << sampling.lastEligible()
            << " triangles reached)\n";
  EXPECT_GT(funnel_r, 6.0);  // d(40) = 8.35 less two triangle radii of this 1 mm mesh
  EXPECT_GE(sampling_r, funnel_r);
  // Capped like the funnel's first disc: p_1's clearance (12 mm) less the needle radius.
  EXPECT_LE(sampling_r, 12.0 - env->collisionDistance() + 1e-9);

  // The configured insertion angle binds the re-planning too: at 3 degrees from the
  // normal most of the wall around p_1 cannot be entered by the arcs that reach it.
  SamplingEvaluationOptions wide = generous;
  wide.max_iterations = 100000;
  SamplingEvaluationOptions strict = wide;
  strict.insertion.max_insertion_angle_deg = 3.0;
  SamplingEvaluator any_angle(env, target, PlannerKind::Rrt, planner, wide);
  SamplingEvaluator narrow(env, target, PlannerKind::Rrt, planner, strict);
  any_angle.score(plan, 0.1);
  narrow.score(plan, 0.1);
  EXPECT_EQ(narrow.lastEligible(), any_angle.lastEligible());
  EXPECT_LT(narrow.lastReached(), any_angle.lastReached() / 2);
}

}  // namespace
}  // namespace bullseye
