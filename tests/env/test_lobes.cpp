#include "env/lobes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "env_fixtures.hpp"

namespace bullseye {
namespace {

// A 1 mm grid, identity direction, origin at 0: voxel (i, j, k) sits at (i, j, k) mm.
GridGeometry unitGrid(int nx, int ny, int nz) {
  GridGeometry g;
  g.size = Eigen::Vector3i(nx, ny, nz);
  return g;
}

template <typename Inside>
LabelVolume maskOf(const GridGeometry& g, std::uint8_t value, Inside&& inside) {
  LabelVolume m(g, 0);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i)
        if (inside(Eigen::Vector3d(i, j, k)))
          m.at(i, j, k) = value;
  return m;
}

// Two lobes, slabs x < 19 and x > 21 inside a box, three voxels of seam (x 19..21) between them; an
// airway (radius 5 mm, along z) through the upper lobe with a wall between
// its lumen and the lobe 2.5 mm thick (wider than the ball: only the second closing
// fills it), running on past the box; a vessel the same way, outside.
struct TwoLobeScene {
  GridGeometry grid = unitGrid(60, 40, 50);
  static bool inBox(const Eigen::Vector3d& p) {
    return p.x() >= 6 && p.x() <= 53 && p.y() >= 6 && p.y() <= 33 && p.z() >= 8 && p.z() <= 41;
  }
  static double airwayDistance(const Eigen::Vector3d& p) {
    return std::hypot(p.x() - 35.0, p.y() - 20.0);
  }
  LabelVolume airways = maskOf(grid, 1, [](const Eigen::Vector3d& p) {
    return airwayDistance(p) <= 5.0 && p.z() >= 2;  // leaves the box below: the trachea
  });
  LabelVolume vessels = maskOf(grid, 1, [](const Eigen::Vector3d& p) {
    return std::hypot(p.x() - 12.0, p.z() - 25.0) <= 3.0;  // along y, through the first lobe
  });
  LabelVolume lobes = maskOf(grid, 0, [](const Eigen::Vector3d&) { return false; });
  TwoLobeScene() {
    for (int k = 0; k < grid.size.z(); ++k)
      for (int j = 0; j < grid.size.y(); ++j)
        for (int i = 0; i < grid.size.x(); ++i) {
          const Eigen::Vector3d p(i, j, k);
          if (!inBox(p) || airwayDistance(p) <= 7.5 || vessels.at(i, j, k) != 0)
            continue;
          if (p.x() < 19)
            lobes.at(i, j, k) = 1;
          else if (p.x() > 21)
            lobes.at(i, j, k) = 2;
        }
  }
};

TEST(LungFromLobes, FillsTheSeamsTheAirwayWallAndTheLumenInsideAndNothingOutside) {
  const TwoLobeScene s;
  const LabelVolume lung = lungFromLobes(s.lobes, s.airways, s.vessels);
  // The seam between the lobes (x 19..21) and the airway wall (5 < d <= 7.5) inside the
  // box are lung, and so is the whole lumen and the vessel inside the box.
  EXPECT_EQ(lung.at(20, 20, 25), 1);
  EXPECT_EQ(lung.at(20, 10, 12), 1);
  EXPECT_EQ(lung.at(42, 20, 25), 1);  // wall, d = 7
  EXPECT_EQ(lung.at(35, 20, 25), 1);  // the lumen's axis, 5 mm from any lobe voxel
  EXPECT_EQ(lung.at(12, 20, 25), 1);  // the vessel's axis
  // Outside the box nothing is lung: not the airway going on below (the trachea), not
  // the vessel's ends, not the air around.
  EXPECT_EQ(lung.at(35, 20, 3), 0);
  EXPECT_EQ(lung.at(12, 2, 25), 0);
  EXPECT_EQ(lung.at(2, 2, 2), 0);
  // Every voxel added that is neither airway nor vessel lies within twice the radius of
  // a lobe voxel or the radius of an airway or vessel voxel (brute force).
  const GridGeometry& g = s.grid;
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        if (lung.at(i, j, k) == 0 || s.lobes.at(i, j, k) != 0 || s.airways.at(i, j, k) != 0 ||
            s.vessels.at(i, j, k) != 0)
          continue;
        double lobe = std::numeric_limits<double>::infinity();
        double tube = lobe;
        for (int c = std::max(0, k - 5); c <= std::min(g.size.z() - 1, k + 5); ++c)
          for (int b = std::max(0, j - 5); b <= std::min(g.size.y() - 1, j + 5); ++b)
            for (int a = std::max(0, i - 5); a <= std::min(g.size.x() - 1, i + 5); ++a) {
              const double d = Eigen::Vector3d(a - i, b - j, c - k).norm();
              if (s.lobes.at(a, b, c) != 0)
                lobe = std::min(lobe, d);
              if (s.airways.at(a, b, c) != 0 || s.vessels.at(a, b, c) != 0)
                tube = std::min(tube, d);
            }
        ASSERT_TRUE(lobe <= 4.0 || tube <= 2.0) << "voxel " << i << " " << j << " " << k;
      }
}

