#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "env/clearance_field.hpp"

namespace bullseye {

// What space an obstacle voxel takes: its whole cell (the default: a needle must not
// slip between two diagonal voxels of one segmented vessel), or only its centre
// (the paper's nearest-neighbour formulation).
enum class VoxelModel { Cube, Centre };

// The clearance to obstacle voxels taken as their cells, from a clearance to their
// centres. Every point of a cell lies within its half diagonal h of the centre, so the
// distance to the nearest cell is at least d_centre - h: this field never says more
// than the truth. Each cell holds the ball of its half smallest spacing e about the
// centre, so the true distance is at most d_centre - e: the field is below it by at
// most h - e (0.37 voxel for cubic voxels, 0.26 mm for 0.688 x 0.688 x 0.7 mm; more
// on coarse slices, where the cells are long). Clamped at 0 inside a cell's reach.
// Immutable; as thread-safe as the field it wraps.
class VoxelCubeClearance final : public ClearanceField {
 public:
  // Throws std::invalid_argument for a null field or a spacing that is not positive.
  VoxelCubeClearance(std::shared_ptr<const ClearanceField> centres, const Eigen::Vector3d& spacing);

  double clearance(const Eigen::Vector3d& ras) const override;
  double clearanceAtLeast(const Eigen::Vector3d& ras, double needed) const override;
  // The cell's ball of radius e about each centre: the centres' upper bound less e.
  double clearanceAtMost(const Eigen::Vector3d& ras, double needed) const override;
  double resolution() const override { return centres_->resolution(); }
  std::string name() const override { return centres_->name() + " (voxel cells)"; }

  // The clearance to the voxel centres this field is derived from.
  const ClearanceField& centres() const { return *centres_; }
  double halfDiagonal() const { return half_diagonal_; }
  // h - e: how far below the exact distance to the cells this field may be.
  double maxUnderestimate() const { return half_diagonal_ - half_smallest_; }

 private:
  std::shared_ptr<const ClearanceField> centres_;
  double half_diagonal_ = 0.0;
  double half_smallest_ = 0.0;
};

std::string toString(VoxelModel model);

}  // namespace bullseye
