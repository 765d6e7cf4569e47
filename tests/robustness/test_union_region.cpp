#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <memory>

#include "geometry/angles.hpp"
#include "robustness/funnel_growth.hpp"
#include "robustness/plan_evaluation.hpp"
#include "robustness/union_region.hpp"
#include "support/analytic_scenes.hpp"
#include "support/circle_check.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

constexpr double kLength = 40.0;  // d(40) = 100 - sqrt(100^2 - 40^2) = 8.348 mm
constexpr double kCell = 0.5;

using testing::environmentWith;
using testing::straightFrom;

// Plans evaluated on one environment, with the certificates a union asks.
class Members {
 public:
  explicit Members(const Environment& env) : env_(env) {}
  void add(const Plan& plan) {
    evaluations_.push_back(evaluatePlan(plan, env_));
    certificates_.push_back(std::make_unique<LandingCertificate>(evaluations_.back().funnel));
  }
  std::vector<RegionMember> members() const {
    std::vector<RegionMember> out;
    for (std::size_t i = 0; i < evaluations_.size(); ++i)
      out.push_back({{certificates_[i].get(), nullptr},
                     &evaluations_[i].surface,
                     evaluations_[i].radius.radius_mm});
    return out;
  }
  const PlanEvaluation& evaluation(std::size_t i) const { return evaluations_[i]; }

 private:
  const Environment& env_;
  std::deque<PlanEvaluation> evaluations_;  // stable: the certificates refer to the funnels
  std::vector<std::unique_ptr<LandingCertificate>> certificates_;
};

// Two straight plans across a flat wall, their starts 2a apart: each certifies a
// disc about its own start, of radius rho = its R (within the search's refinement;
// at most d(L)), so about the midpoint the union holds the circle through the two
// discs' crossings, of radius sqrt(rho^2 - a^2), where either disc alone holds rho - a.
TEST(UnionRegion, TwoDiscsHoldTheCircleThroughTheirCrossings) {
  const Environment env = environmentWith(testing::flatWall(20.0, kCell));
  const double a = 4.0;
  Members plans(env);
  plans.add(straightFrom(Eigen::Vector3d(-a, 0, 0), kLength));
  plans.add(straightFrom(Eigen::Vector3d(a, 0, 0), kLength));
  const double d = straightFunnelRadius(kLength, 100.0);
  const double rho = plans.members()[0].radius_mm;
  ASSERT_EQ(rho, plans.members()[1].radius_mm);
  ASSERT_LE(rho, d);
  ASSERT_GT(rho, d - 0.5);
  const double expected = std::sqrt(rho * rho - a * a);
  const UnionRegion region =
      unionRegionAbout(plans.members(), *env.surface, Eigen::Vector3d::Zero(), -1);
  EXPECT_LE(region.radius.radius_mm, std::sqrt(d * d - a * a));  // the funnels' own bound
  EXPECT_NEAR(region.radius.radius_mm, expected, 0.1);
  EXPECT_EQ(region.radius.limited_by, RadiusLimit::RejectedTriangle);
  EXPECT_FALSE(region.member_own);
  EXPECT_EQ(membersUsed(region.surface), (std::vector<int>{0, 1}));
  // Either plan alone, about the midpoint: d - a.
  for (std::size_t m = 0; m < 2; ++m) {
    const std::vector<RegionMember> one = {plans.members()[m]};
    const UnionRegion alone = unionRegionAbout(one, *env.surface, Eigen::Vector3d::Zero(), -1);
    EXPECT_NEAR(alone.radius.radius_mm, rho - a, 0.1) << m;
  }
  // U* is about the union of the two discs: 2 d^2 (pi - acos(a/d)) + 2 a sqrt(d^2 - a^2).
  const double lens = 2.0 * d * d * std::acos(a / d) - 2.0 * a * std::sqrt(d * d - a * a);
  const double union_area = 2.0 * kPi * d * d - lens;
  EXPECT_NEAR(region.surface.valid_area_mm2, union_area, 0.15 * union_area);
  EXPECT_GT(testing::expectUnionCircleCertified(region, plans.members(), *env.surface, 0.05),
            10000);
}

