#pragma once

#include "geometry/arc.hpp"

namespace bullseye {

// The unique constant-curvature arc that leaves a tip tangent to its heading and
// passes through a point: the steering primitive of the needle RRT.
struct SteeringArc {
  double gamma = 0.0;         // twist that puts the point in the -y half of the y-z plane
  double radius = kStraight;  // kStraight when the point lies on the heading line
  double length = 0.0;        // arc length from the tip to the point
  double turn_angle = 0.0;    // heading change along the arc, radians
  bool ahead = false;         // the point lies in front of the tip (positive along the heading)

  // Reachable by a needle of the given minimum radius: ahead of the tip and not
  // bending tighter than r_min.
  bool feasible(double min_radius) const { return ahead && radius >= min_radius; }

  Arc fromPose(const Pose& tip) const { return Arc{tip, radius, length, gamma}; }
};

// Degenerate when the point coincides with the tip: a zero-length straight arc.
SteeringArc steerToPoint(const Pose& tip, const Eigen::Vector3d& point);

// steerToPoint(tip, point).feasible(min_radius), cheaper: the planner asks it of
// every node it examines and builds the arc only for those that pass.
bool canSteerTo(const Pose& tip, const Eigen::Vector3d& point, double min_radius);

}  // namespace bullseye
