#include "env/distance_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "env/brute_force_clearance.hpp"
#include "env_fixtures.hpp"

namespace bullseye {
namespace {

using test::anisotropicGrid;
using test::blobMask;
using test::randomMask;

// Every voxel centre: the transform equals the brute-force nearest obstacle centre.
void expectEdtMatchesBruteForce(const LabelVolume& mask) {
  const ScalarVolume edt = euclideanDistanceTransform(mask);
  const BruteForceClearance oracle(mask);
  ASSERT_EQ(edt.data.size(), mask.data.size());
  EXPECT_TRUE(edt.grid.matches(mask.grid, 0.0));
  const GridGeometry& g = mask.grid;
  double worst = 0.0;
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const double expected =
            oracle.distanceToNearestObstacle(g.rasFromIndex(Eigen::Vector3d(i, j, k)));
        const double got = edt.at(i, j, k);
        worst = std::max(worst, std::abs(got - expected));
        ASSERT_NEAR(got, expected, 1e-4) << "voxel " << i << " " << j << " " << k;
        if (mask.at(i, j, k) != 0) {
          ASSERT_EQ(got, 0.0F);
        }
      }
    }
  }
  ::testing::Test::RecordProperty("worst_error_mm", std::to_string(worst));
}

TEST(EuclideanDistanceTransform, MatchesBruteForceOnRandomMasksWithRotatedAnisotropicGrid) {
  const GridGeometry grid = anisotropicGrid({17, 13, 11}, /*rotated=*/true);
  // Dense masks too: most of a lung's domain is obstacle, and each run of free
  // voxels between obstacle voxels is transformed on its own.
  for (const double density : {0.002, 0.02, 0.2, 0.6, 0.9}) {
    SCOPED_TRACE(density);
    expectEdtMatchesBruteForce(randomMask(grid, density, 7));
  }
  expectEdtMatchesBruteForce(blobMask(grid, 3, 11));
}

// Like a lung's domain: obstacle all around a free ellipsoid that holds a few vessels.
TEST(EuclideanDistanceTransform, MatchesBruteForceWhereMostOfTheGridIsObstacle) {
  const GridGeometry grid = anisotropicGrid({26, 21, 17}, /*rotated=*/true);
  LabelVolume mask = blobMask(grid, 4, 5);
  const Eigen::Vector3d centre = 0.5 * (grid.size.cast<double>() - Eigen::Vector3d::Ones());
  const Eigen::Vector3d axes(9.0, 6.5, 5.0);
  for (int k = 0; k < grid.size.z(); ++k)
    for (int j = 0; j < grid.size.y(); ++j)
      for (int i = 0; i < grid.size.x(); ++i) {
        const Eigen::Vector3d u = (Eigen::Vector3d(i, j, k) - centre).cwiseQuotient(axes);
        if (u.squaredNorm() > 1.0)
          mask.at(i, j, k) = 1;
      }
  expectEdtMatchesBruteForce(mask);
}

TEST(EuclideanDistanceTransform, MatchesBruteForceOnThinAndFlatGrids) {
  expectEdtMatchesBruteForce(randomMask(anisotropicGrid({1, 9, 40}, true), 0.05, 3));
  expectEdtMatchesBruteForce(randomMask(anisotropicGrid({30, 1, 1}, false), 0.1, 4));
  expectEdtMatchesBruteForce(randomMask(anisotropicGrid({1, 1, 1}, false), 1.0, 5));
}

TEST(EuclideanDistanceTransform, SingleObstacleVoxelGivesDistanceToItsCentre) {
  const GridGeometry grid = anisotropicGrid({12, 9, 10}, true);
  LabelVolume mask(grid);
  const Eigen::Vector3d obstacle(7, 2, 5);
  mask.at(7, 2, 5) = 1;
  const ScalarVolume edt = euclideanDistanceTransform(mask);
  const DistanceFieldClearance field(edt);
  for (int k = 0; k < 10; ++k) {
    for (int j = 0; j < 9; ++j) {
      for (int i = 0; i < 12; ++i) {
        const Eigen::Vector3d centre = grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        const double expected = (centre - grid.rasFromIndex(obstacle)).norm();
        EXPECT_NEAR(edt.at(i, j, k), expected, 1e-4);
        EXPECT_NEAR(field.clearance(centre), expected, 1e-4);
      }
    }
  }
}

