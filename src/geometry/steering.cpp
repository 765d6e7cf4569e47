#include "geometry/steering.hpp"

#include <cmath>

#include "geometry/angles.hpp"

namespace bullseye {

bool canSteerTo(const Pose& tip, const Eigen::Vector3d& point, double min_radius) {
  // The same arithmetic as steerToPoint, without the two arctangents.
  const Eigen::Vector3d v = point - tip.position;
  const double along = v.dot(tip.heading());
  if (!(along > 0.0))
    return false;
  const double offset = (v - along * tip.heading()).norm();
  const double chord_sq = v.squaredNorm();
  if (offset <= 1e-12 * std::sqrt(chord_sq))
    return kStraight >= min_radius;
  return chord_sq / (2.0 * offset) >= min_radius;
}

SteeringArc steerToPoint(const Pose& tip, const Eigen::Vector3d& point) {
  SteeringArc arc;
  const Eigen::Vector3d v = point - tip.position;
  const double along = v.dot(tip.heading());
  const Eigen::Vector3d lateral = v - along * tip.heading();
  const double offset = lateral.norm();
  const double chord_sq = v.squaredNorm();
  arc.ahead = along > 0.0;
  if (chord_sq == 0.0)
    return arc;

  // Lateral offsets this small are numerically a straight line; bending there
  // would give a meaningless gamma and a radius beyond any needle's resolution.
  if (offset <= 1e-12 * std::sqrt(chord_sq)) {
    arc.length = along > 0.0 ? along : std::sqrt(chord_sq);
    arc.ahead = along > 0.0;
    arc.turn_angle = along > 0.0 ? 0.0 : kPi;
    if (along <= 0.0)
      arc.radius = 0.0;  // directly behind: no arc of any radius reaches it
    return arc;
  }

  const Eigen::Vector3d toward = lateral / offset;
  // The bend direction -y of the twisted frame must point along `toward`.
  const double ux = toward.dot(tip.rotation.col(0));
  const double uy = toward.dot(tip.rotation.col(1));
  arc.gamma = std::atan2(ux, -uy);
  if (arc.gamma < 0.0)
    arc.gamma += 2.0 * kPi;
  // A circle tangent to the heading at the tip through the point: the chord
  // subtends twice the angle between chord and tangent.
  arc.radius = chord_sq / (2.0 * offset);
  arc.turn_angle = 2.0 * std::atan2(offset, along);
  arc.length = arc.radius * arc.turn_angle;
  return arc;
}

}  // namespace bullseye
