#include "env/voxel_cube_clearance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "env/brute_force_clearance.hpp"
#include "env/environment.hpp"
#include "env_fixtures.hpp"

namespace bullseye {
namespace {

using test::anisotropicGrid;
using test::randomMask;

// The exact distance from p to the union of the obstacle cells (boxes of the grid's
// spacing about each obstacle centre, along the grid's axes), by a loop over them.
double distanceToCells(const LabelVolume& mask, const Eigen::Vector3d& p) {
  const GridGeometry& grid = mask.grid;
  // In the grid's frame, scaled to mm along each axis: the cells are axis-aligned.
  const Eigen::Vector3d local = grid.direction.transpose() * (p - grid.origin);
  const Eigen::Vector3d half = 0.5 * grid.spacing;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < grid.size.z(); ++k)
    for (int j = 0; j < grid.size.y(); ++j)
      for (int i = 0; i < grid.size.x(); ++i) {
        if (mask.at(i, j, k) == 0)
          continue;
        const Eigen::Vector3d centre = grid.spacing.cwiseProduct(Eigen::Vector3d(i, j, k));
        const Eigen::Vector3d outside =
            ((local - centre).cwiseAbs() - half).cwiseMax(Eigen::Vector3d::Zero());
        best = std::min(best, outside.norm());
      }
  return best;
}

// Never above the exact distance to the cells, and below it by at most h - e.
TEST(VoxelCubeClearance, IsALowerBoundOfTheDistanceToTheCellsWithinItsStatedBound) {
  const GridGeometry grid = anisotropicGrid({16, 14, 12}, true);
  const LabelVolume mask = randomMask(grid, 0.01, 3);
  const auto centres = std::make_shared<const BruteForceClearance>(mask);
  const VoxelCubeClearance cells(centres, grid.spacing);
  EXPECT_NEAR(cells.halfDiagonal(), 0.5 * std::sqrt(0.55 * 0.55 + 0.62 * 0.62 + 0.7 * 0.7), 1e-12);
  EXPECT_NEAR(cells.maxUnderestimate(), cells.halfDiagonal() - 0.275, 1e-12);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ui(1.0, grid.size.x() - 2.0);
  std::uniform_real_distribution<double> uj(1.0, grid.size.y() - 2.0);
  std::uniform_real_distribution<double> uk(1.0, grid.size.z() - 2.0);
  double worst_gap = 0.0;
  for (int n = 0; n < 800; ++n) {
    const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    const double exact = distanceToCells(mask, p);
    const double bound = cells.clearance(p);
    EXPECT_LE(bound, exact + 1e-9) << p.transpose();
    if (exact > 0.0)
      worst_gap = std::max(worst_gap, exact - bound);
    EXPECT_LE(exact - bound, cells.maxUnderestimate() + 1e-9) << p.transpose();
    // The cheaper query decides the same way.
    for (const double needed : {0.3, 1.0, 3.0}) {
      const double at_least = cells.clearanceAtLeast(p, needed);
      EXPECT_LE(at_least, bound + 1e-12);
      EXPECT_EQ(at_least >= needed, bound >= needed);
    }
  }
  EXPECT_GT(worst_gap, 0.0);
}

// The opposite decision: never below the exact distance to the cells (each holds
// the ball of radius e about its centre), and below what is asked on points that near.
TEST(VoxelCubeClearance, ItsUpperBoundIsNeverBelowTheDistanceToTheCells) {
  const GridGeometry grid = anisotropicGrid({16, 14, 12}, true);
  const LabelVolume mask = randomMask(grid, 0.01, 3);
  const VoxelCubeClearance cells(std::make_shared<const BruteForceClearance>(mask), grid.spacing);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ui(1.0, grid.size.x() - 2.0);
  std::uniform_real_distribution<double> uj(1.0, grid.size.y() - 2.0);
  std::uniform_real_distribution<double> uk(1.0, grid.size.z() - 2.0);
  int proved = 0;
  for (int n = 0; n < 800; ++n) {
    const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    const double exact = distanceToCells(mask, p);
    for (const double needed : {0.3, 1.0}) {
      const double at_most = cells.clearanceAtMost(p, needed);
      EXPECT_GE(at_most, exact - 1e-9) << p.transpose();
      EXPECT_LE(at_most, exact + cells.maxUnderestimate() + 1e-9) << p.transpose();
      proved += at_most < needed ? 1 : 0;
    }
  }
  EXPECT_GT(proved, 20);
}

// Two voxels of one vessel that touch along an edge: between their centres a needle
// line passes 0.71 voxel from each centre, clear of the centres but through the
// vessel. The cell model closes the gap; the paper's centres leave it open.
TEST(VoxelCubeClearance, ANeedleCannotSlipBetweenDiagonalVoxelsOfOneVessel) {
  GridGeometry grid;
  grid.size = Eigen::Vector3i(8, 8, 8);
  grid.spacing = Eigen::Vector3d(1.6, 1.6, 1.6);  // the phantom's voxels
  LabelVolume mask(grid);
  for (int k = 0; k < 8; ++k) {
    mask.at(3, 3, k) = 1;
    mask.at(4, 4, k) = 1;  // a chain along z, joined only along the cells' edges
  }
  Environment centres;
  centres.clearance = std::make_shared<const BruteForceClearance>(mask);
  centres.needle.diameter_mm = 1.0;
  Environment cells = centres;
  cells.clearance = std::make_shared<const VoxelCubeClearance>(centres.clearance, grid.spacing);
  // On the cells' shared edge, level with a pair of centres.
  const Eigen::Vector3d between = grid.rasFromIndex(Eigen::Vector3d(3.5, 3.5, 4.0));
  EXPECT_NEAR(centres.clearance->clearance(between), 1.6 * std::sqrt(0.5), 1e-9);
  EXPECT_TRUE(centres.isFree(between));  // the paper's model lets the needle through
  EXPECT_EQ(cells.clearance->clearance(between), 0.0);
  EXPECT_FALSE(cells.isFree(between));
}

TEST(VoxelCubeClearance, RejectsABadSpacingOrNoField) {
  GridGeometry grid;
  grid.size = Eigen::Vector3i(2, 2, 2);
  const auto centres = std::make_shared<const BruteForceClearance>(LabelVolume(grid));
  EXPECT_THROW(VoxelCubeClearance(centres, Eigen::Vector3d(0.5, 0.0, 0.5)), std::invalid_argument);
  EXPECT_THROW(VoxelCubeClearance(nullptr, Eigen::Vector3d::Ones()), std::invalid_argument);
  EXPECT_EQ(toString(VoxelModel::Cube), "cube");
  EXPECT_EQ(toString(VoxelModel::Centre), "centre");
}

}  // namespace
}  // namespace bullseye
