// The aiming cone about the bronchoscope's axis (planner.aiming_reference: scope_axis,
// InsertionLimits::scope_axes): the certified heading must lie within the cone of its
// triangle's axis, and still enter the wall within the insertion angle of its normal.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "geometry/angles.hpp"
#include "robustness/guarantee_check.hpp"
#include "robustness/plan_evaluation.hpp"
#include "support/analytic_clearance.hpp"
#include "support/circle_check.hpp"
#include "support/frames.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

using testing::poseWithHeading;
using testing::SphereClearance;
using testing::tiltedFrom;

// A flat wall (normal +z) in free space and a straight plan entering it 30 degrees
// from the normal.
struct Wall {
  Environment env;
  Plan plan;
  Wall() {
    env.clearance = std::make_shared<SphereClearance>(std::vector<SphereClearance::Sphere>{});
    env.surface = std::make_shared<InsertionSurface>(testing::flatWall(20.0, 0.25));
    const Eigen::Vector3d heading =
        tiltedFrom(Eigen::Vector3d::UnitZ(), degreesToRadians(30.0), 0.0);
    plan.append(Arc{poseWithHeading(Eigen::Vector3d::Zero(), heading), kStraight, 40.0, 0.0});
  }
  // The same axis at every triangle.
  std::shared_ptr<const std::vector<Eigen::Vector3d>> axes(const Eigen::Vector3d& axis) const {
    return std::make_shared<const std::vector<Eigen::Vector3d>>(env.surface->triangleCount(), axis);
  }
};

EvaluationOptions withAxes(std::shared_ptr<const std::vector<Eigen::Vector3d>> axes,
                           double cone_deg) {
  EvaluationOptions options;
  options.heading_errors_deg = {2.0, 5.0};
  options.surface.insertion.aiming_max_angle_deg = cone_deg;
  options.surface.insertion.scope_axes = std::move(axes);
  return options;
}

// An axis that is each triangle's normal is the wall-normal cone, bit for bit.
TEST(ScopeAxisAiming, TheNormalAsTheAxisIsTheWallNormalCone) {
  const Wall w;
  for (const double cone : {90.0, 45.0, 33.0}) {
    SCOPED_TRACE(cone);
    EvaluationOptions about_normal;
    about_normal.heading_errors_deg = {2.0, 5.0};
    about_normal.surface.insertion.aiming_max_angle_deg = cone;
    const PlanEvaluation a = evaluatePlan(w.plan, w.env, about_normal);
    const PlanEvaluation b =
        evaluatePlan(w.plan, w.env, withAxes(w.axes(Eigen::Vector3d::UnitZ()), cone));
    EXPECT_EQ(a.radius.radius_mm, b.radius.radius_mm);
    EXPECT_EQ(a.surface.valid_area_mm2, b.surface.valid_area_mm2);
    EXPECT_EQ(a.radiusFor(5.0), b.radiusFor(5.0));
  }
}

// About an axis 20 degrees from the plan's heading (50 from the normal): U and every
// R(alpha) only shrink as the cone narrows, and vanish once it excludes the heading.
TEST(ScopeAxisAiming, TheConeAboutTheScopeOnlyEverShrinksTheRegion) {
  const Wall w;
  const auto axes = w.axes(tiltedFrom(Eigen::Vector3d::UnitZ(), degreesToRadians(50.0), 0.0));
  std::vector<double> previous(3, std::numeric_limits<double>::infinity());
  double previous_area = std::numeric_limits<double>::infinity();
  for (const double cone : {90.0, 60.0, 40.0, 30.0, 25.0, 22.0, 18.0}) {
    SCOPED_TRACE(std::to_string(cone) + " degree cone");
    const PlanEvaluation e = evaluatePlan(w.plan, w.env, withAxes(axes, cone));
    const std::vector<double> radii = {e.radius.radius_mm, e.radiusFor(2.0), e.radiusFor(5.0)};
    for (std::size_t i = 0; i < radii.size(); ++i) {
      EXPECT_LE(radii[i], previous[i] + 1e-9) << i;
      previous[i] = radii[i];
    }
    EXPECT_LE(e.surface.valid_area_mm2, previous_area + 1e-9);
    previous_area = e.surface.valid_area_mm2;
    if (cone == 40.0) {
      EXPECT_GT(e.radius.radius_mm, 1.0);
    }
    if (cone == 18.0) {
      EXPECT_EQ(e.radius.radius_mm, 0.0) << "the plan's own heading is outside the cone";
    }
  }
  EXPECT_LT(previous_area, 1e-9);
}