// A short plan at the origin certifies little; two long ones beside it hold much more
// about its start, and the most robust centre is never below any member's own R.
TEST(UnionRegion, AMemberStartGainsFromItsNeighbours) {
  const Environment env = environmentWith(testing::flatWall(20.0, kCell));
  const double a = 4.0;
  Members plans(env);
  plans.add(straightFrom(Eigen::Vector3d::Zero(), 20.0));
  plans.add(straightFrom(Eigen::Vector3d(-a, 0, 0), kLength));
  plans.add(straightFrom(Eigen::Vector3d(a, 0, 0), kLength));
  const std::vector<RegionMember> members = plans.members();
  const double rho = members[1].radius_mm;
  const UnionRegion about_short =
      unionRegionAbout(members, *env.surface, Eigen::Vector3d::Zero(), 0);
  EXPECT_GT(about_short.radius.radius_mm, 2.0 * members[0].radius_mm);
  EXPECT_NEAR(about_short.radius.radius_mm, std::sqrt(rho * rho - a * a), 0.1);
  testing::expectUnionCircleCertified(about_short, members, *env.surface, 0.05);

  const UnionRegion best = mostRobustUnionRegion(members, *env.surface, 3);
  for (const RegionMember& member : members)
    EXPECT_GE(best.radius.radius_mm, member.radius_mm);
  EXPECT_GE(best.centre_member, 0);
  testing::expectUnionCircleCertified(best, members, *env.surface, 0.05);
}

// With one member about its own start, U* and R* are that plan's U and R.
TEST(UnionRegion, OneMemberIsItsOwnU) {
  const Environment env = environmentWith(testing::airwayCylinder(15.0, 20.0, kCell));
  Members plans(env);
  plans.add(straightFrom(Eigen::Vector3d(0, 0, 15.0), kLength));
  const PlanEvaluation& own = plans.evaluation(0);
  const UnionRegion region =
      unionRegionAbout(plans.members(), *env.surface, own.surface.insertion_point, 0);
  EXPECT_EQ(region.radius.radius_mm, own.radius.radius_mm);
  EXPECT_EQ(region.surface.valid_triangles, own.surface.valid_triangles);
  EXPECT_EQ(region.surface.valid_area_mm2, own.surface.valid_area_mm2);
  EXPECT_EQ(membersUsed(region.surface), std::vector<int>{0});
}

// On a curved wall, plans tilted apart: each piece of U* inside R*'s circle is
// certified by the plan U* names for it, and R* is never below a centre's own R.
TEST(UnionRegion, EveryPointOfTheUnionCircleIsCertifiedByItsMember) {
  const double a = 15.0;
  const Environment env = environmentWith(testing::airwayCylinder(a, 20.0, kCell));
  Members plans(env);
  for (const double x : {-3.0, 0.0, 2.5}) {
    for (const double phi : {-0.15, 0.0, 0.2}) {
      const Eigen::Vector3d start(x, a * std::sin(phi), a * std::cos(phi));
      Plan plan;
      const Eigen::Matrix3d frame =
          Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
      plan.append(Arc{Pose(frame, start), kStraight, x == 0.0 ? 30.0 : kLength, 0.0});
      plans.add(plan);
    }
  }
  const std::vector<RegionMember> members = plans.members();
  const UnionRegion region = mostRobustUnionRegion(members, *env.surface, 4);
  for (int m = 0; m < 4; ++m)
    EXPECT_GE(region.radius.radius_mm, members[static_cast<std::size_t>(m)].radius_mm);
  EXPECT_GT(region.surface.valid_area_mm2, plans.evaluation(0).surface.valid_area_mm2);
  EXPECT_GT(membersUsed(region.surface).size(), 2u);
  EXPECT_GT(testing::expectUnionCircleCertified(region, members, *env.surface, 0.05), 1000);
}

TEST(UnionRegion, NeedsAMember) {
  const Environment env = environmentWith(testing::flatWall(5.0, kCell));
  EXPECT_THROW(unionRegionAbout({}, *env.surface, Eigen::Vector3d::Zero(), -1),
               std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
