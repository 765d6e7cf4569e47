#include "geometry/plan.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "geometry/angles.hpp"

namespace bullseye {
namespace {

// Three sections chained end to start: straight, bent, bent with another twist.
Plan threeSectionPlan() {
  Plan plan;
  Arc a{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(5, 5, 5)), kStraight, 20.0, 0.0};
  plan.append(a);
  Arc b{a.end(), 150.0, 40.0, 1.0};
  plan.append(b);
  Arc c{b.end(), 200.0, 30.0, 4.0};
  plan.append(c);
  return plan;
}

TEST(Plan, TotalLengthAndEnds) {
  const Plan plan = threeSectionPlan();
  EXPECT_DOUBLE_EQ(plan.totalLength(), 90.0);
  EXPECT_TRUE(plan.insertionPose().position.isApprox(Eigen::Vector3d(5, 5, 5)));
  EXPECT_TRUE(plan.poseAt(90.0).position.isApprox(plan.target()));
  EXPECT_TRUE(plan.poseAt(0.0).position.isApprox(Eigen::Vector3d(5, 5, 5)));
  EXPECT_NO_THROW(plan.validate(NeedleParameters{}));
}

TEST(Plan, PoseAtLocatesTheRightSection) {
  const Plan plan = threeSectionPlan();
  EXPECT_EQ(plan.sampleAt(10.0).section, 0);
  EXPECT_EQ(plan.sampleAt(45.0).section, 1);
  EXPECT_EQ(plan.sampleAt(75.0).section, 2);
  EXPECT_TRUE(plan.poseAt(45.0).position.isApprox(plan.sections()[1].positionAt(25.0)));
}

TEST(Plan, SamplingIsContinuousAcrossJoints) {
  const Plan plan = threeSectionPlan();
  const double step = 0.25;
  const auto samples = plan.sample(step);
  ASSERT_GT(samples.size(), 2U);
  EXPECT_DOUBLE_EQ(samples.front().arc_length, 0.0);
  EXPECT_DOUBLE_EQ(samples.back().arc_length, 90.0);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double ds = samples[i].arc_length - samples[i - 1].arc_length;
    EXPECT_GT(ds, 0.0);
    EXPECT_LE(ds, step + 1e-9);
    const double gap = (samples[i].pose.position - samples[i - 1].pose.position).norm();
    EXPECT_LE(gap, ds + 1e-9);   // a chord is never longer than its arc
    EXPECT_GE(gap, 0.999 * ds);  // and these arcs are gentle
    const double turn =
        std::acos(std::min(1.0, samples[i].pose.heading().dot(samples[i - 1].pose.heading())));
    EXPECT_LE(turn, ds / 150.0 + 1e-9);  // heading turns at most at the tightest curvature
  }
}

TEST(Plan, ReversedTwiceIsTheIdentity) {
  const Plan plan = threeSectionPlan();
  const Plan twice = plan.reversed().reversed();
  ASSERT_EQ(twice.sections().size(), plan.sections().size());
  for (std::size_t i = 0; i < plan.sections().size(); ++i) {
    EXPECT_TRUE(
        twice.sections()[i].start.rotation.isApprox(plan.sections()[i].start.rotation, 1e-12));
    EXPECT_TRUE(
        twice.sections()[i].start.position.isApprox(plan.sections()[i].start.position, 1e-12));
    EXPECT_DOUBLE_EQ(twice.sections()[i].gamma, plan.sections()[i].gamma);
  }
}

TEST(Plan, ReversedPassesThroughTheSamePoints) {
  const Plan plan = threeSectionPlan();
  const Plan back = plan.reversed();
  EXPECT_NO_THROW(back.validate(NeedleParameters{}));
  EXPECT_TRUE(back.insertionPose().position.isApprox(plan.target(), 1e-9));
  EXPECT_TRUE(back.target().isApprox(plan.insertionPose().position, 1e-9));
  for (double s = 0.0; s <= 90.0; s += 2.5) {
    EXPECT_NEAR((back.poseAt(s).position - plan.poseAt(90.0 - s).position).norm(), 0.0, 1e-9);
    EXPECT_NEAR((back.poseAt(s).heading() + plan.poseAt(90.0 - s).heading()).norm(), 0.0, 1e-9);
  }
}

TEST(Plan, ValidationNamesTheProblem) {
  NeedleParameters needle;
  Plan tight;
  tight.append(Arc{Pose(), 50.0, 10.0, 0.0});
  try {
    tight.validate(needle);
    FAIL() << "a 50 mm radius must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("section 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("r_min"), std::string::npos) << e.what();
  }

  Plan longPlan;
  longPlan.append(Arc{Pose(), kStraight, 160.0, 0.0});
  EXPECT_THROW(longPlan.validate(needle), std::invalid_argument);

  Plan broken;
  broken.append(Arc{Pose(), kStraight, 10.0, 0.0});
  broken.append(
      Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 11)), kStraight, 10.0, 0.0});
  try {
    broken.validate(needle);
    FAIL() << "a 1 mm gap must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("section 2"), std::string::npos) << e.what();
  }

  Plan kinked;
  kinked.append(Arc{Pose(), kStraight, 10.0, 0.0});
  kinked.append(Arc{Pose(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                         Eigen::Vector3d(0, 0, 10)),
                    kStraight, 10.0, 0.0});
  EXPECT_THROW(kinked.validate(needle), std::invalid_argument);

  EXPECT_THROW(Plan().validate(needle), std::invalid_argument);
}

TEST(Plan, TwistBetweenSectionsIsAllowed) {
  // Rolling the tip about its heading between sections is what gamma does.
  Plan plan;
  Arc a{Pose(), kStraight, 10.0, 0.0};
  plan.append(a);
  plan.append(Arc{a.end().rotatedAboutHeading(1.3), 120.0, 10.0, 0.2});
  EXPECT_NO_THROW(plan.validate(NeedleParameters{}));
}

TEST(Plan, SampleRejectsBadStep) {
  const Plan plan = threeSectionPlan();
  EXPECT_THROW(plan.sample(0.0), std::invalid_argument);
  EXPECT_THROW(plan.sample(-1.0), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye

namespace bullseye {
namespace {

TEST(Plan, TailStartsAtTheRequestedArcLength) {
  Plan plan;
  Arc a{Pose(), kStraight, 20.0, 0.0};
  plan.append(a);
  Arc b{a.end(), 150.0, 40.0, 1.0};
  plan.append(b);
  const Plan rest = plan.tail(35.0);
  EXPECT_NEAR(rest.totalLength(), 25.0, 1e-12);
  EXPECT_NEAR((rest.insertionPose().position - plan.poseAt(35.0).position).norm(), 0.0, 1e-9);
  EXPECT_NEAR((rest.target() - plan.target()).norm(), 0.0, 1e-9);
  EXPECT_NO_THROW(rest.validate(NeedleParameters{}));
  for (double s = 0.0; s <= 25.0; s += 2.5) {
    EXPECT_NEAR((rest.poseAt(s).position - plan.poseAt(35.0 + s).position).norm(), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace bullseye
