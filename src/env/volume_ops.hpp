#pragma once

#include <optional>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"

namespace bullseye {

// Small operations on voxel volumes. Instantiated for LabelVolume and ScalarVolume.

// Throws std::invalid_argument when the grid is invalid (GridGeometry::validate) or
// the data does not hold exactly one value per voxel. `what` names the volume in the
// message ("obstacle mask", ...).
template <typename T>
void validateVolume(const Volume<T>& volume, const std::string& what);

// The sub-volume of index box [lo, hi) (inclusive lo, exclusive hi), clamped to the
// grid. The cropped grid's origin moves to voxel lo, so every kept voxel has the
// same RAS centre as before. Throws std::invalid_argument when the clamped box is
// empty or the volume is invalid.
template <typename T>
Volume<T> cropVolume(const Volume<T>& volume, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi);

// The tightest index box [lo, hi) holding every non-zero voxel; empty when there is
// none. Throws std::invalid_argument for an invalid volume.
template <typename T>
std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> nonZeroBounds(const Volume<T>& volume);

// The same for the voxels with any of `bits` set.
std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> labelBounds(const LabelVolume& volume,
                                                                       std::uint8_t bits);

extern template void validateVolume(const LabelVolume&, const std::string&);
extern template void validateVolume(const ScalarVolume&, const std::string&);
extern template LabelVolume cropVolume(const LabelVolume&, const Eigen::Vector3i&,
                                       const Eigen::Vector3i&);
extern template ScalarVolume cropVolume(const ScalarVolume&, const Eigen::Vector3i&,
                                        const Eigen::Vector3i&);
extern template std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> nonZeroBounds(
    const LabelVolume&);
extern template std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> nonZeroBounds(
    const ScalarVolume&);

}  // namespace bullseye
