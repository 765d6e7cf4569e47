#include "ingest/resample.hpp"

#include <cmath>

namespace bullseye::pipeline {

LabelVolume resampleNearest(const LabelVolume& source, const GridGeometry& target) {
  LabelVolume out(target, 0);
  // index_source = A * index_target + b, both grids affine in RAS.
  const Eigen::Matrix3d to_source_index = source.grid.spacing.cwiseInverse().asDiagonal() *
                                          source.grid.direction.transpose() * target.direction *
                                          target.spacing.asDiagonal();
  const Eigen::Vector3d offset = source.grid.indexFromRas(target.origin);
  for (int k = 0; k < target.size.z(); ++k) {
    for (int j = 0; j < target.size.y(); ++j) {
      const Eigen::Vector3d row = offset + to_source_index * Eigen::Vector3d(0, j, k);
      for (int i = 0; i < target.size.x(); ++i) {
        const Eigen::Vector3d s = row + to_source_index.col(0) * i;
        // Round half away from zero after a tiny nudge, so exact half-voxel ties
        // resolve the same way whichever direction the axes run.
        const int si = static_cast<int>(std::floor(s.x() + 0.5 + 1e-9));
        const int sj = static_cast<int>(std::floor(s.y() + 0.5 + 1e-9));
        const int sk = static_cast<int>(std::floor(s.z() + 0.5 + 1e-9));
        if (source.grid.inBounds(si, sj, sk))
          out.at(i, j, k) = source.at(si, sj, sk);
      }
    }
  }
  return out;
}

}  // namespace bullseye::pipeline
