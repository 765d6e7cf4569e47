#pragma once

#include <cmath>
#include <memory>

#include "env/clearance_field.hpp"
#include "env/insertion_surface.hpp"
#include "geometry/needle_parameters.hpp"

namespace bullseye {

// The clearance at which a centreline sample certifies a needle `radius_mm` thick
// clear for `reach_mm` along an arc of radius >= min_radius_mm either side of it
// (Environment::coveredRadius says why). Anything that checks a path at samples
// `step` apart needs this with reach step / 2, not the bare radius.
inline double clearanceCoveringReach(double radius_mm, double reach_mm, double min_radius_mm) {
  return std::sqrt(radius_mm * radius_mm + reach_mm * reach_mm) +
         reach_mm * reach_mm / (2.0 * min_radius_mm);
}

// What a planning problem is, independent of how it is solved: the obstacles (as a
// clearance field), the insertion surface and the needle. Immutable and shared
// between planners and threads.
struct Environment {
  std::shared_ptr<const ClearanceField> clearance;
  std::shared_ptr<const InsertionSurface> surface;
  NeedleParameters needle;
  double safety_margin_mm = 0.0;  // added to the needle radius for every collision test

  // A needle centreline point collides when its clearance is below this.
  double collisionDistance() const { return needle.radius_mm() + safety_margin_mm; }

  // Collision checks and funnel steps never step further than half a voxel.
  double checkStep() const { return 0.5 * clearance->resolution(); }

  // Obstacles are points (voxel centres) checked only at sample points `step` apart
  // along an arc of radius >= r_min, so a sampled check must cover the stretch
  // between samples: a point of the arc within `reach` mm (along it) of a sample
  // lies within sqrt(offset^2 + reach^2) + sagitta of that sample, the sagitta
  // reach^2 / (2 r_min) bounding how far the arc leaves its tangent. The radius
  // around the arc that a sample of clearance c certifies obstacle-free is therefore
  // sqrt((c - sagitta)^2 - reach^2) (0 when negative).
  double coveredRadius(double clearance_mm, double reach_mm) const {
    const double sagitta = reach_mm * reach_mm / (2.0 * needle.min_radius_mm);
    const double c = clearance_mm - sagitta;
    const double covered2 = c * c - reach_mm * reach_mm;
    return c > 0.0 && covered2 > 0.0 ? std::sqrt(covered2) : 0.0;
  }
  // The clearance at which coveredRadius(clearance, reach) reaches `radius`.
  double clearanceCovering(double radius_mm, double reach_mm) const {
    return clearanceCoveringReach(radius_mm, reach_mm, needle.min_radius_mm);
  }
  // Plan check points are checkStep() apart: each covers half a step either side.
  bool isFree(const Eigen::Vector3d& p) const {
    const double needed = clearanceCovering(collisionDistance(), 0.5 * checkStep());
    return clearance->clearanceAtLeast(p, needed) >= needed;
  }
};

}  // namespace bullseye
