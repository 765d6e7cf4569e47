// The certificate behind U, checked by constructing it: from random points of every
// disc up to its certified offset (the rim included), the arc to the disc's landing
// has radius >= r_min, starts within the tilt the surface test allows for, fits the
// needle length and clears every obstacle by the needle radius; the plan from the
// landing on is clear. And the surface test rejects what it must.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "geometry/angles.hpp"
#include "geometry/steering.hpp"
#include "robustness/funnel.hpp"
#include "robustness/funnel_growth.hpp"
#include "robustness/landing_certificate.hpp"
#include "robustness/valid_insertion_surface.hpp"
#include "support/analytic_clearance.hpp"
#include "support/frames.hpp"

namespace bullseye {
namespace {

using testing::across;
using testing::poseWithHeading;
using testing::SphereClearance;

Environment freeSpace(std::vector<SphereClearance::Sphere> spheres = {}) {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(std::move(spheres));
  return env;
}

// A straight plan along +z from the origin lined by obstacles just outside its free
// funnel (d(s) + 0.8 mm at distance s back from the target at z = length), given
// as a lower bound of the distance to that surface (its slope is at most 0.6).
class LinedClearance : public ClearanceField {
 public:
  explicit LinedClearance(double length) : length_(length) {}
  double clearance(const Eigen::Vector3d& p) const override {
    const double s = std::clamp(length_ - p.z(), 0.0, 60.0);
    const double wall = straightFunnelRadius(s, 100.0) + 0.8;
    return std::max(0.0, 0.85 * (wall - std::hypot(p.x(), p.y())));
  }
  double resolution() const override { return 0.5; }
  std::string name() const override { return "lined funnel"; }

