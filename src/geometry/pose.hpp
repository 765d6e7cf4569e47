#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bullseye {

// A needle tip configuration q = [R p; 0 1] in RAS millimetres. The needle
// advances along +z of R (its third column) and its bevel bends it toward -y.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();

  Pose() = default;
  Pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) : rotation(r), position(p) {}

  // Throws std::invalid_argument when the upper-left block is not a rotation
  // (within tol) or the bottom row is not [0 0 0 1].
  static Pose fromMatrix(const Eigen::Matrix4d& m, double tol = 1e-6);
  Eigen::Matrix4d matrix() const;

  Eigen::Vector3d heading() const { return rotation.col(2); }
  // The direction the needle curves toward: -y of R.
  Eigen::Vector3d bendDirection() const { return -rotation.col(1); }

  // The same tip rotated about its own heading by gamma (right-handed).
  Pose rotatedAboutHeading(double gamma) const;

  // The tip turned around: heading reversed, bend direction kept. A needle that
  // follows an arc forward and one that follows it backward from the end with
  // this pose trace the same circle (a half turn about the tip's y axis).
  Pose headingReversed() const;

  // Re-orthonormalises the rotation; long compositions of arcs drift otherwise.
  Pose orthonormalized() const;
};

// The angle between two rotations, radians, and the distance between positions.
double rotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);
bool isRotation(const Eigen::Matrix3d& r, double tol = 1e-6);

}  // namespace bullseye
