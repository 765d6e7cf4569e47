// U(alpha), the start region robust to heading errors up to alpha too
// (docs/funnel.md section 8): the straight plan's closed forms, a brute force over
// headings, the certificate's paths built and checked against the exact obstacles
// from random points and headings, and monotonicity in alpha.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "geometry/angles.hpp"
#include "geometry/steering.hpp"
#include "planning/anytime_search.hpp"
#include "robustness/funnel.hpp"
#include "robustness/funnel_growth.hpp"
#include "robustness/guarantee_check.hpp"
#include "robustness/heading_certificate.hpp"
#include "robustness/plan_evaluation.hpp"
#include "support/analytic_clearance.hpp"
#include "support/frames.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

using testing::across;
using testing::poseWithHeading;
using testing::SphereClearance;
using testing::tiltedFrom;

constexpr double kRMin = 100.0;

Environment freeSpace(std::vector<SphereClearance::Sphere> spheres = {}) {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(std::move(spheres));
  return env;
}

Plan straight(double length) {
  Plan plan;
  plan.append(Arc{Pose(), kStraight, length, 0.0});
  return plan;
}

// Straight plan in free space, a point at distance s before the target: every heading
// within alpha of the certified one reaches the target by one arc of radius >= r
// when (s - r sin alpha)^2 + (delta - r cos alpha)^2 >= r^2.
double straightOracleOffset(double s, double alpha, double r) {
  if (s < 2.0 * r * std::sin(alpha))
    return -1.0;  // not even the plan point: the target lies inside its turning circle
  return r * std::cos(alpha) -
         std::sqrt(std::max(0.0, r * r - std::pow(s - r * std::sin(alpha), 2)));
}

// R(alpha) of a flat wall crossed perpendicularly by a straight plan of length L.
double straightOracleRadius(double length, double alpha_deg) {
  return std::min(straightFunnelRadius(length, kRMin),
                  straightOracleOffset(length, degreesToRadians(alpha_deg), kRMin));
}

TEST(HeadingCertificate, StraightPlanInFreeSpaceFollowsTheClosedForm) {
  const Funnel funnel = computeFunnel(straight(40.0), freeSpace());
  LandingCertificate landing(funnel);
  for (const double degrees : {1.0, 2.0, 5.0, 10.0}) {
    const double alpha = degreesToRadians(degrees);
    HeadingCertificate heading(landing, alpha);
    int certified = 0;
    for (std::size_t k = 0; k + 1 < funnel.samples.size(); ++k) {
      const FunnelSample& s = funnel.samples[k];
      const double to_target = funnel.samples.back().arc_length - s.arc_length;
      const double oracle = straightOracleOffset(to_target, alpha, kRMin);
      const HeadingCertificate::Disc& d = heading.disc(k);
      SCOPED_TRACE(std::to_string(degrees) + " degrees, " + std::to_string(to_target) + " mm");
      if (oracle < 0.0) {
        EXPECT_LT(d.landing, 0);
        continue;
      }
      ASSERT_GE(d.landing, 0);
      const double expected = std::min(oracle, landing.disc(k).offset_mm);
      EXPECT_LE(d.offset_mm, expected + 1e-9);
      EXPECT_NEAR(d.offset_mm, expected, 2e-3 * s.radius + 1e-6);
      ++certified;
    }
    EXPECT_GT(certified, 20);
  }
}

// The plan point at distance D from the target tolerates asin(D / (2 r)): the arc
// from it to the target then has radius exactly r.
TEST(HeadingCertificate, PlanToleranceOfAStraightPlan) {
  const Funnel funnel = computeFunnel(straight(60.0), freeSpace());
  LandingCertificate landing(funnel);
  HeadingCertificate heading(landing, degreesToRadians(2.0));
  for (std::size_t j = 0; j + 1 < funnel.samples.size(); j += 7) {
    const double to_target = funnel.samples.back().arc_length - funnel.samples[j].arc_length;
    EXPECT_NEAR(heading.planTolerance(j), std::asin(to_target / (2.0 * kRMin)), 1e-9) << to_target;
  }
}