 private:
  double length_;
};

struct Summary {
  int checked = 0;
  double certified_fraction = 0.0;  // mean of certified offset / funnel radius
};

Summary expectCertified(const Plan& plan, const Environment& env, int points, unsigned seed) {
  Summary summary;
  const Funnel funnel = computeFunnel(plan, env);
  EXPECT_FALSE(funnel.plan_collides);
  LandingCertificate certificate(funnel);
  const double r_min = env.needle.min_radius_mm;
  const double needle = env.collisionDistance();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, funnel.samples.size() - 2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int discs = 0;
  for (int n = 0; n < points; ++n) {
    const std::size_t k = pick(rng);
    const FunnelSample& s = funnel.samples[k];
    const LandingCertificate::Disc& disc = certificate.disc(k);
    if (s.radius > 0.1) {
      summary.certified_fraction += disc.offset_mm / s.radius;
      ++discs;
    }
    EXPECT_LE(disc.offset_mm, s.radius + 1e-12);
    if (disc.landing < 0)
      continue;
    const auto [e1, e2] = across(s.tangent);
    const double phi = 2.0 * kPi * unit(rng);
    // Half the points on the rim, where an over-promise shows first.
    const double delta = disc.offset_mm * (n % 2 == 0 ? 1.0 : std::sqrt(unit(rng)));
    const Eigen::Vector3d point = s.centre + delta * (std::cos(phi) * e1 + std::sin(phi) * e2);
    const FunnelSample& landing = funnel.samples[static_cast<std::size_t>(disc.landing)];
    const Pose join = poseWithHeading(landing.centre, landing.tangent);
    const SteeringArc back = steerToPoint(join.headingReversed(), point);
    const std::string where = "disc at " + std::to_string(s.arc_length) + " mm, offset " +
                              std::to_string(delta) + ", direction " + std::to_string(phi);
    EXPECT_TRUE(back.ahead) << where;
    if (!back.ahead)
      continue;
    EXPECT_GE(back.radius, r_min * (1.0 - 1e-9)) << where;
    const Arc approach = back.fromPose(join.headingReversed()).reversed();
    const double tilt = std::acos(std::clamp(approach.start.heading().dot(s.tangent), -1.0, 1.0));
    EXPECT_LE(tilt, certificate.tiltBound(k, delta) + 1e-9) << where;
    EXPECT_LE(approach.length + (funnel.samples.back().arc_length - landing.arc_length),
              env.needle.max_length_mm + 1e-9)
        << where;
    double worst = std::numeric_limits<double>::infinity();
    for (double a = 0.0; a <= approach.length; a += 0.02)
      worst = std::min(worst, env.clearance->clearance(approach.positionAt(a)));
    EXPECT_GE(worst, needle - 1e-9) << where;
    ++summary.checked;
  }
  summary.certified_fraction /= std::max(1, discs);
  std::printf("  %d points; certified offset / funnel radius %.3f on average\n", summary.checked,
              summary.certified_fraction);
  return summary;
}

Plan straight(double length) {
  Plan plan;
  plan.append(Arc{Pose(), kStraight, length, 0.0});
  return plan;
}

TEST(FunnelCertificate, StraightPlanInFreeSpaceIsCertifiedToTheFunnelRadius) {
  const Plan plan = straight(40.0);
  const Summary s = expectCertified(plan, freeSpace(), 400, 1);
  EXPECT_GT(s.checked, 350);
  // In free space a straight plan's certificate is the funnel: every disc in full
  // (the rim point's arc lands on the target).
  const Funnel funnel = computeFunnel(plan, freeSpace());
  LandingCertificate certificate(funnel);
  for (std::size_t k = 0; k + 1 < funnel.samples.size(); ++k)
    EXPECT_NEAR(certificate.disc(k).offset_mm, funnel.samples[k].radius,
                2e-3 * funnel.samples[k].radius + 1e-6)
        << funnel.samples[k].arc_length;
}

TEST(FunnelCertificate, StraightPlanShrunkBesideASphere) {
  const Environment env = freeSpace({{Eigen::Vector3d(8.0, 0.0, 20.0), 4.0}});
  expectCertified(straight(60.0), env, 400, 2);
}

TEST(FunnelCertificate, StraightPlanLinedByObstacles) {
  Environment env;
  env.clearance = std::make_shared<LinedClearance>(40.0);
  expectCertified(straight(40.0), env, 400, 3);
}

TEST(FunnelCertificate, CurvedSection) {
  Plan plan;
  plan.append(Arc{Pose(), 200.0, 50.0, 0.7});
  expectCertified(plan, freeSpace(), 400, 4);
}

// Plans of three to eight sections with radii from r_min to 1 m and random twists,
// some with obstacles beside them: sections nearly as tight as r_min, joints between
// bending planes, shrinks.
TEST(FunnelCertificate, RandomMultiSectionPlans) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Plan plan;
    Pose at;
    const int count = 3 + trial % 6;
    for (int i = 0; i < count; ++i) {
      const double radius = unit(rng) < 0.2 ? kStraight : 100.0 + 900.0 * unit(rng) * unit(rng);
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
    expectCertified(plan, freeSpace(spheres), 250, 20 + static_cast<unsigned>(trial));
  }
}

// The counterexample of the parallel-heading rule: a straight 40 mm plan
// (d = 8.35 mm at q_1), a facet 8 mm off axis. Entering there needs the needle
// tilted toward the plan by about 23 degrees; a facet whose normal leans 75 degrees
// outward would need 98 from the normal and is rejected; one leaning 60 degrees is
// accepted (83); near the axis the tilt needed is small, so 75 degrees passes there.
TEST(FunnelCertificate, SurfaceTestUsesTheTiltTheCertificateNeeds) {
  const Funnel funnel = computeFunnel(straight(40.0), freeSpace());
  LandingCertificate certificate(funnel);
  const std::size_t start = static_cast<std::size_t>(&funnel.atInsertion() - funnel.samples.data());
  EXPECT_NEAR(certificate.tiltBound(start, 8.0), 2.0 * std::atan(8.0 / 40.0), 0.02);
  const auto leaning = [](double degrees) {
    const double a = degreesToRadians(degrees);
    return Eigen::Vector3d(std::sin(a), 0.0, std::cos(a));
  };
  const ValidSurfaceOptions options;  // 90 degrees
  const Eigen::Vector3d rim(8.0, 0.0, 0.0);
  EXPECT_TRUE(classifyPatch(certificate, rim, 0.1, leaning(75.0), 0.01, start, options).inside);
  EXPECT_FALSE(classifyPatch(certificate, rim, 0.1, leaning(75.0), 0.01, start, options).faces);
  EXPECT_FALSE(classifyPatch(certificate, rim, 0.1, leaning(-75.0), 0.01, start, options).faces);
  EXPECT_TRUE(classifyPatch(certificate, rim, 0.1, leaning(60.0), 0.01, start, options).valid());
  const Eigen::Vector3d near_axis(0.5, 0.0, 0.0);
  EXPECT_TRUE(
      classifyPatch(certificate, near_axis, 0.1, leaning(75.0), 0.01, start, options).valid());
  // A stricter device angle rejects the rim facet at 60 degrees too.
  ValidSurfaceOptions strict;
  strict.insertion.max_insertion_angle_deg = 80.0;
  EXPECT_FALSE(classifyPatch(certificate, rim, 0.1, leaning(60.0), 0.01, start, strict).faces);
  // Zero area: no normal, never facing.
  EXPECT_FALSE(classifyPatch(certificate, near_axis, 0.1, leaning(0.0), 0.0, start, options).faces);
}

TEST(FunnelCertificate, ExtensionEndsAtItsFirstCollision) {
  // A sphere on the extension line 5 mm before q_1.
  const Environment env = freeSpace({{Eigen::Vector3d(0.0, 0.0, -6.0), 1.0}});
  const Funnel funnel = computeFunnel(straight(40.0), env);
  EXPECT_TRUE(funnel.extension_blocked);
  EXPECT_FALSE(funnel.plan_collides);
  // The first disc whose centre is within the needle radius (+ its step's cover) of
  // the sphere is at about -5 + 0.5; nothing of the extension lies beyond it.
  EXPECT_LT(funnel.extension_length, 4.6);
  EXPECT_GT(funnel.extension_length, 4.0);
  for (const FunnelSample& s : funnel.samples) {
    EXPECT_GE(s.arc_length, -funnel.extension_length - 1e-9);
    EXPECT_GE(env.coveredRadius(env.clearance->clearance(s.centre), 0.5 * env.checkStep()),
              env.collisionDistance());
  }
  // Unblocked, it runs its full 10 mm.
  EXPECT_FALSE(computeFunnel(straight(40.0), freeSpace()).extension_blocked);
}

}  // namespace
}  // namespace bullseye
