#include "env/brute_force_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "env/volume_ops.hpp"

namespace bullseye {

BruteForceClearance::BruteForceClearance(const LabelVolume& obstacles)
    : index_map_(obstacles.grid), resolution_(obstacles.grid.spacing.minCoeff()) {
  validateVolume(obstacles, "obstacle mask");
  const GridGeometry& grid = obstacles.grid;
  for (int k = 0; k < grid.size.z(); ++k) {
    for (int j = 0; j < grid.size.y(); ++j) {
      for (int i = 0; i < grid.size.x(); ++i) {
        if (obstacles.at(i, j, k) != 0)
          centres_.push_back(grid.rasFromIndex(Eigen::Vector3d(i, j, k)));
      }
    }
  }
}

double BruteForceClearance::distanceToNearestObstacle(const Eigen::Vector3d& ras) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : centres_)
    best = std::min(best, (c - ras).squaredNorm());
  return std::sqrt(best);
}

double BruteForceClearance::clearance(const Eigen::Vector3d& ras) const {
  if (!index_map_.withinCentres(index_map_.indexFromRas(ras)))
    return 0.0;
  return distanceToNearestObstacle(ras);
}

}  // namespace bullseye
