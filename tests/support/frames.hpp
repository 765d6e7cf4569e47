#pragma once

#include <cmath>
#include <utility>

#include "geometry/pose.hpp"

namespace bullseye::testing {

// Two unit vectors completing t to an orthonormal frame.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> across(const Eigen::Vector3d& t) {
  const Eigen::Vector3d helper =
      std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = t.cross(helper).normalized();
  return {e1, t.cross(e1)};
}

// A pose at `position` whose heading (z axis) is `heading` (a unit vector).
inline Pose poseWithHeading(const Eigen::Vector3d& position, const Eigen::Vector3d& heading) {
  const auto [e1, e2] = across(heading);
  Eigen::Matrix3d rotation;
  rotation << e1, e2, heading;
  return Pose(rotation, position);
}

// A unit vector at `angle` from unit `axis`, turned by `around` about it.
inline Eigen::Vector3d tiltedFrom(const Eigen::Vector3d& axis, double angle, double around) {
  const auto [e1, e2] = across(axis);
  return (std::cos(angle) * axis +
          std::sin(angle) * (std::cos(around) * e1 + std::sin(around) * e2))
      .normalized();
}

}  // namespace bullseye::testing
