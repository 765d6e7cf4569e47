#pragma once

#include "env/voxel_grid.hpp"

namespace bullseye::pipeline {

// Nearest-neighbour resampling of a label map onto another grid, in RAS: each
// target voxel takes the value of the source voxel whose centre is nearest to its
// own centre (0 beyond the source image). Exact for grids that differ by a
// permutation or flip of axes with the same voxel centres.
LabelVolume resampleNearest(const LabelVolume& source, const GridGeometry& target);

}  // namespace bullseye::pipeline
