#include "env/morphology.hpp"

#include <cmath>
#include <stdexcept>

#include "env/distance_field.hpp"
#include "env/volume_ops.hpp"

namespace bullseye {

LabelVolume openWithBall(const LabelVolume& mask, double radius_mm, int threads) {
  validateVolume(mask, "mask to open");
  if (!(radius_mm >= 0.0))
    throw std::invalid_argument("opening radius must be >= 0 mm, got " + std::to_string(radius_mm));
  LabelVolume opened(mask.grid, 0);
  if (radius_mm == 0.0) {
    for (std::size_t i = 0; i < mask.data.size(); ++i)
      opened.data[i] = mask.data[i] != 0 ? 1 : 0;
    return opened;
  }
  // Erosion: keep the voxels whose nearest outside voxel is farther than the radius.
  // Voxels beyond the grid do not count as outside: a vessel cut by the border of
  // the domain is taken to go on, not to end there.
  LabelVolume outside(mask.grid, 0);
  for (std::size_t i = 0; i < mask.data.size(); ++i)
    outside.data[i] = mask.data[i] == 0 ? 1 : 0;
  const ScalarVolume to_outside = euclideanDistanceTransform(outside, threads);
  LabelVolume eroded(mask.grid, 0);
  for (std::size_t i = 0; i < mask.data.size(); ++i)
    eroded.data[i] = mask.data[i] != 0 && to_outside.data[i] > radius_mm ? 1 : 0;
  // Dilation: every voxel within the radius of a surviving one.
  const ScalarVolume to_eroded = euclideanDistanceTransform(eroded, threads);
  for (std::size_t i = 0; i < mask.data.size(); ++i)
    opened.data[i] = to_eroded.data[i] <= radius_mm ? 1 : 0;
  return opened;
}

}  // namespace bullseye