// Independent of the certificate's bounds: per offset, headings on the cone's
// boundary (where the worst one lies) in 720 directions, each steered to the target.
TEST(HeadingCertificate, BruteForceOverHeadingsAgreesOnAStraightPlan) {
  const double length = 60.0;
  const Funnel funnel = computeFunnel(straight(length), freeSpace());
  LandingCertificate landing(funnel);
  const Eigen::Vector3d target(0.0, 0.0, length);
  const Pose at_target = poseWithHeading(target, Eigen::Vector3d::UnitZ());
  const auto all_headings_reach = [&](double s, double delta, double alpha) {
    const Eigen::Vector3d y(delta, 0.0, length - s);
    const SteeringArc back = steerToPoint(at_target.headingReversed(), y);
    const Eigen::Vector3d nominal =
        back.fromPose(at_target.headingReversed()).reversed().start.heading();
    for (int i = 0; i < 720; ++i) {
      const Eigen::Vector3d h = tiltedFrom(nominal, alpha, 2.0 * kPi * i / 720.0);
      if (!steerToPoint(poseWithHeading(y, h), target).feasible(kRMin))
        return false;
    }
    return true;
  };
  for (const double degrees : {2.0, 5.0}) {
    const double alpha = degreesToRadians(degrees);
    HeadingCertificate heading(landing, alpha);
    for (const double s : {20.0, 30.0, 45.0, 60.0}) {
      std::size_t k = 0;
      while (funnel.samples.back().arc_length - funnel.samples[k].arc_length > s + 1e-9)
        ++k;
      const double at = funnel.samples.back().arc_length - funnel.samples[k].arc_length;
      double lo = 0.0;
      double hi = funnel.samples[k].radius;
      if (all_headings_reach(at, hi, alpha)) {
        lo = hi;
      } else {
        for (int i = 0; i < 40; ++i) {
          const double mid = 0.5 * (lo + hi);
          (all_headings_reach(at, mid, alpha) ? lo : hi) = mid;
        }
      }
      const double certified = heading.disc(k).offset_mm;
      SCOPED_TRACE(std::to_string(degrees) + " degrees at " + std::to_string(at) + " mm");
      EXPECT_LE(certified, lo + 1e-6);
      EXPECT_GE(certified, 0.99 * lo - 1e-3);
    }
  }
}

struct WitnessSummary {
  int checked = 0;
  double certified_fraction = 0.0;  // heading-robust offset / landing offset, mean
};

// From random points of every disc up to its heading-robust offset (half on it) and
// headings within alpha of the certified one (half on the cone's boundary), builds
// the certificate's path: the arc to the landing, then the chain of arcs between plan
// points to the target, and checks each arc against the exact obstacles.
WitnessSummary expectWitnesses(const Plan& plan, const Environment& env, double degrees, int points,
                               unsigned seed) {
  WitnessSummary summary;
  const Funnel funnel = computeFunnel(plan, env);
  EXPECT_FALSE(funnel.plan_collides);
  LandingCertificate landing(funnel);
  const double alpha = degreesToRadians(degrees);
  HeadingCertificate heading(landing, alpha);
  const double needle = env.collisionDistance();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, funnel.samples.size() - 2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int discs = 0;
  const auto check_arc = [&](const Pose& from, const Eigen::Vector3d& to,
                             const std::string& where) -> std::optional<Arc> {
    const SteeringArc steer = steerToPoint(from, to);
    EXPECT_TRUE(steer.ahead) << where;
    if (!steer.ahead)
      return std::nullopt;
    EXPECT_GE(steer.radius, kRMin * (1.0 - 1e-9)) << where;
    const Arc arc = steer.fromPose(from);
    double worst = std::numeric_limits<double>::infinity();
    for (double a = 0.0; a <= arc.length; a += 0.02)
      worst = std::min(worst, env.clearance->clearance(arc.positionAt(a)));
    EXPECT_GE(worst, needle - 1e-9) << where;
    return arc;
  };
  for (int n = 0; n < points; ++n) {
    const std::size_t k = pick(rng);
    const FunnelSample& s = funnel.samples[k];
    const HeadingCertificate::Disc& disc = heading.disc(k);
    EXPECT_LE(disc.offset_mm, landing.disc(k).offset_mm + 1e-12);
    if (landing.disc(k).offset_mm > 0.1) {
      summary.certified_fraction += disc.offset_mm / landing.disc(k).offset_mm;
      ++discs;
    }
    if (disc.landing < 0)
      continue;
    const auto [e1, e2] = across(s.tangent);
    const double around = 2.0 * kPi * unit(rng);
    const double delta = disc.offset_mm * (n % 2 == 0 ? 1.0 : std::sqrt(unit(rng)));
    const Eigen::Vector3d y = s.centre + delta * (std::cos(around) * e1 + std::sin(around) * e2);
    const Eigen::Vector3d nominal = heading.certifiedHeading(k, y);
    const double error = alpha * (n % 4 < 2 ? 1.0 : std::sqrt(unit(rng)));
    const Eigen::Vector3d h = tiltedFrom(nominal, error, 2.0 * kPi * unit(rng));
    const std::string where = "disc at " + std::to_string(s.arc_length) + " mm, offset " +
                              std::to_string(delta) + ", heading error " +
                              std::to_string(radiansToDegrees(error));
    EXPECT_LE(std::acos(std::clamp(h.dot(s.tangent), -1.0, 1.0)),
              heading.headingSpread(k, delta) + 1e-9)
        << where;
    // The arc to the landing, then the chain.
    std::vector<std::size_t> stops{static_cast<std::size_t>(disc.landing)};
    for (const std::size_t next : heading.chainFrom(stops.front()))
      stops.push_back(next);
    EXPECT_EQ(stops.back(), funnel.samples.size() - 1) << where;
    Pose tip = poseWithHeading(y, h);
    double length = 0.0;
    bool complete = true;
    for (std::size_t i = 0; i < stops.size(); ++i) {
      const FunnelSample& stop = funnel.samples[stops[i]];
      const std::optional<Arc> arc = check_arc(tip, stop.centre, where);
      if (!arc) {
        complete = false;
        break;
      }
      length += arc->length;
      tip = arc->end();
      if (i + 1 < stops.size()) {
        // Arrives within the tolerance of the plan point it reaches.
        const double off = std::acos(std::clamp(tip.heading().dot(stop.tangent), -1.0, 1.0));
        EXPECT_LE(off, heading.planTolerance(stops[i]) + 1e-9) << where;
      }
    }
    if (!complete)
      continue;
    EXPECT_LE(length, env.needle.max_length_mm + 1e-9) << where;
    ++summary.checked;
  }
  summary.certified_fraction /= std::max(1, discs);
  std::printf("  %.0f degrees: %d paths; heading-robust / certified offset %.3f on average\n",
              degrees, summary.checked, summary.certified_fraction);
  return summary;
}

