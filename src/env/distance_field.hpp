#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "env/clearance_field.hpp"
#include "env/grid_index_map.hpp"
#include "env/voxel_grid.hpp"

namespace bullseye {

// Exact Euclidean distance transform of an obstacle mask, in mm: every voxel gets
// the distance from its centre to the nearest non-zero voxel centre (0 on obstacle
// voxels). Separable lower-envelope algorithm (Felzenszwalb & Huttenlocher; Saito &
// Toriwaki): one 1-D pass per index axis over squared distances, each with that
// axis' spacing. Only the spacing matters: the direction matrix is orthonormal and
// does not change distances. Squared distances are kept in float between passes,
// so the result is exact up to float rounding (relative error below 1e-6).
//
// A mask with no obstacle voxel gives +infinity everywhere.
//
// The passes run on `threads` std::threads (0 = hardware concurrency), each line of
// a pass on one thread; the result is bit-identical for every thread count.
// Throws std::invalid_argument for an invalid mask or a negative thread count.
ScalarVolume euclideanDistanceTransform(const LabelVolume& obstacles, int threads = 0);

// Clearance by trilinear interpolation of a distance volume (typically the output
// of euclideanDistanceTransform). Points beyond the outermost voxel centres get 0.
//
// Accuracy: exact at voxel centres; between them the interpolant is not the true
// distance to the nearest obstacle centre. Near an obstacle it overestimates (the
// distance to one centre is a convex cone), by about sum(spacing^2) / (8 r) at
// clearance r: measured on 0.55 x 0.62 x 0.70 mm voxels, <= 0.16 mm anywhere,
// <= 0.11 mm beyond 1 mm, <= 0.06 mm beyond 2 mm. Where the nearest obstacle
// switches (medial axis) it underestimates, by less than half a voxel diagonal.
// A collision test at the needle radius (0.5 mm) should therefore carry a safety
// margin of about 0.15 mm to be as strict as the exact nearest-centre rule
// (tests/env/test_distance_field.cpp asserts these bounds).
//
// Immutable; clearance() allocates nothing and is safe from many threads at once.
class DistanceFieldClearance : public ClearanceField {
 public:
  // Throws std::invalid_argument for an invalid volume or a negative or NaN
  // distance. Infinite distances (an obstacle-free mask) are stored as
  // kUnboundedMm so that interpolation stays finite.
  explicit DistanceFieldClearance(ScalarVolume distances);

  static constexpr double kUnboundedMm = 1e30;

  double clearance(const Eigen::Vector3d& ras) const override;
  double resolution() const override { return resolution_; }
  std::string name() const override { return "distance-field"; }

  const ScalarVolume& distances() const { return distances_; }

 private:
  ScalarVolume distances_;
  GridIndexMap index_map_;
  double resolution_ = 0.0;
  // Per axis: the highest base index of an interpolation cell and the step to the
  // next voxel in the data (0 along an axis one voxel thick).
  Eigen::Vector3i last_cell_ = Eigen::Vector3i::Zero();
  std::size_t step_[3] = {0, 0, 0};
};

// The distance-field clearance of an obstacle mask (euclideanDistanceTransform,
// then DistanceFieldClearance).
std::unique_ptr<ClearanceField> makeDistanceFieldClearance(const LabelVolume& obstacles,
                                                           int threads = 0);

}  // namespace bullseye
