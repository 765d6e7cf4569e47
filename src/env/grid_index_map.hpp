#pragma once

#include <cmath>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"

namespace bullseye {

// The RAS -> continuous voxel index affine of a grid, precomputed so that the hot
// path of every clearance query is one 3x3 product and an add (GridGeometry's
// indexFromRas divides by the spacing on every call).
//
// The domain of a voxel field is the box spanned by its outermost voxel centres:
// beyond it nothing can be interpolated, and the clearance fields treat such points
// as inside an obstacle (ClearanceField's fail-safe rule).
class GridIndexMap {
 public:
  GridIndexMap() = default;
  explicit GridIndexMap(const GridGeometry& grid)
      : index_from_ras_(grid.spacing.cwiseInverse().asDiagonal() * grid.direction.transpose()),
        index_of_ras_origin_(-(index_from_ras_ * grid.origin)),
        last_index_(grid.size.cast<double>() - Eigen::Vector3d::Ones()) {}

  Eigen::Vector3d indexFromRas(const Eigen::Vector3d& ras) const {
    return index_from_ras_ * ras + index_of_ras_origin_;
  }

  // Whether a continuous index lies within the outermost voxel centres. The small
  // tolerance keeps points that are on the boundary up to rounding inside (a grid
  // one voxel thick has a flat domain). NaN is outside.
  bool withinCentres(const Eigen::Vector3d& ijk) const {
    constexpr double kTolerance = 1e-9;
    for (int a = 0; a < 3; ++a) {
      if (!(ijk[a] >= -kTolerance && ijk[a] <= last_index_[a] + kTolerance))
        return false;
    }
    return true;
  }

  // The voxel whose centre is nearest to a continuous index inside the domain.
  static Eigen::Vector3i nearestVoxel(const Eigen::Vector3d& ijk) {
    return Eigen::Vector3i(static_cast<int>(std::floor(ijk.x() + 0.5)),
                           static_cast<int>(std::floor(ijk.y() + 0.5)),
                           static_cast<int>(std::floor(ijk.z() + 0.5)));
  }

  const Eigen::Vector3d& lastIndex() const { return last_index_; }

 private:
  Eigen::Matrix3d index_from_ras_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d index_of_ras_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_index_ = Eigen::Vector3d::Zero();
};

}  // namespace bullseye
