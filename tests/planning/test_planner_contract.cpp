#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <vector>

#include "env/wall_potential.hpp"
#include "planning/anytime_search.hpp"
#include "planning/backward_forest.hpp"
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
  PlanningProblem problem{env, kTarget, {}, {}, nullptr};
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
  PlanningProblem problem{env, kTarget, {}, {}, nullptr};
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
  auto planner =
      makePlanner(GetParam(), PlanningProblem{env, kTarget, {}, {}, nullptr}, PlannerOptions{});
  int plans = 0;
  EXPECT_EQ(planner->solve(Termination::iterations(1500), [&](const FoundPlan&) { ++plans; }),
            PlannerStatus::Timeout);
  EXPECT_EQ(plans, 0);
}

TEST_P(PlannerContract, TargetInsideAnObstacleIsInvalid) {
  const auto env = wallWithVessels();
  auto planner =
      makePlanner(GetParam(), PlanningProblem{env, Eigen::Vector3d(0, 0, 25), {}, {}, nullptr},
                  PlannerOptions{});
  EXPECT_EQ(planner->solve(Termination::iterations(10), [](const FoundPlan&) {}),
            PlannerStatus::InvalidTarget);
}

TEST_P(PlannerContract, TargetOutOfReachIsUnreachable) {
  const auto env = wallWithVessels();
  auto planner =
      makePlanner(GetParam(), PlanningProblem{env, Eigen::Vector3d(0, 0, 200), {}, {}, nullptr},
                  PlannerOptions{});
  EXPECT_EQ(planner->solve(Termination::iterations(10), [](const FoundPlan&) {}),
            PlannerStatus::Unreachable);
}

