#pragma once

#include <limits>

#include "geometry/pose.hpp"

namespace bullseye {

constexpr double kStraight = std::numeric_limits<double>::infinity();

// One plan section rho = {q, r, l, gamma}: rotate q about its own heading by gamma,
// then follow a circular arc of radius r (kStraight for a line) and length l in the
// rotated frame's y-z plane, bending toward its -y. All poses are closed form.
struct Arc {
  Pose start;  // q, before the gamma rotation
  double radius = kStraight;
  double length = 0.0;
  double gamma = 0.0;

  bool isStraight() const { return !(radius < kStraight); }
  double curvature() const { return isStraight() ? 0.0 : 1.0 / radius; }

  // q rotated by gamma: the frame the arc bends in, at s = 0.
  Pose bendingFrame() const { return start.rotatedAboutHeading(gamma); }

  // The tip pose after advancing s along the arc (s may leave [0, length]: the
  // circle continues). The rotation is the bending frame transported along the arc.
  Pose poseAt(double s) const;
  Eigen::Vector3d positionAt(double s) const;
  Eigen::Vector3d tangentAt(double s) const;
  Pose end() const { return poseAt(length); }

  // Centre of the bending circle; undefined (NaN) for straight sections.
  Eigen::Vector3d circleCentre() const;

  // The same points traversed from the end back to the start, with the heading
  // reversed: reversed().reversed() reproduces this arc exactly.
  Arc reversed() const;
};

}  // namespace bullseye
