#pragma once

#include <cstddef>
#include <vector>

#include "env/voxel_grid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// Which airway wall a bronchoscope can bring the needle to. The scope, a cylinder of
// outer diameter D, is pushed from the superior end of the airway lumen (the
// trachea) as far as the lumen is at least D wide all the way; the needle leaves it
// there. On the lumen voxels:
//   fits     the voxels whose free radius (distance to the nearest voxel outside
//            the lumen, less half the finest spacing: the wall lies between the two
//            voxel centres) is at least D / 2;
//   reached  the fitting voxels 26-connected to those within seed_depth_mm of the
//            lumen's most superior voxel;
// and a wall triangle is reached when the voxel nearest its centroid lies within
// D / 2 + 2 x the coarsest spacing of a reached voxel (the scope against the wall,
// to within the voxelization and the nearest-voxel lookup).
struct ScopeReachOptions {
  double outer_diameter_mm = 0.0;
  double seed_depth_mm = 10.0;
  int threads = 0;  // distance transforms (0 = all cores)
};

struct ScopeReach {
  std::vector<bool> reached;    // per wall triangle
  std::size_t seed_voxels = 0;  // fitting voxels at the superior end (0: it fits nowhere there)
  std::size_t reached_voxels = 0;
};

// Throws std::invalid_argument for a non-positive diameter or an empty lumen.
ScopeReach scopeReach(const LabelVolume& lumen, const TriangleMesh& wall,
                      const ScopeReachOptions& options);

}  // namespace bullseye
