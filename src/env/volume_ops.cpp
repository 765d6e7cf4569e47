#include "env/volume_ops.hpp"

#include <algorithm>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace bullseye {

namespace {
std::string describeBox(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  std::ostringstream s;
  s << "[" << lo.x() << ", " << lo.y() << ", " << lo.z() << ") .. (" << hi.x() << ", " << hi.y()
    << ", " << hi.z() << ")";
  return s.str();
}
}  // namespace

template <typename T>
void validateVolume(const Volume<T>& volume, const std::string& what) {
  volume.grid.validate();
  if (volume.data.size() != volume.grid.voxelCount()) {
    throw std::invalid_argument(what + " holds " + std::to_string(volume.data.size()) +
                                " values for " + std::to_string(volume.grid.voxelCount()) +
                                " voxels (" + volume.grid.describe() + ")");
  }
}

template <typename T>
Volume<T> cropVolume(const Volume<T>& volume, const Eigen::Vector3i& lo,
                     const Eigen::Vector3i& hi) {
  validateVolume(volume, "volume to crop");
  const Eigen::Vector3i first = lo.cwiseMax(0);
  const Eigen::Vector3i end = hi.cwiseMin(volume.grid.size);
  if ((end.array() <= first.array()).any()) {
    throw std::invalid_argument("crop box " + describeBox(lo, hi) + " is empty within grid " +
                                volume.grid.describe());
  }
  GridGeometry grid = volume.grid;
  grid.size = end - first;
  grid.origin = volume.grid.rasFromIndex(first.cast<double>());
  Volume<T> cropped(grid);
  const auto row = static_cast<std::size_t>(grid.size.x());
  for (int k = 0; k < grid.size.z(); ++k) {
    for (int j = 0; j < grid.size.y(); ++j) {
      const T* source = &volume.at(first.x(), first.y() + j, first.z() + k);
      std::copy(source, source + row, &cropped.at(0, j, k));
    }
  }
  return cropped;
}

namespace {

template <typename T, typename IsSet>
std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> boundsWhere(const Volume<T>& volume,
                                                                       IsSet isSet) {
  validateVolume(volume, "volume");
  const Eigen::Vector3i& size = volume.grid.size;
  Eigen::Vector3i lo = size;
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(-1);  // inclusive while scanning
  const auto row = static_cast<std::size_t>(size.x());
  for (int k = 0; k < size.z(); ++k) {
    for (int j = 0; j < size.y(); ++j) {
      const T* begin = &volume.at(0, j, k);
      const T* end = begin + row;
      const T* first = std::find_if(begin, end, isSet);
      if (first == end)
        continue;
      const T* last =
          std::find_if(std::make_reverse_iterator(end), std::make_reverse_iterator(first), isSet)
              .base() -
          1;
      lo = lo.cwiseMin(Eigen::Vector3i(static_cast<int>(first - begin), j, k));
      hi = hi.cwiseMax(Eigen::Vector3i(static_cast<int>(last - begin), j, k));
    }
  }
  if (hi.x() < 0)
    return std::nullopt;
  return std::make_pair(lo, Eigen::Vector3i(hi + Eigen::Vector3i::Ones()));
}

}  // namespace

template <typename T>
std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> nonZeroBounds(const Volume<T>& volume) {
  return boundsWhere(volume, [](const T& value) { return value != T{}; });
}

std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> labelBounds(const LabelVolume& volume,
                                                                       std::uint8_t bits) {
  return boundsWhere(volume, [bits](std::uint8_t value) { return (value & bits) != 0; });
}

template void validateVolume(const LabelVolume&, const std::string&);
template void validateVolume(const ScalarVolume&, const std::string&);
template LabelVolume cropVolume(const LabelVolume&, const Eigen::Vector3i&, const Eigen::Vector3i&);
template ScalarVolume cropVolume(const ScalarVolume&, const Eigen::Vector3i&,
                                 const Eigen::Vector3i&);
template std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> nonZeroBounds(
    const LabelVolume&);
template std::optional<std::pair<Eigen::Vector3i, Eigen::Vector3i>> nonZeroBounds(
    const ScalarVolume&);

}  // namespace bullseye
