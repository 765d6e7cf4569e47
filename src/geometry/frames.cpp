#include "geometry/frames.hpp"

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

}  // namespace bullseye
