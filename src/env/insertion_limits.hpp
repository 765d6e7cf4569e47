#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "geometry/angles.hpp"

namespace bullseye {

// How steeply the needle may enter the airway wall, and where the aiming device can
// point it: set from the plan options (planner.max_insertion_angle_deg,
// planner.aiming_max_angle_deg and planner.aiming_reference), read by planning,
// scoring and checking alike.
struct InsertionLimits {
  // Any heading entering the wall, the certified one or one a heading error perturbs
  // (paper IV-C: 90 degrees, any heading into the wall), in degrees from the normal.
  double max_insertion_angle_deg = 90.0;
  // The aiming device sets headings within this cone about its axis: the certified
  // heading must lie in it (docs/funnel.md section 8).
  double aiming_max_angle_deg = 90.0;
  // The axis of the aiming cone. Null: each wall triangle's normal (aiming_reference
  // wall_normal). Otherwise, per wall triangle of the insertion surface, the direction
  // the bronchoscope arrives in there (aiming_reference scope_axis, env/wall_routes.hpp):
  // the device sits at the scope's tip. A zero axis (no route to the triangle) admits
  // no heading.
  std::shared_ptr<const std::vector<Eigen::Vector3d>> scope_axes;

  bool aboutScope() const { return scope_axes != nullptr; }
  // The cone about the normal the certified (nominal) heading must lie in: about the
  // normal the aiming cone counts too, about the scope only the insertion angle.
  double normalConeDeg() const {
    return aboutScope() ? max_insertion_angle_deg
                        : std::min(max_insertion_angle_deg, aiming_max_angle_deg);
  }
  // The aiming cone's axis at a wall triangle with normal `normal`.
  Eigen::Vector3d aimingAxis(int triangle, const Eigen::Vector3d& normal) const {
    if (!aboutScope())
      return normal;
    const auto t = static_cast<std::size_t>(triangle);
    return triangle >= 0 && t < scope_axes->size() ? (*scope_axes)[t] : Eigen::Vector3d::Zero();
  }
  // Whether the device can enter the wall at `triangle` (normal `normal`, out of the
  // lumen) with the certified heading `heading` (unit, into the wall): within the
  // normal cone of the normal and within the aiming cone of its axis.
  bool admitsNominal(const Eigen::Vector3d& heading, int triangle,
                     const Eigen::Vector3d& normal) const {
    if (heading.dot(normal) < std::cos(degreesToRadians(normalConeDeg())) - 1e-12)
      return false;
    if (!aboutScope())
      return true;
    const Eigen::Vector3d axis = aimingAxis(triangle, normal);
    return axis.squaredNorm() > 0.0 &&
           heading.dot(axis) >= std::cos(degreesToRadians(aiming_max_angle_deg)) - 1e-12;
  }

  // Both at the nominal cone: for a needle that enters with the certified heading itself.
  InsertionLimits nominalOnly() const {
    if (aboutScope())
      return *this;
    return {normalConeDeg(), normalConeDeg(), nullptr};
  }
  // For headings a heading error perturbs: each within max_insertion_angle_deg, about
  // a certified heading in the nominal cone.
  InsertionLimits perturbed() const {
    if (aboutScope())
      return *this;
    return {max_insertion_angle_deg, normalConeDeg(), nullptr};
  }
};

}  // namespace bullseye