TEST_P(PlannerContract, AnytimeSearchKeepsTheMostRobustPlan) {
  const auto env = wallWithVessels();
  PlannerOptions options;
  options.seed = 5;
  auto planner = makePlanner(GetParam(), PlanningProblem{env, kTarget, {}, {}, nullptr}, options);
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
  auto planner = makePlanner(PlannerKind::AoRrt, PlanningProblem{env, kTarget, {}, {}, nullptr},
                             PlannerOptions{});
  std::map<int, std::vector<double>> lengths;
  long direct = 0;
  planner->solve(Termination::iterations(5000), [&](const FoundPlan& p) {
    ASSERT_GE(p.tree, -1);
    if (p.tree < 0)  // a direct connection, outside every tree
      ++direct;
    else
      lengths[p.tree].push_back(p.plan.totalLength());
  });
  EXPECT_EQ(direct, planner->statistics().direct_plans);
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

// The wall z = 0 with nothing in the parenchyma above it (one sphere far away).
std::shared_ptr<const Environment> wallInFreeSpace() {
  auto env = std::make_shared<Environment>();
  env->clearance = std::make_shared<SphereClearance>(
      std::vector<SphereClearance::Sphere>{{{0.0, 0.0, 500.0}, 1.0}});
  env->surface = std::make_shared<InsertionSurface>(testing::flatWall(60.0, 1.0));
  return env;
}

// Direct connections (issue 15): each goal sample is also tried as the straight plan
// from the target. In free space, aimed at the wall's foot below a target 45 mm
// above it, that plan's R is the flat-wall oracle d(45) = 100 - sqrt(100^2 - 45^2)
// = 10.70 mm (docs/funnel.md section 3, less at most 0.5 mm); curved tree plans to
// the same wall cannot grow their funnel faster.
TEST(DirectConnections, FindTheStraightPlanWhoseFunnelGrowsFastest) {
  const auto env = wallInFreeSpace();
  const Eigen::Vector3d target(0.0, 0.0, 45.0);
  const std::vector<int> foot = env->surface->trianglesWithin(Eigen::Vector3d::Zero(), 0.8);
  ASSERT_FALSE(foot.empty());
  const auto search = [&](bool direct) {
    PlannerOptions options;
    options.seed = 3;
    options.direct_connections = direct;
    auto planner =
        makePlanner(PlannerKind::Rrt, PlanningProblem{env, target, {}, foot, nullptr}, options);
    FunnelEvaluator evaluator(env, EvaluationOptions{});
    return runAnytimeSearch(*planner, evaluator, Termination::iterations(3000));
  };
  const double oracle = 100.0 - std::sqrt(100.0 * 100.0 - 45.0 * 45.0);
  const TargetSearchResult with = search(true);
  ASSERT_TRUE(with.best_plan);
  EXPECT_GT(with.statistics.direct_plans, 0);
  EXPECT_LE(with.statistics.direct_plans, with.statistics.direct_attempts);
  ASSERT_EQ(with.best_plan->sections().size(), 1U) << "the best plan is a direct connection";
  EXPECT_TRUE(with.best_plan->sections().front().isStraight());
  EXPECT_NEAR(with.best_plan->target().x(), target.x(), 1e-9);
  EXPECT_NEAR(with.best_plan->target().z(), target.z(), 1e-9);
  EXPECT_GE(with.best_radius_mm, oracle - 0.5);
  EXPECT_LE(with.best_radius_mm, oracle + 0.05);

  const TargetSearchResult without = search(false);
  ASSERT_TRUE(without.best_plan);
  EXPECT_EQ(without.statistics.direct_attempts, 0);
  EXPECT_EQ(without.statistics.direct_plans, 0);
  EXPECT_LT(without.best_radius_mm, with.best_radius_mm);
}

// A straight plan through a vessel is not a plan: the direct connection is checked
// like the trees' arcs. Here a vessel covers the line from the target to the wall
// below it, so every direct plan found goes round it, clear by the needle.
TEST(DirectConnections, AreCheckedForCollisionsLikeTheTrees) {
  auto env = std::make_shared<Environment>();
  auto vessel = std::make_shared<SphereClearance>(
      std::vector<SphereClearance::Sphere>{{{0.0, 0.0, 20.0}, 8.0}});
  env->clearance = vessel;
  env->surface = std::make_shared<InsertionSurface>(testing::flatWall(60.0, 1.0));
  const Eigen::Vector3d target(0.0, 0.0, 40.0);
  PlannerOptions options;
  options.seed = 5;
  options.goal_bias = 1.0;  // every sample a goal sample, so every one is tried directly
  auto planner =
      makePlanner(PlannerKind::Rrt, PlanningProblem{env, target, {}, {}, nullptr}, options);
  long direct = 0;
  planner->solve(Termination::iterations(400), [&](const FoundPlan& found) {
    if (found.tree >= 0)
      return;
    ++direct;
    ASSERT_EQ(found.plan.sections().size(), 1U);
    EXPECT_GE(minClearanceAlong(found.plan, *vessel), env->collisionDistance() - 1e-6);
  });
  EXPECT_GT(direct, 0);
  EXPECT_EQ(direct, planner->statistics().direct_plans);
  EXPECT_LT(planner->statistics().direct_plans, planner->statistics().direct_attempts)
      << "some lines cross the vessel";
  EXPECT_EQ(planner->statistics().direct_attempts, 400);
}

// Once a best plan exists, each goal sample is followed by a straight plan to the wall
// within max(R, 1 mm) of the best start; the anytime search says where that is.
TEST(DirectConnections, AimNearTheBestStartOnceThereIsOne) {
  const auto env = wallInFreeSpace();
  const Eigen::Vector3d target(0.0, 0.0, 45.0);
  const Eigen::Vector3d best_start(20.0, 20.0, 0.0);
  constexpr long kIterations = 200;
  const auto run = [&](bool aim, bool direct) {
    PlannerOptions options;
    options.seed = 9;
    options.goal_bias = 1.0;
    options.direct_connections = direct;
    auto planner =
        makePlanner(PlannerKind::Rrt, PlanningProblem{env, target, {}, {}, nullptr}, options);
    if (aim)
      planner->aimNearBest(best_start, 2.0);
    long near = 0;
    planner->solve(Termination::iterations(kIterations), [&](const FoundPlan& found) {
      // Within the radius, plus the enclosing size of a 1 mm grid triangle.
      if (found.tree < 0 && (found.plan.insertionPose().position - best_start).norm() <= 3.5)
        ++near;
    });
    return std::make_pair(near, planner->statistics());
  };
  const auto [near_unaimed, unaimed] = run(false, true);
  EXPECT_EQ(unaimed.direct_attempts, kIterations);
  EXPECT_LT(near_unaimed, 5);
  const auto [near_aimed, aimed] = run(true, true);
  EXPECT_EQ(aimed.direct_attempts, 2 * kIterations);
  EXPECT_GE(near_aimed, kIterations - 5) << "free space: nearly every aimed line is a plan";
  const auto [near_off, off] = run(true, false);
  EXPECT_EQ(off.direct_attempts, 0);
  EXPECT_EQ(near_off, 0);

  // The anytime search aims there by itself once it has scored a plan.
  PlannerOptions options;
  options.seed = 9;
  options.goal_bias = 1.0;
  auto planner =
      makePlanner(PlannerKind::Rrt, PlanningProblem{env, target, {}, {}, nullptr}, options);
  FunnelEvaluator evaluator(env, EvaluationOptions{});
  const TargetSearchResult result =
      runAnytimeSearch(*planner, evaluator, Termination::iterations(kIterations));
  ASSERT_TRUE(result.best_plan);
  EXPECT_GT(result.statistics.direct_attempts, kIterations + kIterations / 2);
}

// Potential goal sampling (issue 15): goal samples only from wall whose potential,
// times the stated overshoot, beats the best R so far; plans from other wall are
// not reported.
PlannerOptions potentialSampling(std::uint64_t seed) {
  PlannerOptions options;
  options.seed = seed;
  options.goal_sampling = GoalSampling::Potential;
  return options;
}

double medianOf(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

TEST(PotentialGoalSampling, AimsOnlyAtWallThatMayBeatTheBestR) {
  const auto env = wallWithVessels();
  BackwardForest forest(PlanningProblem{env, kTarget, {}, {}, nullptr}, potentialSampling(3));
  const std::vector<double> potential = wallPotential(*env);
  const std::vector<int> reachable = env->surface->trianglesWithin(kTarget, 150.0);
  std::vector<double> reachable_potential;
  for (int t : reachable)
    reachable_potential.push_back(potential[static_cast<std::size_t>(t)]);
  const auto aimedAt = [&] {
    const auto& goals = forest.goalTriangles();
    return std::set<int>(goals.begin(), goals.end());
  };
  std::set<int> positive;
  for (int t : reachable)
    if (potential[static_cast<std::size_t>(t)] > 0.0)
      positive.insert(t);
  ASSERT_GT(positive.size(), 1000U);
  EXPECT_EQ(aimedAt(), positive) << "before any R: all wall within reach that has potential";

  const double floor = BackwardForest::kPotentialOvershoot * medianOf(reachable_potential);
  forest.raiseRobustnessFloor(floor);
  const std::set<int> kept = aimedAt();
  EXPECT_LT(kept.size(), positive.size());
  EXPECT_GT(kept.size(), positive.size() / 4);
  for (int t : reachable) {
    const bool may_beat =
        BackwardForest::kPotentialOvershoot * potential[static_cast<std::size_t>(t)] > floor;
    EXPECT_EQ(kept.count(t) == 1, may_beat) << "triangle " << t;
    EXPECT_EQ(forest.mayBeatFloor(t), may_beat) << "triangle " << t;
  }
  forest.raiseRobustnessFloor(0.5 * floor);
  EXPECT_EQ(aimedAt(), kept) << "the floor never goes down";
  forest.raiseRobustnessFloor(1e6);
  EXPECT_EQ(aimedAt(), kept) << "when no wall may beat R, it keeps aiming where it did";
}

TEST(PotentialGoalSampling, PlansFromWallThatCannotBeatTheFloorAreNotReported) {
  const auto env = wallWithVessels();
  // A checkerboard of potentials, 4 mm and 1 mm: once R reaches 3 mm only the 4 mm
  // triangles may beat it (1.5 x 1 < 3 < 1.5 x 4).
  std::vector<double> checkerboard(env->surface->triangleCount());
  for (std::size_t t = 0; t < checkerboard.size(); ++t)
    checkerboard[t] = (t / 2) % 2 == 0 ? 4.0 : 1.0;
  const auto potential = std::make_shared<const std::vector<double>>(checkerboard);
  // Goal samples aim only at the 4 mm squares and hit what they aim at; plans from the
  // rest come from workspace samples whose extension crosses the wall, the only kind here.
  PlannerOptions options = potentialSampling(9);
  options.goal_bias = 0.0;
  auto planner =
      makePlanner(PlannerKind::Rrt, PlanningProblem{env, kTarget, {}, {}, potential}, options);
  planner->raiseRobustnessFloor(3.0);
  int plans = 0;
  planner->solve(Termination::iterations(20000), [&](const FoundPlan& found) {
    ++plans;
    EXPECT_EQ(checkerboard[static_cast<std::size_t>(found.surface_triangle)], 4.0);
  });
  EXPECT_GT(plans, 0);
  EXPECT_GT(planner->statistics().skipped_plans, 0);
}

// Goal triangles named by the problem: every plan reported starts on one of them,
// though paths toward them meet the wall elsewhere too (those are counted, not
// reported); without them the same search reports plans from elsewhere.
TEST(GoalTriangles, OnlyPlansStartingOnThemAreReported) {
  const auto env = wallWithVessels();
  const std::vector<int> goals =
      env->surface->trianglesWithin(Eigen::Vector3d(20.0, 20.0, 0.0), 6.0);
  ASSERT_GT(goals.size(), 10U);
  const std::set<int> goal_set(goals.begin(), goals.end());
  PlannerOptions options;
  options.seed = 5;
  const auto run = [&](const std::vector<int>& goal_triangles, int& off_goal) {
    auto planner = makePlanner(PlannerKind::Rrt,
                               PlanningProblem{env, kTarget, {}, goal_triangles, nullptr}, options);
    int plans = 0;
    off_goal = 0;
    planner->solve(Termination::iterations(3000), [&](const FoundPlan& found) {
      ++plans;
      off_goal += goal_set.count(found.surface_triangle) == 0 ? 1 : 0;
    });
    EXPECT_GT(plans, 0);
    return planner->statistics().skipped_plans;
  };
  int off_goal = 0;
  EXPECT_EQ(run({}, off_goal), 0);
  EXPECT_GT(off_goal, 0) << "unrestricted, plans start elsewhere: the test can tell";
  EXPECT_GT(run(goals, off_goal), 0) << "paths meeting the wall off the goals are counted";
  EXPECT_EQ(off_goal, 0);
}

TEST(PotentialGoalSampling, UniformSamplingIgnoresTheFloor) {
  const auto env = wallWithVessels();
  PlannerOptions options;
  options.seed = 4;
  const auto run = [&](double floor) {
    auto planner =
        makePlanner(PlannerKind::Rrt, PlanningProblem{env, kTarget, {}, {}, nullptr}, options);
    planner->raiseRobustnessFloor(floor);
    std::vector<int> triangles;
    planner->solve(Termination::iterations(2000),
                   [&](const FoundPlan& found) { triangles.push_back(found.surface_triangle); });
    EXPECT_EQ(planner->statistics().skipped_plans, 0);
    return triangles;
  };
  const auto unfloored = run(0.0);
  EXPECT_FALSE(unfloored.empty());
  EXPECT_EQ(run(30.0), unfloored);
}

TEST(PotentialGoalSampling, TheSearchIsDeterministicAndTheSharedPotentialChangesNothing) {
  const auto env = wallWithVessels();
  const auto shared = std::make_shared<const std::vector<double>>(wallPotential(*env));
  const auto search = [&](std::shared_ptr<const std::vector<double>> potential) {
    auto planner =
        makePlanner(PlannerKind::Rrt, PlanningProblem{env, kTarget, {}, {}, std::move(potential)},
                    potentialSampling(21));
    FunnelEvaluator evaluator(env, EvaluationOptions{});
    return runAnytimeSearch(*planner, evaluator, Termination::iterations(3000));
  };
  const TargetSearchResult a = search(nullptr);
  const TargetSearchResult b = search(shared);
  ASSERT_EQ(a.status, PlannerStatus::Found);
  EXPECT_GT(a.best_radius_mm, 0.0);
  EXPECT_EQ(a.best_radius_mm, b.best_radius_mm);
  EXPECT_EQ(a.plans_found, b.plans_found);
  EXPECT_EQ(a.statistics.skipped_plans, b.statistics.skipped_plans);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i)
    EXPECT_EQ(a.history[i].iteration, b.history[i].iteration);
  EXPECT_EQ(a.best_plan->insertionPose().position, b.best_plan->insertionPose().position);
}

TEST(PotentialGoalSampling, AWallPotentialOfTheWrongSizeIsRefused) {
  const auto env = wallWithVessels();
  const auto short_potential = std::make_shared<const std::vector<double>>(10, 1.0);
  EXPECT_THROW(makePlanner(PlannerKind::Rrt, PlanningProblem{env, kTarget, {}, {}, short_potential},
                           potentialSampling(1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
