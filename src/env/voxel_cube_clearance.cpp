#include "env/voxel_cube_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bullseye {

VoxelCubeClearance::VoxelCubeClearance(std::shared_ptr<const ClearanceField> centres,
                                       const Eigen::Vector3d& spacing)
    : centres_(std::move(centres)) {
  if (!centres_)
    throw std::invalid_argument("voxel cell clearance: no centre clearance to wrap");
  if (!(spacing.minCoeff() > 0.0) || !spacing.allFinite())
    throw std::invalid_argument("voxel cell clearance: the voxel spacing must be positive");
  half_diagonal_ = 0.5 * spacing.norm();
  half_smallest_ = 0.5 * spacing.minCoeff();
}

double VoxelCubeClearance::clearance(const Eigen::Vector3d& ras) const {
  return std::max(0.0, centres_->clearance(ras) - half_diagonal_);
}

double VoxelCubeClearance::clearanceAtLeast(const Eigen::Vector3d& ras, double needed) const {
  return std::max(0.0, centres_->clearanceAtLeast(ras, needed + half_diagonal_) - half_diagonal_);
}

double VoxelCubeClearance::clearanceAtMost(const Eigen::Vector3d& ras, double needed) const {
  const double centre = centres_->clearanceAtMost(ras, needed + half_smallest_);
  return std::isinf(centre) ? centre : std::max(0.0, centre - half_smallest_);
}

std::string toString(VoxelModel model) {
  return model == VoxelModel::Cube ? "cube" : "centre";
}

}  // namespace bullseye
