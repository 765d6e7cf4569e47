#include "geometry/arc.hpp"

#include <cmath>

namespace bullseye {

namespace {
// Position and rotation of the tip relative to the bending frame after arc length s.
// The heading turns about the frame's x axis from +z toward -y.
void localMotion(double curvature, double s, Eigen::Vector3d& offset, Eigen::Matrix3d& turn) {
  if (curvature == 0.0) {
    offset = Eigen::Vector3d(0.0, 0.0, s);
    turn.setIdentity();
    return;
  }
  const double angle = curvature * s;
  const double c = std::cos(angle);
  const double sn = std::sin(angle);
  offset = Eigen::Vector3d(0.0, -(1.0 - c) / curvature, sn / curvature);
  turn << 1.0, 0.0, 0.0, 0.0, c, -sn, 0.0, sn, c;
}
}  // namespace

Pose Arc::poseAt(double s) const {
  const Pose frame = bendingFrame();
  Eigen::Vector3d offset;
  Eigen::Matrix3d turn;
  localMotion(curvature(), s, offset, turn);
  return Pose(frame.rotation * turn, frame.position + frame.rotation * offset);
}

Eigen::Vector3d Arc::positionAt(double s) const {
  return poseAt(s).position;
}

Eigen::Vector3d Arc::tangentAt(double s) const {
  return poseAt(s).heading();
}

Eigen::Vector3d Arc::circleCentre() const {
  if (isStraight())
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Pose frame = bendingFrame();
  return frame.position + radius * frame.bendDirection();
}

Arc Arc::reversed() const {
  // Turning the end frame around keeps the bend direction, so the reversed needle
  // follows the same circle; undoing gamma in the stored pose lets a second
  // reversal restore the original pose and gamma exactly.
  Arc back;
  back.start = end().headingReversed().rotatedAboutHeading(-gamma);
  back.radius = radius;
  back.length = length;
  back.gamma = gamma;
  return back;
}

}  // namespace bullseye
