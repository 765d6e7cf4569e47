#include <gtest/gtest.h>

#ifdef BULLSEYE_HAVE_NANOFLANN

#include <cmath>
#include <limits>
#include <random>

#include "env/brute_force_clearance.hpp"
#include "env/kdtree_clearance.hpp"
#include "env_fixtures.hpp"

namespace bullseye {
namespace {

using test::anisotropicGrid;
using test::blobMask;
using test::randomMask;

TEST(KdTreeClearance, MatchesBruteForceWhereTheNearestVoxelIsFree) {
  const GridGeometry grid = anisotropicGrid({30, 26, 22}, true);
  LabelVolume mask = blobMask(grid, 4, 17);
  const LabelVolume speckle = randomMask(grid, 0.002, 18);
  for (std::size_t v = 0; v < mask.data.size(); ++v)
    mask.data[v] = static_cast<std::uint8_t>(mask.data[v] | speckle.data[v]);
  const KdTreeClearance tree(mask);
  const BruteForceClearance oracle(mask);
  EXPECT_LT(tree.boundaryVoxelCount(), oracle.obstacleCentres().size());

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ui(0.0, grid.size.x() - 1.0);
  std::uniform_real_distribution<double> uj(0.0, grid.size.y() - 1.0);
  std::uniform_real_distribution<double> uk(0.0, grid.size.z() - 1.0);
  const double half_diagonal = 0.5 * grid.spacing.norm();
  int free_queries = 0;
  int obstacle_queries = 0;
  for (int n = 0; n < 3000; ++n) {
    const Eigen::Vector3d ijk(ui(rng), uj(rng), uk(rng));
    const Eigen::Vector3d p = grid.rasFromIndex(ijk);
    const Eigen::Vector3i nearest = (ijk.array() + 0.5).floor().cast<int>();
    if (mask.at(nearest.x(), nearest.y(), nearest.z()) != 0) {
      ++obstacle_queries;
      EXPECT_EQ(tree.clearance(p), 0.0);
      EXPECT_LE(oracle.clearance(p), half_diagonal + 1e-12);
    } else {
      ++free_queries;
      ASSERT_NEAR(tree.clearance(p), oracle.clearance(p), 1e-9) << ijk.transpose();
    }
  }
  EXPECT_GT(free_queries, 1000);
  EXPECT_GT(obstacle_queries, 10);
}

TEST(KdTreeClearance, KeepsOnlyBoundaryVoxels) {
  const GridGeometry grid = anisotropicGrid({9, 9, 9}, false);
  LabelVolume mask(grid);
  for (int k = 2; k < 7; ++k)
    for (int j = 2; j < 7; ++j)
      for (int i = 2; i < 7; ++i)
        mask.at(i, j, k) = 1;
  EXPECT_EQ(KdTreeClearance(mask).boundaryVoxelCount(), 5U * 5U * 5U - 3U * 3U * 3U);
  // Obstacle voxels on the grid border count as boundary even when surrounded.
  EXPECT_EQ(KdTreeClearance(LabelVolume(grid, 1)).boundaryVoxelCount(),
            9U * 9U * 9U - 7U * 7U * 7U);
}

TEST(KdTreeClearance, OutsideIsZeroAndEmptyMaskIsInfinite) {
  const GridGeometry grid = anisotropicGrid({5, 6, 7}, true);
  const KdTreeClearance empty{LabelVolume(grid)};
  EXPECT_EQ(empty.boundaryVoxelCount(), 0U);
  EXPECT_EQ(empty.clearance(grid.rasFromIndex(Eigen::Vector3d(2, 2, 2))),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(empty.clearance(grid.rasFromIndex(Eigen::Vector3d(2, 6.01, 2))), 0.0);
  EXPECT_EQ(empty.clearance(grid.rasFromIndex(Eigen::Vector3d(-0.01, 2, 2))), 0.0);
  EXPECT_DOUBLE_EQ(empty.resolution(), 0.55);
  EXPECT_EQ(empty.name(), "kd-tree");
  LabelVolume bad(grid);
  bad.data.clear();
  EXPECT_THROW(KdTreeClearance{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace bullseye

#else

TEST(KdTreeClearance, SkippedWithoutNanoflann) {
  GTEST_SKIP() << "nanoflann was not found at configure time: KdTreeClearance is not built";
}

#endif
