#include "env/kdtree_clearance.hpp"

#include <cmath>
#include <limits>

#include <nanoflann.hpp>

#include "env/volume_ops.hpp"

namespace bullseye {

namespace {

// nanoflann's dataset adaptor over points we own.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;

  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t index, std::size_t dim) const {
    return points[index][static_cast<Eigen::Index>(dim)];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox& /*unused*/) const {
    return false;  // let nanoflann compute it
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                 PointCloud, 3, std::uint32_t>;

}  // namespace

// The tree refers to the cloud by reference, so both live together at one heap
// address that never moves.
struct KdTreeClearance::Index {
  explicit Index(PointCloud points)
      : cloud(std::move(points)), tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
  PointCloud cloud;
  Tree tree;
};

KdTreeClearance::KdTreeClearance(const LabelVolume& obstacles) {
  validateVolume(obstacles, "obstacle mask");
  grid_ = obstacles.grid;
  index_map_ = GridIndexMap(grid_);
  resolution_ = grid_.spacing.minCoeff();

  const std::size_t count = grid_.voxelCount();
  obstacle_bits_.assign((count + 63) / 64, 0);
  for (std::size_t v = 0; v < count; ++v) {
    if (obstacles.data[v] != 0)
      obstacle_bits_[v / 64] |= std::uint64_t{1} << (v % 64);
  }

  const Eigen::Vector3i& size = grid_.size;
  const auto freeAt = [&](int i, int j, int k) {
    return grid_.inBounds(i, j, k) && obstacles.at(i, j, k) == 0;
  };
  PointCloud cloud;
  for (int k = 0; k < size.z(); ++k) {
    for (int j = 0; j < size.y(); ++j) {
      for (int i = 0; i < size.x(); ++i) {
        if (obstacles.at(i, j, k) == 0)
          continue;
        const bool onBorder = i == 0 || j == 0 || k == 0 || i == size.x() - 1 ||
                              j == size.y() - 1 || k == size.z() - 1;
        const bool boundary = onBorder || freeAt(i - 1, j, k) || freeAt(i + 1, j, k) ||
                              freeAt(i, j - 1, k) || freeAt(i, j + 1, k) || freeAt(i, j, k - 1) ||
                              freeAt(i, j, k + 1);
        if (boundary)
          cloud.points.push_back(grid_.rasFromIndex(Eigen::Vector3d(i, j, k)));
      }
    }
  }
  if (cloud.points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("obstacle mask has " + std::to_string(cloud.points.size()) +
                                " boundary voxels, more than a k-d tree index can hold");
  }
  index_ = std::make_unique<Index>(std::move(cloud));
}

KdTreeClearance::~KdTreeClearance() = default;

std::size_t KdTreeClearance::boundaryVoxelCount() const {
  return index_->cloud.points.size();
}

bool KdTreeClearance::isObstacle(const Eigen::Vector3i& voxel) const {
  const std::size_t v = grid_.linearIndex(voxel.x(), voxel.y(), voxel.z());
  return ((obstacle_bits_[v / 64] >> (v % 64)) & 1U) != 0;
}

double KdTreeClearance::clearance(const Eigen::Vector3d& ras) const {
  const Eigen::Vector3d ijk = index_map_.indexFromRas(ras);
  if (!index_map_.withinCentres(ijk))
    return 0.0;
  if (isObstacle(GridIndexMap::nearestVoxel(ijk)))
    return 0.0;
  if (index_->cloud.points.empty())
    return std::numeric_limits<double>::infinity();
  std::uint32_t nearest = 0;
  double squared = 0.0;
  const double query[3] = {ras.x(), ras.y(), ras.z()};
  index_->tree.knnSearch(query, 1, &nearest, &squared);
  return std::sqrt(squared);
}

}  // namespace bullseye
