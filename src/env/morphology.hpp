#pragma once

#include "env/voxel_grid.hpp"

namespace bullseye {

// Morphological opening of a mask by a ball of radius `radius_mm` (in mm, on voxel
// centres, honouring anisotropic spacing): the union of every ball of that radius
// that fits inside the mask. Structures thinner than about 2 * radius_mm vanish;
// thicker ones keep their shape. Used to keep only the major vessels as obstacles,
// as the paper does.
//
// Exact on voxel centres: a voxel survives the erosion when every voxel centre
// within radius_mm of it is in the mask, and the dilation adds every voxel within
// radius_mm of a survivor. Both steps are Euclidean distance transforms, so the
// cost does not grow with the radius. The result is 1 where kept, 0 elsewhere, and
// is the same for every thread count (0 = hardware concurrency).
// Throws std::invalid_argument for an invalid mask or a negative or NaN radius.
LabelVolume openWithBall(const LabelVolume& mask, double radius_mm, int threads = 0);

}  // namespace bullseye
