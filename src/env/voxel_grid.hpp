#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "large_buffer.hpp"

namespace bullseye {

// The sampling grid of a 3D image in RAS millimetres: voxel (i, j, k) has its
// centre at origin + direction * diag(spacing) * (i, j, k). ITK's LPS geometry is
// converted to this at ingest (pipeline/), nowhere else.
struct GridGeometry {
  Eigen::Vector3i size = Eigen::Vector3i::Zero();           // voxels along i, j, k
  Eigen::Vector3d spacing = Eigen::Vector3d::Ones();        // mm, all > 0
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();         // RAS mm of voxel (0, 0, 0)
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();  // columns: RAS axis of i, j, k

  std::size_t voxelCount() const {
    return static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()) *
           static_cast<std::size_t>(size.z());
  }
  std::size_t linearIndex(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(size.x()) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(size.y()) * static_cast<std::size_t>(k));
  }
  bool inBounds(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < size.x() && j < size.y() && k < size.z();
  }

  // Continuous index <-> RAS position of voxel centres.
  Eigen::Vector3d rasFromIndex(const Eigen::Vector3d& ijk) const {
    return origin + direction * spacing.cwiseProduct(ijk);
  }
  Eigen::Vector3d indexFromRas(const Eigen::Vector3d& ras) const {
    return (direction.transpose() * (ras - origin)).cwiseQuotient(spacing);
  }

  // Same size, and spacing, origin and direction equal within tol (mm, and unitless
  // for the direction cosines).
  bool matches(const GridGeometry& other, double tol = 1e-3) const;
  // "512x390x430 voxels, spacing 0.54x0.54x0.70 mm, origin (..) RAS, direction [..]"
  std::string describe() const;
  // Throws std::invalid_argument on a non-positive size or spacing or a direction
  // that is not orthonormal.
  void validate() const;
};

// A scalar image on a grid; data in i-fastest order (linearIndex).
template <typename T>
struct Volume {
  GridGeometry grid;
  std::vector<T> data;

  Volume() = default;
  explicit Volume(const GridGeometry& g, T fill = T{})
      : grid(g), data(largeVector<T>(g.voxelCount(), fill)) {}

  T& at(int i, int j, int k) { return data[grid.linearIndex(i, j, k)]; }
  const T& at(int i, int j, int k) const { return data[grid.linearIndex(i, j, k)]; }
};

using LabelVolume = Volume<std::uint8_t>;  // 0 = background, non-zero = label
using ScalarVolume = Volume<float>;        // CT in Hounsfield units, distances in mm

}  // namespace bullseye
