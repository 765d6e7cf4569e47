#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "env/clearance_field.hpp"
#include "env/grid_index_map.hpp"
#include "env/voxel_grid.hpp"

namespace bullseye {

// The paper's clearance: a nanoflann k-d tree over the RAS centres of the obstacle
// *boundary* voxels (obstacle voxels with a free 6-neighbour or on the grid border).
// clearance(p) is the distance to the nearest of them, 0 when p's nearest voxel is
// an obstacle voxel or p lies beyond the outermost voxel centres, +infinity when the
// mask has no obstacle voxel.
//
// Wherever p's nearest voxel is free this equals the distance to the nearest
// obstacle voxel centre of any kind: from an interior obstacle centre, one voxel step
// toward p (along an axis where p is more than half a voxel away) reaches another
// obstacle centre that is closer, so the nearest one is always on the boundary.
//
// Available only when nanoflann was found at configure time
// (BULLSEYE_HAVE_NANOFLANN). Owns its points and a bit-packed copy of the mask;
// immutable and safe to query from many threads at once.
class KdTreeClearance : public ClearanceField {
 public:
  // Throws std::invalid_argument for an invalid mask.
  explicit KdTreeClearance(const LabelVolume& obstacles);
  ~KdTreeClearance() override;
  KdTreeClearance(const KdTreeClearance&) = delete;
  KdTreeClearance& operator=(const KdTreeClearance&) = delete;

  double clearance(const Eigen::Vector3d& ras) const override;
  double resolution() const override { return resolution_; }
  std::string name() const override { return "kd-tree"; }

  std::size_t boundaryVoxelCount() const;

 private:
  struct Index;
  bool isObstacle(const Eigen::Vector3i& voxel) const;

  GridGeometry grid_;
  GridIndexMap index_map_;
  double resolution_ = 0.0;
  std::vector<std::uint64_t> obstacle_bits_;  // one bit per voxel, linearIndex order
  std::unique_ptr<Index> index_;
};

}  // namespace bullseye