TEST(EuclideanDistanceTransform, EmptyMaskIsInfiniteAndFullMaskIsZero) {
  const GridGeometry grid = anisotropicGrid({5, 4, 3}, false);
  const ScalarVolume empty = euclideanDistanceTransform(LabelVolume(grid, 0));
  for (float d : empty.data)
    EXPECT_EQ(d, std::numeric_limits<float>::infinity());
  const ScalarVolume full = euclideanDistanceTransform(LabelVolume(grid, 3));
  for (float d : full.data)
    EXPECT_EQ(d, 0.0F);
}

TEST(EuclideanDistanceTransform, IsBitIdenticalForEveryThreadCount) {
  const LabelVolume mask = blobMask(anisotropicGrid({41, 35, 29}, true), 6, 21);
  const ScalarVolume one = euclideanDistanceTransform(mask, 1);
  for (const int threads : {2, 3, 7, 0}) {
    const ScalarVolume other = euclideanDistanceTransform(mask, threads);
    ASSERT_EQ(other.data.size(), one.data.size());
    EXPECT_EQ(std::memcmp(other.data.data(), one.data.data(), one.data.size() * sizeof(float)), 0)
        << threads << " threads";
  }
}

TEST(EuclideanDistanceTransform, RejectsInvalidInput) {
  const LabelVolume mask(anisotropicGrid({4, 4, 4}, false));
  EXPECT_THROW(euclideanDistanceTransform(mask, -1), std::invalid_argument);
  LabelVolume short_data = mask;
  short_data.data.pop_back();
  EXPECT_THROW(euclideanDistanceTransform(short_data), std::invalid_argument);
  LabelVolume bad_spacing = mask;
  bad_spacing.grid.spacing.y() = 0.0;
  EXPECT_THROW(euclideanDistanceTransform(bad_spacing), std::invalid_argument);
  EXPECT_THROW(euclideanDistanceTransform(LabelVolume()), std::invalid_argument);
}

// Four blobs and isolated obstacle voxels on a rotated anisotropic grid.
LabelVolume blobsAndSpeckle(const GridGeometry& grid) {
  LabelVolume mask = blobMask(grid, 4, 5);
  const LabelVolume speckle = randomMask(grid, 0.0005, 6);
  for (std::size_t v = 0; v < mask.data.size(); ++v)
    mask.data[v] = static_cast<std::uint8_t>(mask.data[v] | speckle.data[v]);
  return mask;
}

// Trilinear interpolation between exact voxel-centre distances against the exact
// distance to the nearest obstacle centre, at random points off the voxel centres,
// on 0.55 x 0.62 x 0.70 mm voxels. Two error sources, with the bounds asserted here:
// - overestimate (the unsafe side): the distance to one centre is a convex cone, so
//   the interpolant lies above it by about sum(h^2) / (8 r); observed <= 0.16 mm
//   overall, <= 0.11 mm beyond 1 mm clearance, <= 0.06 mm beyond 2 mm;
// - underestimate (the safe side): where the nearest obstacle switches (the medial
//   axis) the true distance has a ridge that interpolation cuts off; observed up to
//   0.47 mm, always below half a voxel diagonal (0.54 mm).
TEST(DistanceFieldClearance, TrilinearErrorAgainstBruteForceIsBounded) {
  const GridGeometry grid = anisotropicGrid({40, 36, 32}, true);
  const LabelVolume mask = blobsAndSpeckle(grid);
  const DistanceFieldClearance field(euclideanDistanceTransform(mask));
  const BruteForceClearance oracle(mask);
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> ui(0.0, grid.size.x() - 1.0);
  std::uniform_real_distribution<double> uj(0.0, grid.size.y() - 1.0);
  std::uniform_real_distribution<double> uk(0.0, grid.size.z() - 1.0);
  const double half_diagonal = 0.5 * grid.spacing.norm();
  double over_anywhere = 0.0;
  double over_beyond_1mm = 0.0;
  double over_beyond_2mm = 0.0;
  double under_anywhere = 0.0;
  int beyond_1mm = 0;
  for (int n = 0; n < 20000; ++n) {
    const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    const double exact = oracle.clearance(p);
    const double over = field.interpolated(p) - exact;
    over_anywhere = std::max(over_anywhere, over);
    under_anywhere = std::max(under_anywhere, -over);
    if (exact > 1.0) {
      ++beyond_1mm;
      over_beyond_1mm = std::max(over_beyond_1mm, over);
    }
    if (exact > 2.0)
      over_beyond_2mm = std::max(over_beyond_2mm, over);
  }
  std::printf(
      "trilinear overestimate: max %.4f mm anywhere, %.4f mm beyond 1 mm, %.4f mm beyond 2 mm; "
      "underestimate: max %.4f mm (half voxel diagonal %.4f mm)\n",
      over_anywhere, over_beyond_1mm, over_beyond_2mm, under_anywhere, half_diagonal);
  EXPECT_GT(beyond_1mm, 5000);
  EXPECT_LE(over_anywhere, 0.18);
  EXPECT_LE(over_beyond_1mm, 0.12);
  EXPECT_LE(over_beyond_2mm, 0.06);
  EXPECT_LE(under_anywhere, half_diagonal);
}

