#include "geometry/pose.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bullseye {

bool isRotation(const Eigen::Matrix3d& r, double tol) {
  if (!r.allFinite())
    return false;
  const double orthogonality =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality <= tol && std::abs(r.determinant() - 1.0) <= tol;
}

Pose Pose::fromMatrix(const Eigen::Matrix4d& m, double tol) {
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if (!isRotation(r, tol)) {
    std::ostringstream msg;
    msg << "pose rotation is not orthonormal with determinant 1 (tolerance " << tol << ")";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::RowVector4d bottom = m.row(3);
  if ((bottom - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tol) {
    throw std::invalid_argument("pose bottom row must be [0 0 0 1]");
  }
  if (!m.col(3).head<3>().allFinite())
    throw std::invalid_argument("pose position is not finite");
  return Pose(r, m.col(3).head<3>());
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation;
  m.col(3).head<3>() = position;
  return m;
}

Pose Pose::rotatedAboutHeading(double gamma) const {
  return Pose(rotation * Eigen::AngleAxisd(gamma, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
              position);
}

Pose Pose::headingReversed() const {
  return Pose(rotation * Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal(), position);
}

Pose Pose::orthonormalized() const {
  const Eigen::Quaterniond q(rotation);
  return Pose(q.normalized().toRotationMatrix(), position);
}

double rotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace bullseye
