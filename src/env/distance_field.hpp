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

// Clearance from a distance volume (typically the output of
// euclideanDistanceTransform), as a certified lower bound of the exact distance to
// the nearest obstacle voxel centre: every certified decision (plan collision,
// funnel disc, surface clearance) reads it, so it must never overstate.
//
// Trilinear interpolation I(x) of the exact voxel-centre distances f is exact at the
// centres but, between them, lies above f near an obstacle (the distance to one
// centre is a convex cone). Two proven bounds on I(x) - f(x), with t_a the
// fractional cell position, h_a the spacing, S = sum_a t_a (1 - t_a) h_a^2 and
// B_j the distance from x to cell corner j (docs/funnel.md section 6):
// - Lipschitz (f is 1-Lipschitz, Jensen): I - f <= sqrt(S);
// - curvature (the nearest obstacle's cone has Hessian <= 1/distance):
//   I - f <= S / (2 (A - max_j B_j)) with A = I - sqrt(S) a lower bound of f, when
//   A > max_j B_j.
// clearance() returns I minus the smaller bound. Where that bound is loose
// (above kExactRefinementErrorMm) and the clearance is small (below
// kExactRefinementWithinMm, where decisions are made), it instead scans the obstacle
// voxels within the upper bound min_j (f(c_j) + B_j) and returns the exact
// distance. So the result is never above the exact nearest-centre distance, and is
// within kExactRefinementErrorMm of it below kExactRefinementWithinMm (the
// curvature bound, about sum(h^2) / (8 f), beyond: <= 0.06 mm past 3 mm on Med-RAD
// voxels). tests/env/test_distance_field.cpp asserts both against brute force.
// Points beyond the outermost voxel centres get 0, and so do points whose nearest
// voxel is an obstacle voxel (the voxel is solid; the k-d tree clearance that
// `bullseye verify` checks against has the same rule).
//
// Immutable; clearance() allocates nothing and is safe from many threads at once.
class DistanceFieldClearance : public ClearanceField {
 public:
  // Throws std::invalid_argument for an invalid volume, a negative or NaN distance
  // (naming the first such voxel) or a negative thread count. Infinite distances (an
  // obstacle-free mask) are stored as kUnboundedMm so that interpolation stays
  // finite. The values are checked on `threads` threads (0 = all cores).
  explicit DistanceFieldClearance(ScalarVolume distances, int threads = 0);

  static constexpr double kUnboundedMm = 1e30;
  static constexpr double kExactRefinementErrorMm = 0.02;
  static constexpr double kExactRefinementWithinMm = 3.0;

  double clearance(const Eigen::Vector3d& ras) const override;
  // The bound alone when it already reaches `needed`; the refined value otherwise.
  double clearanceAtLeast(const Eigen::Vector3d& ras, double needed) const override;
  // The exact distance to the nearest obstacle voxel centre when it is within
  // `needed` (a centre is an obstacle point whatever the voxel model), else +infinity.
  double clearanceAtMost(const Eigen::Vector3d& ras, double needed) const override;
  double resolution() const override { return resolution_; }
  // The trilinear interpolant I(x) alone, without the error bound (it may overstate
  // the clearance by up to about 0.16 mm on Med-RAD voxels): for tests and display.
  double interpolated(const Eigen::Vector3d& ras) const;
  // The exact distance from x to the nearest obstacle voxel centre within
  // `search_mm` (+infinity if none there), by scanning the voxels.
  double exactWithin(const Eigen::Vector3d& ras, double search_mm) const;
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
  Eigen::Vector3d spacing_ = Eigen::Vector3d::Ones();

  // I(x) minus the proven bound on its error. 0 outside the domain.
  struct Bound {
    double certified = 0.0;
    double error_bound = 0.0;
    bool inside = false;
  };
  Bound bound(const Eigen::Vector3d& ras) const;
  double refine(const Eigen::Vector3d& ras, const Bound& b) const;
};

// The distance-field clearance of an obstacle mask (euclideanDistanceTransform,
// then DistanceFieldClearance).
std::unique_ptr<ClearanceField> makeDistanceFieldClearance(const LabelVolume& obstacles,
                                                           int threads = 0);

}  // namespace bullseye
