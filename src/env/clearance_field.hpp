#pragma once

#include <limits>
#include <string>

#include <Eigen/Core>

namespace bullseye {

// Distance from a point to the obstacle set O, in mm. The obstacles are voxels;
// clearance is the distance to the nearest obstacle voxel centre (the paper's
// nearest-neighbour formulation). Points outside the field's domain are treated
// as inside an obstacle (clearance 0): what was not imaged is not safe.
//
// Implementations are immutable after construction and safe to query from many
// threads at once.
class ClearanceField {
 public:
  virtual ~ClearanceField() = default;
  virtual double clearance(const Eigen::Vector3d& ras) const = 0;
  // For a decision "is the clearance at least `needed`?": a value that is never above
  // the clearance and is exactly as good as clearance() whenever it is below
  // `needed`, so it decides the same way; above `needed` it may be a cheaper, looser
  // lower bound. Fields whose clearance() is cheap return it.
  virtual double clearanceAtLeast(const Eigen::Vector3d& ras, double needed) const {
    (void)needed;
    return clearance(ras);
  }
  // For the opposite decision, "is the point surely nearer an obstacle than `needed`?"
  // (what no certified start can be: the start region ceiling): a value never below
  // the distance to the obstacles this field models, so a value below `needed` proves
  // the point that near; +infinity where the field cannot say, and it may be wherever
  // the distance is not below `needed`. The default knows no obstacle point.
  virtual double clearanceAtMost(const Eigen::Vector3d& ras, double needed) const {
    (void)ras;
    (void)needed;
    return std::numeric_limits<double>::infinity();
  }
  // Finest grid spacing of the underlying obstacle voxels, mm: the resolution
  // collision checks and funnel steps are derived from.
  virtual double resolution() const = 0;
  virtual std::string name() const = 0;
};

}  // namespace bullseye
