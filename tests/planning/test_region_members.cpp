#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

#include "planning/region_members.hpp"
#include "support/analytic_clearance.hpp"
#include "support/analytic_scenes.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

Environment flatWallEnvironment() {
  return testing::environmentWith(testing::flatWall(20.0, 0.5));
}

using testing::straightFrom;

struct Scored {
  Plan plan;
  PlanEvaluation evaluation;
};

Scored scored(const Environment& env, const Eigen::Vector3d& start, double length) {
  Scored s{straightFrom(start, length), {}};
  s.evaluation = evaluatePlan(s.plan, env);
  return s;
}

TEST(RegionMembers, KeepsTheBestFirstWithinItsBound) {
  const Environment env = flatWallEnvironment();
  RegionOptions options;
  options.max_members = 3;
  RegionMembers members(options);
  // Longer straight plans certify wider discs: R grows with the length.
  const std::vector<Scored> plans = {scored(env, {0, 0, 0}, 20.0), scored(env, {1, 0, 0}, 40.0),
                                     scored(env, {-1, 0, 0}, 30.0), scored(env, {0, 1, 0}, 25.0),
                                     scored(env, {0, -1, 0}, 45.0)};
  for (const Scored& s : plans)
    members.offer(s.plan, s.evaluation, s.evaluation.radius.radius_mm);
  ASSERT_EQ(members.members().size(), 3u);
  EXPECT_EQ(members.members().front()->order, 4) << "the best (longest) plan leads";
  for (std::size_t i = 1; i < members.members().size(); ++i)
    EXPECT_GE(members.members()[i - 1]->score_mm, members.members()[i]->score_mm);
  for (const auto& m : members.members()) {
    ASSERT_NE(m->certificate, nullptr);
    EXPECT_EQ(&m->certificate->funnel(), &m->evaluation.funnel);
  }
  const std::vector<RegionMember> region = members.regionMembers();
  ASSERT_EQ(region.size(), 3u);
  EXPECT_EQ(region[0].radius_mm, members.members()[0]->evaluation.radius.radius_mm);
  EXPECT_EQ(region[0].surface, &members.members()[0]->evaluation.surface);
}

TEST(RegionMembers, APlanThatCertifiesNothingIsNotKept) {
  Environment env = flatWallEnvironment();
  env.clearance = std::make_shared<testing::SphereClearance>(
      std::vector<testing::SphereClearance::Sphere>{{{0.0, 0.0, 10.0}, 2.0}});
  const Scored through = scored(env, {0, 0, 0}, 30.0);
  ASSERT_TRUE(through.evaluation.funnel.plan_collides);
  RegionMembers members;
  EXPECT_FALSE(members.offer(through.plan, through.evaluation, 0.0));
  EXPECT_TRUE(members.empty());
}

// A plan whose U does not touch the best plan's searched wall goes before one that
// does, whatever their scores; among those that touch it, the one covering nothing
// new goes first.
TEST(RegionMembers, PlansAwayFromTheBestGoFirst) {
  const Environment env = flatWallEnvironment();
  RegionOptions options;
  options.max_members = 3;
  RegionMembers members(options);
  const Scored best = scored(env, {0, 0, 0}, 45.0);
  const Scored far = scored(env, {15, 15, 0}, 40.0);  // its U is far from the best's
  const Scored beside = scored(env, {2, 0, 0}, 20.0);
  const Scored again = scored(env, {2.1, 0, 0}, 20.0);
  ASSERT_GT(far.evaluation.radius.radius_mm, beside.evaluation.radius.radius_mm);
  EXPECT_TRUE(members.offer(best.plan, best.evaluation, best.evaluation.radius.radius_mm));
  EXPECT_TRUE(members.offer(far.plan, far.evaluation, far.evaluation.radius.radius_mm));
  EXPECT_TRUE(members.offer(beside.plan, beside.evaluation, beside.evaluation.radius.radius_mm));
  EXPECT_FALSE(members.members()[1]->overlaps_best);
  // Full: the far plan goes for one beside the best.
  EXPECT_TRUE(members.offer(again.plan, again.evaluation, again.evaluation.radius.radius_mm));
  ASSERT_EQ(members.members().size(), 3u);
  for (const auto& m : members.members())
    EXPECT_TRUE(m->overlaps_best) << m->order;
  // The same offers give the same members.
  RegionMembers twice(options);
  for (const Scored* s : {&best, &far, &beside, &again})
    twice.offer(s->plan, s->evaluation, s->evaluation.radius.radius_mm);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(twice.members()[i]->order, members.members()[i]->order);
}

TEST(RegionMembers, BadOptionsAndModes) {
  RegionOptions none;
  none.max_members = 0;
  EXPECT_THROW(RegionMembers{none}, std::invalid_argument);
  EXPECT_EQ(parseRegionMode("union"), RegionMode::Union);
  EXPECT_EQ(toString(parseRegionMode("single")), "single");
  EXPECT_THROW(parseRegionMode("many"), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