TEST(HeadingCertificate, PathsFromPerturbedHeadingsOnAStraightPlan) {
  const WitnessSummary free = expectWitnesses(straight(50.0), freeSpace(), 5.0, 300, 1);
  EXPECT_GT(free.checked, 200);
  const Environment beside = freeSpace({{Eigen::Vector3d(8.0, 0.0, 25.0), 4.0}});
  EXPECT_GT(expectWitnesses(straight(60.0), beside, 3.0, 300, 2).checked, 150);
}

TEST(HeadingCertificate, PathsFromPerturbedHeadingsOnACurvedSection) {
  Plan plan;
  plan.append(Arc{Pose(), 200.0, 50.0, 0.7});
  EXPECT_GT(expectWitnesses(plan, freeSpace(), 2.0, 300, 3).checked, 100);
}

// Plans of three to eight sections with random radii and twists, half of them with
// an obstacle beside them: the arcs between plan points of the chain.
TEST(HeadingCertificate, PathsFromPerturbedHeadingsOnRandomMultiSectionPlans) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 8; ++trial) {
    Plan plan;
    Pose at;
    const int count = 3 + trial % 6;
    for (int i = 0; i < count; ++i) {
      const double radius = unit(rng) < 0.3 ? kStraight : 150.0 + 900.0 * unit(rng) * unit(rng);
      const Arc arc{at, radius, 4.0 + 16.0 * unit(rng), 2.0 * kPi * unit(rng)};
      plan.append(arc);
      at = arc.end();
    }
    std::vector<SphereClearance::Sphere> spheres;
    if (trial % 2 == 1) {
      const Pose mid = plan.poseAt(0.4 * plan.totalLength());
      spheres.push_back({mid.position + 7.0 * mid.rotation.col(0), 3.0});
    }
    SCOPED_TRACE("trial " + std::to_string(trial));
    checked +=
        expectWitnesses(plan, freeSpace(spheres), 2.0, 200, 30 + static_cast<unsigned>(trial))
            .checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(HeadingCertificate, NeverGrowsWithTheTolerance) {
  Plan plan;
  plan.append(Arc{Pose(), kStraight, 20.0, 0.0});
  plan.append(Arc{plan.poseAt(20.0), 300.0, 30.0, 1.1});
  const Environment env =
      freeSpace({{plan.poseAt(25.0).position + Eigen::Vector3d(6.0, 0, 0), 3.0}});
  const Funnel funnel = computeFunnel(plan, env);
  LandingCertificate landing(funnel);
  std::vector<double> previous(funnel.samples.size());
  for (std::size_t k = 0; k < previous.size(); ++k)
    previous[k] = landing.disc(k).offset_mm;
  int positive = 0;
  for (const double degrees : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    HeadingCertificate heading(landing, degreesToRadians(degrees));
    for (std::size_t k = 0; k + 1 < funnel.samples.size(); ++k) {
      const double offset = heading.disc(k).landing >= 0 ? heading.disc(k).offset_mm : -1.0;
      EXPECT_LE(offset, previous[k] + 1e-9) << degrees << " degrees, disc " << k;
      previous[k] = offset;
      positive += offset > 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(positive, 100);
  EXPECT_THROW(HeadingCertificate(landing, 0.0), std::invalid_argument);
}

TEST(HeadingRobustness, FlatWallRadiusFollowsTheClosedForm) {
  Environment env = freeSpace();
  env.surface = std::make_shared<InsertionSurface>(testing::flatWall(20.0, 0.25));
  EvaluationOptions options;
  options.heading_errors_deg = {5.0, 2.0, 2.0, 0.0};
  const PlanEvaluation e = evaluatePlan(straight(40.0), env, options);
  ASSERT_EQ(e.heading.size(), 2u);
  EXPECT_EQ(e.heading[0].heading_error_deg, 2.0);
  EXPECT_EQ(e.heading[1].heading_error_deg, 5.0);
  double previous = e.radius.radius_mm;
  const ValidInsertionSurface* outer = &e.surface;
  for (const HeadingRobustness& h : e.heading) {
    const double expected = straightOracleRadius(40.0, h.heading_error_deg);
    SCOPED_TRACE(std::to_string(h.heading_error_deg) + " degrees");
    EXPECT_LE(h.radius.radius_mm, expected + 1e-6);
    EXPECT_GE(h.radius.radius_mm, expected - 0.5);
    EXPECT_LE(h.radius.radius_mm, previous);
    EXPECT_EQ(e.radiusFor(h.heading_error_deg), h.radius.radius_mm);
    previous = h.radius.radius_mm;
    // U(alpha) lies in U of the smaller tolerance.
    for (const int t : h.surface.valid_triangles)
      EXPECT_NE(std::find(outer->valid_triangles.begin(), outer->valid_triangles.end(), t),
                outer->valid_triangles.end());
    outer = &h.surface;
  }
  EXPECT_NEAR(e.heading[0].radius.radius_mm, 6.85, 0.5);  // R(2) for L = 40 mm
  EXPECT_NEAR(e.heading[1].radius.radius_mm, 4.64, 0.5);  // R(5)
  EXPECT_EQ(e.radiusFor(0.0), e.radius.radius_mm);
  EXPECT_THROW(e.radiusFor(3.0), std::out_of_range);
}

// planner.heading_tolerance_deg: the search scores each plan by R(alpha*), and
// computes no other ring per plan.
TEST(HeadingRobustness, TheSearchScoresRAlphaForTheConfiguredTolerance) {
  auto env = std::make_shared<Environment>(freeSpace());
  env->surface = std::make_shared<InsertionSurface>(testing::flatWall(20.0, 0.25));
  EvaluationOptions options;
  options.heading_errors_deg = {2.0, 5.0};
  options.scored_heading_error_deg = 5.0;
  FunnelEvaluator evaluator(env, options);
  const RobustnessEvaluator::Score score = evaluator.score(straight(40.0), 0.0);
  ASSERT_TRUE(score.funnel.has_value());
  ASSERT_EQ(score.funnel->heading.size(), 1u);
  EXPECT_EQ(score.radius_mm, score.funnel->heading[0].radius.radius_mm);
  EXPECT_NEAR(score.radius_mm, straightOracleRadius(40.0, 5.0), 0.5);
  EXPECT_LT(score.radius_mm, score.funnel->radius.radius_mm - 2.0);
  options.scored_heading_error_deg = 0.0;
  FunnelEvaluator plain(env, options);
  const RobustnessEvaluator::Score r = plain.score(straight(40.0), 0.0);
  EXPECT_TRUE(r.funnel->heading.empty());
  EXPECT_EQ(r.radius_mm, r.funnel->radius.radius_mm);
}

// aiming_max_angle_deg: the certified heading must lie in the device's cone about
// the wall normal. A straight plan entering a flat wall 30 degrees from its normal:
// U and every R(alpha) shrink as the cone narrows, and vanish once the cone
// excludes the plan's own heading.
TEST(HeadingRobustness, TheAimingConeOnlyEverShrinksTheRegion) {
  Environment env = freeSpace();
  env.surface = std::make_shared<InsertionSurface>(testing::flatWall(20.0, 0.25));
  const Eigen::Vector3d heading = tiltedFrom(Eigen::Vector3d::UnitZ(), degreesToRadians(30.0), 0.0);
  Plan plan;
  plan.append(Arc{poseWithHeading(Eigen::Vector3d::Zero(), heading), kStraight, 40.0, 0.0});
  EvaluationOptions options;
  options.heading_errors_deg = {2.0, 5.0};
  std::vector<double> previous(3, std::numeric_limits<double>::infinity());
  double previous_area = std::numeric_limits<double>::infinity();
  for (const double cone : {90.0, 60.0, 45.0, 38.0, 33.0, 25.0}) {
    options.surface.insertion.aiming_max_angle_deg = cone;
    const PlanEvaluation e = evaluatePlan(plan, env, options);
    SCOPED_TRACE(std::to_string(cone) + " degree cone");
    const std::vector<double> radii = {e.radius.radius_mm, e.radiusFor(2.0), e.radiusFor(5.0)};
    for (std::size_t i = 0; i < radii.size(); ++i) {
      EXPECT_LE(radii[i], previous[i] + 1e-9) << i;
      previous[i] = radii[i];
    }
    EXPECT_LE(e.surface.valid_area_mm2, previous_area + 1e-9);
    previous_area = e.surface.valid_area_mm2;
    if (cone == 90.0) {
      EXPECT_GT(e.radiusFor(5.0), 1.0);
    }
    if (cone == 25.0) {
      EXPECT_EQ(e.radius.radius_mm, 0.0) << "the plan's own heading is outside the cone";
    }
  }
  EXPECT_LT(previous_area, 1e-9);
}

// The Monte-Carlo baseline on the flat wall: it finds the closed form, and the
// certified U(alpha) and R(alpha) are never above what it finds.
TEST(HeadingMonteCarlo, FindsTheClosedFormOnAFlatWall) {
  Environment env = freeSpace();
  env.surface = std::make_shared<InsertionSurface>(testing::flatWall(20.0, 0.25));
  const Plan plan = straight(40.0);
  EvaluationOptions options;
  options.heading_errors_deg = {2.0, 5.0};
  const PlanEvaluation e = evaluatePlan(plan, env, options);
  HeadingMonteCarloOptions mc;
  mc.headings = 12;
  for (const double degrees : {0.0, 2.0, 5.0}) {
    SCOPED_TRACE(std::to_string(degrees) + " degrees");
    const HeadingMonteCarloResult r = estimateHeadingRegion(
        plan, e.surface, *env.surface, *env.clearance, env.needle, degrees, {}, mc);
    const double oracle = straightOracleRadius(40.0, degrees);
    EXPECT_NEAR(r.radius_mm, oracle, 0.3);
    EXPECT_NEAR(r.area_mm2, kPi * oracle * oracle, 0.15 * kPi * oracle * oracle);
    EXPECT_LE(e.radiusFor(degrees), r.radius_mm + 0.2);
    const double certified_area = degrees > 0.0
                                      ? e.heading[degrees == 2.0 ? 0 : 1].surface.valid_area_mm2
                                      : e.surface.valid_area_mm2;
    EXPECT_LE(certified_area, r.area_mm2 * 1.05);
    EXPECT_GT(r.points, static_cast<long>(r.area_mm2 / 0.03125));  // 0.25 mm cells, two triangles
  }
}

// R(alpha) counts the frontier of U(alpha) and never exceeds the R of a smaller
// tolerance: whatever bounds that one is invalid for alpha too, even where the
// search for U(alpha) stops before reaching it.
TEST(HeadingRobustness, NeverAboveTheRadiusOfASmallerTolerance) {
  Environment env = freeSpace();
  env.surface = std::make_shared<InsertionSurface>(testing::flatWall(20.0, 0.25));
  PlanEvaluation e = evaluatePlan(straight(40.0), env);
  ASSERT_GT(e.radius.radius_mm, 6.0);
  e.radius.radius_mm = 1.0;  // as if a frontier point at 1 mm bounded R
  e.radius.limited_by = RadiusLimit::OpenEdge;
  addHeadingRobustness(e, env, {5.0, 2.0});
  EXPECT_EQ(e.radiusFor(2.0), 1.0);
  EXPECT_EQ(e.heading[0].radius.limited_by, RadiusLimit::OpenEdge);
  EXPECT_EQ(e.radiusFor(5.0), 1.0);
  EXPECT_GT(e.heading[1].surface.valid_area_mm2, 0.0) << "U(alpha) itself is kept";
}

}  // namespace
}  // namespace bullseye
