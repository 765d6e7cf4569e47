#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "env/clearance_field.hpp"
#include "env/grid_index_map.hpp"
#include "env/voxel_grid.hpp"

namespace bullseye {

// Test oracle: the exact distance from a point to the nearest obstacle voxel centre,
// by a loop over every obstacle voxel (O(n) per query). Points beyond the outermost
// voxel centres get 0, as in every clearance field; with no obstacle voxel at all
// the clearance is +infinity. Slow by design: use it to check accelerated queries.
// Immutable; safe to query from many threads at once.
class BruteForceClearance : public ClearanceField {
 public:
  // Throws std::invalid_argument for an invalid mask.
  explicit BruteForceClearance(const LabelVolume& obstacles);

  double clearance(const Eigen::Vector3d& ras) const override;
  // The exact distance to the nearest obstacle centre.
  double clearanceAtMost(const Eigen::Vector3d& ras, double needed) const override {
    (void)needed;
    return distanceToNearestObstacle(ras);
  }
  double resolution() const override { return resolution_; }
  std::string name() const override { return "brute-force"; }

  // The distance to the nearest obstacle centre, ignoring the grid's domain.
  double distanceToNearestObstacle(const Eigen::Vector3d& ras) const;
  const std::vector<Eigen::Vector3d>& obstacleCentres() const { return centres_; }

 private:
  std::vector<Eigen::Vector3d> centres_;  // RAS mm
  GridIndexMap index_map_;
  double resolution_ = 0.0;
};

}  // namespace bullseye
