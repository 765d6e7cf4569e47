#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <vector>

#include "planning/anytime_search.hpp"
#include "planning/planner.hpp"
#include "support/analytic_clearance.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

using testing::SphereClearance;

// A wall z = 0 (the airway, lumen below), a target 45 mm into the parenchyma and
// vessels (spheres) in between.
std::shared_ptr<const Environment> wallWithVessels() {
  auto env = std::make_shared<Environment>();
  env->clearance = std::make_shared<SphereClearance>(std::vector<SphereClearance::Sphere>{
      {{0.0, 0.0, 25.0}, 6.0}, {{12.0, 5.0, 15.0}, 4.0}, {{-10.0, -8.0, 30.0}, 5.0}});
  env->surface = std::make_shared<InsertionSurface>(testing::flatWall(60.0, 1.0));
  return env;
}

const Eigen::Vector3d kTarget(2.0, 1.0, 45.0);

// Independent collision check: exact sphere distances every 0.1 mm along the plan.
double minClearanceAlong(const Plan& plan, const ClearanceField& field) {
  double worst = 1e9;
  for (const PlanSample& s : plan.sample(0.1))
    worst = std::min(worst, field.clearance(s.pose.position));
  return worst;
}

class PlannerContract : public ::testing::TestWithParam<PlannerKind> {};

TEST_P(PlannerContract, EveryPlanIsValid) {
  const auto env = wallWithVessels();
  PlanningProblem problem{env, kTarget, 90.0, {}};
  PlannerOptions options;
  options.seed = 7;
  auto planner = makePlanner(GetParam(), problem, options);
  std::vector<FoundPlan> plans;
  const PlannerStatus status = planner->solve(Termination::iterations(4000),
                                              [&](const FoundPlan& p) { plans.push_back(p); });
  ASSERT_EQ(status, PlannerStatus::Found);
  ASSERT_FALSE(plans.empty());
  for (const FoundPlan& found : plans) {
    const Plan& plan = found.plan;
    EXPECT_NO_THROW(plan.validate(env->needle, PlanTolerances{1e-6, 1e-6, 1e-6, 1e-6}));
    // Starts on the insertion surface...
    const Eigen::Vector3d p1 = plan.insertionPose().position;
    EXPECT_NEAR(p1.z(), 0.0, 1e-6);
    EXPECT_NEAR(env->surface->closestPoint(p1).distance, 0.0, 1e-6);
    // ...entering the parenchyma within the allowed angle of the normal...
    EXPECT_GE(plan.insertionPose().heading().z(), -1e-9);
    // ...ends at the target, and clears every vessel by the needle radius.
    EXPECT_NEAR((plan.target() - kTarget).norm(), 0.0, 1e-6);
    EXPECT_LE(plan.totalLength(), env->needle.max_length_mm + 1e-6);
    EXPECT_GE(minClearanceAlong(plan, *env->clearance), env->needle.radius_mm() - 1e-3);
  }
}

TEST_P(PlannerContract, SameSeedSamePlans) {
  const auto env = wallWithVessels();
  PlanningProblem problem{env, kTarget, 90.0, {}};
  PlannerOptions options;
  options.seed = 11;
  auto run = [&] {
    std::vector<Plan> plans;
    auto planner = makePlanner(GetParam(), problem, options);
    planner->solve(Termination::iterations(2000),
                   [&](const FoundPlan& p) { plans.push_back(p.plan); });
    return plans;
  };
  const auto a = run();
  const auto b = run();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sections().size(), b[i].sections().size());
    EXPECT_EQ(a[i].insertionPose().position, b[i].insertionPose().position);
    EXPECT_EQ(a[i].totalLength(), b[i].totalLength());
  }
  options.seed = 12;
  const auto c = run();
  EXPECT_TRUE(c.empty() ||
              c.front().insertionPose().position != a.front().insertionPose().position);
}