// The clearance the certified decisions read: never above the exact nearest-centre
// distance (beyond float rounding), and within the refinement tolerance of it where
// decisions are made. Points are drawn near obstacles on purpose.
TEST(DistanceFieldClearance, CertifiedClearanceNeverOverstatesAndStaysTight) {
  const GridGeometry grid = anisotropicGrid({40, 36, 32}, true);
  const LabelVolume mask = blobsAndSpeckle(grid);
  const DistanceFieldClearance field(euclideanDistanceTransform(mask));
  const BruteForceClearance oracle(mask);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ui(0.0, grid.size.x() - 1.0);
  std::uniform_real_distribution<double> uj(0.0, grid.size.y() - 1.0);
  std::uniform_real_distribution<double> uk(0.0, grid.size.z() - 1.0);
  double worst_over = -1.0;
  double worst_under_near = 0.0;
  double worst_under_far = 0.0;
  int near = 0;
  for (int n = 0; n < 20000; ++n) {
    const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    const double exact = oracle.clearance(p);
    const double certified = field.clearance(p);
    worst_over = std::max(worst_over, certified - exact);
    const Eigen::Vector3i voxel = GridIndexMap::nearestVoxel(GridIndexMap(grid).indexFromRas(p))
                                      .cwiseMax(0)
                                      .cwiseMin(grid.size - Eigen::Vector3i::Ones());
    if (mask.at(voxel.x(), voxel.y(), voxel.z()) != 0) {
      EXPECT_EQ(certified, 0.0);  // inside an obstacle voxel
      continue;
    }
    if (exact < DistanceFieldClearance::kExactRefinementWithinMm) {
      ++near;
      worst_under_near = std::max(worst_under_near, exact - certified);
    } else {
      worst_under_far = std::max(worst_under_far, exact - certified);
    }
  }
  std::printf(
      "certified clearance: max over %.2e mm, max under %.4f mm below %.1f mm, %.4f "
      "mm beyond\n",
      worst_over, worst_under_near, DistanceFieldClearance::kExactRefinementWithinMm,
      worst_under_far);
  EXPECT_GT(near, 3000);
  EXPECT_LE(worst_over, 1e-5);
  // Where the bound is below the refinement tolerance the interpolant is kept, which
  // can also cut a medial-axis ridge: a few hundredths more.
  EXPECT_LE(worst_under_near, DistanceFieldClearance::kExactRefinementErrorMm + 0.03);
  EXPECT_LE(worst_under_far, 0.5 * grid.spacing.norm());
  // The decision query: never above the exact distance, and as tight as clearance()
  // wherever it falls below what is needed.
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    const double needed = 0.5 + 2.0 * (n % 7) / 7.0;
    const double quick = field.clearanceAtLeast(p, needed);
    EXPECT_LE(quick, oracle.clearance(p) + 1e-5);
    if (quick < needed) {
      EXPECT_DOUBLE_EQ(quick, field.clearance(p));
    }
  }
  // At voxel centres the field is exact.
  for (int k = 3; k < 30; k += 7) {
    for (int j = 2; j < 34; j += 5) {
      for (int i = 1; i < 39; i += 6) {
        const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        if (mask.at(i, j, k) == 0) {
          EXPECT_NEAR(field.clearance(p), oracle.clearance(p), 1e-5);
        }
      }
    }
  }
}

