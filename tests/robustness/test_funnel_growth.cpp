#include "robustness/funnel_growth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "geometry/angles.hpp"
#include "geometry/arc.hpp"

namespace bullseye {
namespace {

constexpr double kMinRadius = 100.0;

FunnelState growInSteps(FunnelState state, double curvature, double length, double step) {
  for (double done = 0.0; done < length - 1e-12;) {
    const double h = std::min(step, length - done);
    state = growFunnelBackward(state, curvature, h, kMinRadius);
    done += h;
  }
  return state;
}

TEST(FunnelGrowth, StraightFromTheTargetMatchesTheClosedForm) {
  for (double s : {0.5, 5.0, 20.0, 60.0, 95.0}) {
    const FunnelState one = growFunnelBackward({}, 0.0, s, kMinRadius);
    EXPECT_NEAR(one.radius, straightFunnelRadius(s, kMinRadius), 1e-9) << s;
    EXPECT_NEAR(one.beta, std::asin(s / kMinRadius), 1e-9) << s;
    const FunnelState many = growInSteps({}, 0.0, s, 0.25);
    EXPECT_NEAR(many.radius, straightFunnelRadius(s, kMinRadius), 1e-9) << s;
  }
  EXPECT_NEAR(straightFunnelRadius(60.0, 100.0), 20.0, 1e-12);
}

TEST(FunnelGrowth, StepSizeDoesNotChangeTheResult) {
  // Without shrinking, the boundary is one r_min circle: any subdivision of a section
  // must land on the same radius and angle.
  for (double r : {120.0, 200.0, 500.0}) {
    const FunnelState coarse = growFunnelBackward({}, 1.0 / r, 40.0, kMinRadius);
    const FunnelState fine = growInSteps({}, 1.0 / r, 40.0, 0.27);
    EXPECT_NEAR(coarse.radius, fine.radius, 1e-9) << r;
    EXPECT_NEAR(coarse.beta, fine.beta, 1e-9) << r;
  }
}

TEST(FunnelGrowth, CurvedSectionsGrowSlowerThanStraight) {
  const double straight = growFunnelBackward({}, 0.0, 50.0, kMinRadius).radius;
  double previous = straight;
  for (double r : {1000.0, 300.0, 150.0, 110.0}) {
    const double d = growFunnelBackward({}, 1.0 / r, 50.0, kMinRadius).radius;
    EXPECT_LT(d, previous) << r;
    previous = d;
  }
  // A nominal already at r_min leaves no curvature to correct toward the inside.
  EXPECT_NEAR(growFunnelBackward({}, 1.0 / kMinRadius, 50.0, kMinRadius).radius, 0.0, 1e-9);
}

TEST(FunnelGrowth, SmallArcLimitIsTheCurvatureBudget) {
  // For short steps, d ~ s^2/2 (1/r_min - 1/r): what is left of the curvature budget.
  const double r = 250.0;
  const double s = 2.0;
  const double d = growFunnelBackward({}, 1.0 / r, s, kMinRadius).radius;
  EXPECT_NEAR(d, 0.5 * s * s * (1.0 / kMinRadius - 1.0 / r), 1e-5);
}

// Brute force, independent of the circle construction: trace curvature-bounded arcs
// backward from the target (every bending direction, curvature up to 1/r_min) that
// arrive at the target with the nominal's heading, intersect each with the
// cross-section plane at arc length sigma before the target, and keep, per direction
// in that plane, the largest offset reached. The slowest direction is the funnel.
double bruteForceWorstCorrectableOffset(double nominal_radius, double sigma,
                                        double* inside_direction_max) {
  const Arc nominal{Pose(), nominal_radius, 1000.0, 0.0};  // plan runs along the nominal arc
  // Put the target at arc length 200 and look back sigma from it.
  const double target_s = 200.0;
  const Pose target = nominal.poseAt(target_s);
  const Pose section = nominal.poseAt(target_s - sigma);
  const Eigen::Vector3d plane_normal = section.heading();
  constexpr int kDirections = 720;
  std::vector<double> best(kDirections, 0.0);
  const Eigen::Vector3d e1 = section.rotation.col(0);
  const Eigen::Vector3d e2 = section.rotation.col(1);
  for (int c = 0; c <= 10; ++c) {
    const double k = (1.0 / kMinRadius) * c / 10.0;
    for (int d = 0; d < 2880; ++d) {
      const double psi = 2.0 * kPi * d / 2880.0;
      const Arc back{target.headingReversed(), k > 0.0 ? 1.0 / k : kStraight, 0.0, psi};
      // The plane is crossed once within 2 sigma for these curvatures; bisect to it.
      double lo = 0.0;
      double hi = 2.0 * sigma;
      if ((back.positionAt(hi) - section.position).dot(plane_normal) > 0.0)
        continue;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((back.positionAt(mid) - section.position).dot(plane_normal) > 0.0 ? lo : hi) = mid;
      }
      const Eigen::Vector3d offset = back.positionAt(hi) - section.position;
      const double angle = std::atan2(offset.dot(e2), offset.dot(e1));
      int bin =
          static_cast<int>(std::floor((angle + kPi) / (2.0 * kPi) * kDirections)) % kDirections;
      best[static_cast<std::size_t>(bin)] =
          std::max(best[static_cast<std::size_t>(bin)], offset.norm());
    }
  }
  // The inside of the nominal bend is -y of the section frame: angle -pi/2.
  const int inside_bin =
      static_cast<int>(std::floor((-kPi / 2.0 + kPi) / (2.0 * kPi) * kDirections));
  *inside_direction_max = best[static_cast<std::size_t>(inside_bin)];
  return *std::min_element(best.begin(), best.end());
}

TEST(FunnelGrowth, NeverExceedsTheBruteForceCorrectableOffsetAndIsTight) {
  for (double r : {kStraight, 400.0, 200.0, 140.0}) {
    for (double sigma : {10.0, 30.0, 60.0}) {
      double inside = 0.0;
      const double worst = bruteForceWorstCorrectableOffset(r, sigma, &inside);
      const double d = growInSteps({}, r < kStraight ? 1.0 / r : 0.0, sigma, 0.25).radius;
      // Never above the slowest direction (0.5% for the discrete direction bins)...
      EXPECT_LE(d, worst * 1.005 + 1e-6) << "r " << r << " sigma " << sigma;
      // ...and not needlessly smaller: within 1% of it.
      EXPECT_GE(d, worst * 0.99 - 1e-6) << "r " << r << " sigma " << sigma;
      // The slowest direction is the inside of the bend, as derived.
      EXPECT_NEAR(inside, worst, worst * 0.01 + 1e-6) << "r " << r << " sigma " << sigma;
    }
  }
}

}  // namespace
}  // namespace bullseye