TEST_P(PlannerContract, EnclosedTargetTimesOutCleanly) {
  // A solid shell of obstacles around the target: free inside, nothing gets out.
  class Shell : public ClearanceField {
   public:
    double clearance(const Eigen::Vector3d& p) const override {
      const double r = (p - kTarget).norm();
      return r < 6.0 ? 6.0 - r : (r > 9.0 ? r - 9.0 : 0.0);
    }
    double resolution() const override { return 0.5; }
    std::string name() const override { return "shell"; }
  };
  auto env = std::make_shared<Environment>();
  env->clearance = std::make_shared<Shell>();
  env->surface = std::make_shared<InsertionSurface>(testing::flatWall(60.0, 1.0));
  auto planner = makePlanner(GetParam(), PlanningProblem{env, kTarget, 90.0, {}}, PlannerOptions{});
  int plans = 0;
  EXPECT_EQ(planner->solve(Termination::iterations(1500), [&](const FoundPlan&) { ++plans; }),
            PlannerStatus::Timeout);
  EXPECT_EQ(plans, 0);
}

TEST_P(PlannerContract, TargetInsideAnObstacleIsInvalid) {
  const auto env = wallWithVessels();
  auto planner = makePlanner(GetParam(), PlanningProblem{env, Eigen::Vector3d(0, 0, 25), 90.0, {}},
                             PlannerOptions{});
  EXPECT_EQ(planner->solve(Termination::iterations(10), [](const FoundPlan&) {}),
            PlannerStatus::InvalidTarget);
}

TEST_P(PlannerContract, TargetOutOfReachIsUnreachable) {
  const auto env = wallWithVessels();
  auto planner = makePlanner(GetParam(), PlanningProblem{env, Eigen::Vector3d(0, 0, 200), 90.0, {}},
                             PlannerOptions{});
  EXPECT_EQ(planner->solve(Termination::iterations(10), [](const FoundPlan&) {}),
            PlannerStatus::Unreachable);
}

TEST_P(PlannerContract, AnytimeSearchKeepsTheMostRobustPlan) {
  const auto env = wallWithVessels();
  PlannerOptions options;
  options.seed = 5;
  auto planner = makePlanner(GetParam(), PlanningProblem{env, kTarget, 90.0, {}}, options);
  FunnelEvaluator evaluator(env, EvaluationOptions{});
  const TargetSearchResult result =
      runAnytimeSearch(*planner, evaluator, Termination::iterations(3000));
  ASSERT_EQ(result.status, PlannerStatus::Found);
  ASSERT_TRUE(result.best_plan.has_value());
  ASSERT_TRUE(result.best_evaluation.has_value());
  EXPECT_GT(result.best_radius_mm, 0.0);
  EXPECT_DOUBLE_EQ(result.best_evaluation->radius.radius_mm, result.best_radius_mm);
  ASSERT_FALSE(result.history.empty());
  for (std::size_t i = 1; i < result.history.size(); ++i) {
    EXPECT_GT(result.history[i].best_radius_mm, result.history[i - 1].best_radius_mm);
    EXPECT_GE(result.history[i].iteration, result.history[i - 1].iteration);
  }
  EXPECT_DOUBLE_EQ(result.history.back().best_radius_mm, result.best_radius_mm);
}

INSTANTIATE_TEST_SUITE_P(BothPlanners, PlannerContract,
                         ::testing::Values(PlannerKind::Rrt, PlannerKind::AoRrt),
                         [](const ::testing::TestParamInfo<PlannerKind>& p) {
                           return toString(p.param);
                         });

// Each tree is its own AO-RRT (IV-D): within a tree plans only get shorter, and
// new trees still report their first connection.
TEST(AoRrt, PlansGetShorterWithinEachTree) {
  const auto env = wallWithVessels();
  auto planner =
      makePlanner(PlannerKind::AoRrt, PlanningProblem{env, kTarget, 90.0, {}}, PlannerOptions{});
  std::map<int, std::vector<double>> lengths;
  planner->solve(Termination::iterations(5000), [&](const FoundPlan& p) {
    ASSERT_GE(p.tree, 0);
    lengths[p.tree].push_back(p.plan.totalLength());
  });
  ASSERT_GE(lengths.size(), 2U) << "plans from one tree only";
  EXPECT_LT(lengths.rbegin()->first, planner->statistics().trees);
  std::size_t improved = 0;
  for (const auto& [tree, in_tree] : lengths) {
    for (std::size_t i = 1; i < in_tree.size(); ++i)
      EXPECT_LT(in_tree[i], in_tree[i - 1]) << "tree " << tree;
    improved += in_tree.size() - 1;
  }
  EXPECT_GE(improved, 1U) << "no tree ever found a shorter plan";
}

}  // namespace
}  // namespace bullseye