// The opposite decision (the start region ceiling's): never below the exact distance
// to the nearest obstacle centre, and exactly it wherever it is below what is asked,
// inside the grid and beyond it; +infinity where no centre is that near.
TEST(DistanceFieldClearance, ItsUpperBoundIsTheExactDistanceWhereItIsBelowWhatIsAsked) {
  const GridGeometry grid = anisotropicGrid({40, 36, 32}, true);
  const LabelVolume mask = blobsAndSpeckle(grid);
  const DistanceFieldClearance field(euclideanDistanceTransform(mask));
  const BruteForceClearance oracle(mask);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ui(-2.0, grid.size.x() + 1.0);
  std::uniform_real_distribution<double> uj(-2.0, grid.size.y() + 1.0);
  std::uniform_real_distribution<double> uk(-2.0, grid.size.z() + 1.0);
  int proved = 0;
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    const double needed = 0.3 + 1.5 * (n % 5) / 5.0;
    const double exact = oracle.distanceToNearestObstacle(p);
    const double at_most = field.clearanceAtMost(p, needed);
    EXPECT_GE(at_most, exact - 1e-9) << p.transpose();
    if (exact < needed) {
      EXPECT_NEAR(at_most, exact, 1e-9) << p.transpose();
      ++proved;
    } else {
      EXPECT_FALSE(at_most < needed) << p.transpose();
    }
  }
  EXPECT_GT(proved, 50);
  // A ClearanceField that knows no obstacle point never proves one near.
  struct Silent : ClearanceField {
    double clearance(const Eigen::Vector3d&) const override { return 0.0; }
    double resolution() const override { return 1.0; }
    std::string name() const override { return "silent"; }
  };
  EXPECT_TRUE(std::isinf(Silent{}.clearanceAtMost(Eigen::Vector3d::Zero(), 10.0)));
}

TEST(DistanceFieldClearance, OutsideTheOutermostCentresIsZero) {
  const GridGeometry grid = anisotropicGrid({6, 7, 8}, true);
  LabelVolume mask(grid);
  mask.at(0, 0, 0) = 1;
  const DistanceFieldClearance field(euclideanDistanceTransform(mask));
  const BruteForceClearance oracle(mask);
  const Eigen::Vector3d far_corner(5, 6, 7);
  EXPECT_GT(field.clearance(grid.rasFromIndex(far_corner)), 5.0);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double step : {-0.01, 0.01}) {
      Eigen::Vector3d ijk = step < 0 ? Eigen::Vector3d(2.5, 3.5, 4.5) : far_corner;
      if (step < 0)
        ijk[axis] = 0.0;
      ijk[axis] += step;
      const Eigen::Vector3d ras = grid.rasFromIndex(ijk);
      EXPECT_EQ(field.clearance(ras), 0.0) << "axis " << axis << " step " << step;
      EXPECT_EQ(oracle.clearance(ras), 0.0) << "axis " << axis << " step " << step;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(field.clearance(Eigen::Vector3d(nan, 0, 0)), 0.0);
}

TEST(DistanceFieldClearance, PropertiesAndInputChecks) {
  const GridGeometry grid = anisotropicGrid({3, 3, 3}, false);
  const auto field = makeDistanceFieldClearance(LabelVolume(grid, 0));
  EXPECT_DOUBLE_EQ(field->resolution(), 0.55);
  EXPECT_EQ(field->name(), "distance-field");
  // An obstacle-free image: huge but finite clearance, everywhere inside the grid.
  EXPECT_EQ(field->clearance(grid.rasFromIndex(Eigen::Vector3d(1.3, 0.2, 1.9))),
            static_cast<double>(static_cast<float>(DistanceFieldClearance::kUnboundedMm)));
  ScalarVolume distances(grid, 1.0F);
  distances.data[4] = -0.5F;
  EXPECT_THROW(DistanceFieldClearance{distances}, std::invalid_argument);
  distances.data[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(DistanceFieldClearance{distances}, std::invalid_argument);
  // Two bad voxels: the first is named, whatever the thread count.
  distances.data[4] = 1.0F;
  distances.data[7] = -1.0F;
  distances.data[25] = -2.0F;
  for (const int threads : {1, 2, 3}) {
    try {
      const DistanceFieldClearance bad(distances, threads);
      ADD_FAILURE() << "accepted negative distances";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("value -1 at voxel 7 "), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(DistanceFieldClearance(distances, -1), std::invalid_argument);
  distances.data.resize(5);
  EXPECT_THROW(DistanceFieldClearance{distances}, std::invalid_argument);
}

TEST(BruteForceClearance, NoObstacleIsInfiniteInsideAndZeroOutside) {
  const GridGeometry grid = anisotropicGrid({3, 4, 5}, true);
  const BruteForceClearance oracle{LabelVolume(grid)};
  EXPECT_TRUE(oracle.obstacleCentres().empty());
  EXPECT_EQ(oracle.clearance(grid.rasFromIndex(Eigen::Vector3d(1, 1, 1))),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(oracle.clearance(grid.rasFromIndex(Eigen::Vector3d(-1, 1, 1))), 0.0);
  EXPECT_EQ(oracle.name(), "brute-force");
}

}  // namespace
}  // namespace bullseye