TEST(LungFromLobes, KeepsAGapWiderThanTheBallOpen) {
  const GridGeometry g = unitGrid(50, 20, 20);
  // Lobes x < 20 and x > 28: 8 voxels apart, wider than twice the 2 mm radius.
  const LabelVolume lobes = maskOf(g, 1, [](const Eigen::Vector3d& p) {
    return (p.x() < 20 || p.x() > 28) && p.x() > 3 && p.x() < 46 && p.y() > 3 && p.y() < 16 &&
           p.z() > 3 && p.z() < 16;
  });
  const LabelVolume none(g, 0);
  const LabelVolume lung = lungFromLobes(lobes, none, none);
  EXPECT_EQ(lung.at(24, 10, 10), 0);
  EXPECT_EQ(lung.at(10, 10, 10), 1);
  // A wider ball closes it.
  LungFromLobesOptions wide;
  wide.closing_radius_mm = 5.0;
  EXPECT_EQ(lungFromLobes(lobes, none, none, wide).at(24, 10, 10), 1);
}

TEST(LungFromLobes, IsTheSameForEveryThreadCountAndOnRotatedGrids) {
  const GridGeometry g = test::anisotropicGrid(Eigen::Vector3i(30, 28, 26), true);
  const LabelVolume lobes = test::blobMask(g, 6, 3);
  const LabelVolume airways = test::blobMask(g, 3, 4);
  const LabelVolume vessels = test::blobMask(g, 3, 5);
  LungFromLobesOptions one;
  one.threads = 1;
  LungFromLobesOptions three;
  three.threads = 3;
  EXPECT_EQ(lungFromLobes(lobes, airways, vessels, one).data,
            lungFromLobes(lobes, airways, vessels, three).data);
}

TEST(LungFromLobes, RefusesMismatchedGridsAndNegativeRadii) {
  const GridGeometry g = unitGrid(10, 10, 10);
  const LabelVolume a(g, 0);
  const LabelVolume b(unitGrid(10, 10, 11), 0);
  EXPECT_THROW(lungFromLobes(a, b, a), std::invalid_argument);
  LungFromLobesOptions negative;
  negative.closing_radius_mm = -1.0;
  EXPECT_THROW(lungFromLobes(a, a, a, negative), std::invalid_argument);
}

TEST(LobeTerritories, SplitTheSeamBetweenTheLobesAndNameTheLumen) {
  const TwoLobeScene s;
  const LabelVolume lung = lungFromLobes(s.lobes, s.airways, s.vessels);
  const LabelVolume territories = lobeTerritories(s.lobes, lung);
  for (std::size_t i = 0; i < lung.data.size(); ++i) {
    if (s.lobes.data[i] != 0) {
      ASSERT_EQ(territories.data[i], s.lobes.data[i]);  // a lobe voxel keeps its lobe
    }
    ASSERT_EQ(territories.data[i] != 0, lung.data[i] != 0);  // the box is connected
  }
  EXPECT_EQ(territories.at(19, 20, 25), 1);
  EXPECT_EQ(territories.at(21, 20, 25), 2);
  EXPECT_EQ(territories.at(35, 20, 25), 2);  // the airway runs through the second lobe

  // The boundary is the seam between x = 19 and x = 21, and nowhere in the lumen.
  const LabelVolume fissures = lobeBoundaries(territories, s.airways);
  std::size_t marked = 0;
  for (int k = 0; k < s.grid.size.z(); ++k)
    for (int j = 0; j < s.grid.size.y(); ++j)
      for (int i = 0; i < s.grid.size.x(); ++i) {
        if (fissures.at(i, j, k) == 0)
          continue;
        ++marked;
        ASSERT_GE(i, 19);
        ASSERT_LE(i, 21);
        ASSERT_EQ(s.airways.at(i, j, k), 0);
      }
  EXPECT_GT(marked, 2u * 28u * 34u / 2u);  // two voxels thick across most of the box
}

TEST(LobeTerritories, NearestTerritoryIsTheBruteForceNearest) {
  const GridGeometry g = test::anisotropicGrid(Eigen::Vector3i(24, 22, 20), true);
  LabelVolume territories = test::blobMask(g, 5, 11);
  for (std::size_t i = 0; i < territories.data.size(); ++i)
    territories.data[i] = territories.data[i] != 0 ? static_cast<std::uint8_t>(1 + i % 3) : 0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-0.2, 1.2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d ijk(unit(rng) * g.size.x(), unit(rng) * g.size.y(),
                              unit(rng) * g.size.z());
    const Eigen::Vector3d ras = g.rasFromIndex(ijk);
    const double max_mm = 3.0;
    std::uint8_t expected = 0;
    double best = max_mm;
    for (int k = 0; k < g.size.z(); ++k)
      for (int j = 0; j < g.size.y(); ++j)
        for (int i = 0; i < g.size.x(); ++i) {
          if (territories.at(i, j, k) == 0)
            continue;
          const double d = (g.rasFromIndex(Eigen::Vector3d(i, j, k)) - ras).norm();
          if (d < best - 1e-9) {
            best = d;
            expected = territories.at(i, j, k);
          }
        }
    ASSERT_EQ(nearestTerritory(territories, ras, max_mm), expected) << "trial " << trial;
  }
}

}  // namespace
}  // namespace bullseye
