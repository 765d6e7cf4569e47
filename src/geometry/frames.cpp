#include "geometry/frames.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace bullseye {

Eigen::Matrix3d rasLpsFlip() {
  return Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
}

Eigen::Vector3d rasFromLps(const Eigen::Vector3d& lps) {
  return {-lps.x(), -lps.y(), lps.z()};
}

Eigen::Vector3d lpsFromRas(const Eigen::Vector3d& ras) {
  return {-ras.x(), -ras.y(), ras.z()};
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d helper =
      std::abs(v.x()) < 0.9 * v.norm() ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(helper).normalized();
}

Eigen::Matrix3d frameWithHeading(const Eigen::Vector3d& heading) {
  const Eigen::Vector3d z = heading.normalized();
  const Eigen::Vector3d x = anyPerpendicular(z);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

}  // namespace bullseye