// The claim itself: every point of R's circle about the scope's axis is certified
// with that axis, and a witness from sampled points of U enters within its cone.
TEST(ScopeAxisAiming, EveryPointOfTheCircleIsCertifiedAndWitnessedWithinTheCone) {
  const Wall w;
  const Eigen::Vector3d axis = tiltedFrom(Eigen::Vector3d::UnitZ(), degreesToRadians(50.0), 0.0);
  const EvaluationOptions options = withAxes(w.axes(axis), 30.0);
  const PlanEvaluation e = evaluatePlan(w.plan, w.env, options);
  ASSERT_GT(e.radius.radius_mm, 1.0);
  EXPECT_GT(
      testing::expectCircleCertified(e, *w.env.surface, e.radius.radius_mm, 0.1, options.surface),
      100);
  GuaranteeCheckOptions check;
  check.samples = 60;
  check.rim_samples = 30;
  check.insertion = options.surface.insertion.nominalOnly();
  const GuaranteeReport report =
      checkGuarantee(w.plan, e.surface, *w.env.surface, *w.env.clearance, w.env.needle, check);
  EXPECT_EQ(report.witnessed, report.sampled);
  for (const WitnessSample& s : report.samples) {
    ASSERT_TRUE(s.found);
    const Eigen::Vector3d heading = s.witness.insertionPose().heading();
    EXPECT_GE(heading.dot(axis), std::cos(degreesToRadians(30.0)) - 1e-9);
  }
  // About the opposite side of the normal the cone excludes every heading of the plan.
  const Eigen::Vector3d away = tiltedFrom(Eigen::Vector3d::UnitZ(), degreesToRadians(50.0), kPi);
  EXPECT_EQ(evaluatePlan(w.plan, w.env, withAxes(w.axes(away), 30.0)).radius.radius_mm, 0.0);
}

// A triangle without a route has no axis: nothing there can be aimed at.
TEST(ScopeAxisAiming, ATriangleWithoutAnAxisAdmitsNothing) {
  const Wall w;
  const PlanEvaluation e =
      evaluatePlan(w.plan, w.env, withAxes(w.axes(Eigen::Vector3d::Zero()), 90.0));
  EXPECT_EQ(e.radius.radius_mm, 0.0);
  EXPECT_EQ(e.surface.valid_area_mm2, 0.0);
  InsertionLimits limits;
  limits.scope_axes = w.axes(Eigen::Vector3d::Zero());
  EXPECT_FALSE(limits.admitsNominal(Eigen::Vector3d::UnitZ(), 0, Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(limits.admitsNominal(Eigen::Vector3d::UnitZ(), -1, Eigen::Vector3d::UnitZ()));
  // tiltedFrom(z, angle, 0) leans toward e1.
  const Eigen::Vector3d e1 = testing::across(Eigen::Vector3d::UnitZ()).first;
  limits.scope_axes = w.axes(e1);
  limits.aiming_max_angle_deg = 60.0;
  const Eigen::Vector3d leaning = tiltedFrom(Eigen::Vector3d::UnitZ(), degreesToRadians(40.0), 0.0);
  EXPECT_TRUE(limits.admitsNominal(leaning, 0, Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(limits.admitsNominal(Eigen::Vector3d::UnitZ(), 0, Eigen::Vector3d::UnitZ()))
      << "90 degrees from the scope's axis";
  limits.max_insertion_angle_deg = 30.0;
  EXPECT_FALSE(limits.admitsNominal(leaning, 0, Eigen::Vector3d::UnitZ()))
      << "40 degrees from the normal";
}

}  // namespace
}  // namespace bullseye
