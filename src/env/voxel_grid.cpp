#include "env/voxel_grid.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace bullseye {

bool GridGeometry::matches(const GridGeometry& other, double tol) const {
  return size == other.size && (spacing - other.spacing).cwiseAbs().maxCoeff() <= tol &&
         (origin - other.origin).cwiseAbs().maxCoeff() <= tol &&
         (direction - other.direction).cwiseAbs().maxCoeff() <= tol;
}

std::string GridGeometry::describe() const {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << size.x() << "x" << size.y() << "x" << size.z()
    << " voxels, spacing " << spacing.x() << "x" << spacing.y() << "x" << spacing.z()
    << " mm, origin (" << origin.x() << ", " << origin.y() << ", " << origin.z()
    << ") RAS mm, direction [";
  for (int r = 0; r < 3; ++r) {
    s << (r ? "; " : "") << direction(r, 0) << " " << direction(r, 1) << " " << direction(r, 2);
  }
  s << "]";
  return s.str();
}

void GridGeometry::validate() const {
  if ((size.array() <= 0).any())
    throw std::invalid_argument("grid size must be positive: " + describe());
  if (!spacing.allFinite() || (spacing.array() <= 0.0).any()) {
    throw std::invalid_argument("grid spacing must be positive: " + describe());
  }
  if (!origin.allFinite())
    throw std::invalid_argument("grid origin is not finite");
  const double err =
      (direction.transpose() * direction - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!direction.allFinite() || err > 1e-4) {
    throw std::invalid_argument("grid direction is not orthonormal: " + describe());
  }
}

}  // namespace bullseye
