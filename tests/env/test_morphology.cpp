#include "env/morphology.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "env_fixtures.hpp"

namespace bullseye {
namespace {

using test::anisotropicGrid;
using test::blobMask;
using test::randomMask;

// The definition, voxel by voxel: erode (every voxel centre within r inside the
// mask; beyond the grid does not count), then dilate by the same ball.
LabelVolume bruteForceOpening(const LabelVolume& mask, double r) {
  const GridGeometry& g = mask.grid;
  auto withinBall = [&](int i, int j, int k, auto&& visit) {
    const Eigen::Vector3i reach =
        (Eigen::Vector3d::Constant(r).cwiseQuotient(g.spacing)).array().floor().cast<int>();
    for (int c = -reach.z(); c <= reach.z(); ++c) {
      for (int b = -reach.y(); b <= reach.y(); ++b) {
        for (int a = -reach.x(); a <= reach.x(); ++a) {
          if (!g.inBounds(i + a, j + b, k + c))
            continue;
          if (g.spacing.cwiseProduct(Eigen::Vector3d(a, b, c)).norm() <= r)
            visit(i + a, j + b, k + c);
        }
      }
    }
  };
  LabelVolume eroded(g, 0);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        if (mask.at(i, j, k) == 0)
          continue;
        bool inside = true;
        withinBall(i, j, k, [&](int x, int y, int z) { inside = inside && mask.at(x, y, z) != 0; });
        eroded.at(i, j, k) = inside ? 1 : 0;
      }
    }
  }
  LabelVolume opened(g, 0);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        if (eroded.at(i, j, k) != 0)
          withinBall(i, j, k, [&](int x, int y, int z) { opened.at(x, y, z) = 1; });
      }
    }
  }
  return opened;
}

std::size_t count(const LabelVolume& v) {
  std::size_t n = 0;
  for (auto x : v.data)
    n += x != 0 ? 1 : 0;
  return n;
}

TEST(OpenWithBall, MatchesTheDefinitionOnRandomMasks) {
  // Radii chosen away from lattice distances, so float rounding cannot decide.
  for (double r : {0.43, 0.81, 1.23, 1.97}) {
    for (unsigned seed : {1u, 2u}) {
      const LabelVolume blobs = blobMask(anisotropicGrid({21, 18, 15}, seed == 2), 6, seed);
      EXPECT_EQ(openWithBall(blobs, r, 1).data, bruteForceOpening(blobs, r).data) << r;
      const LabelVolume noise = randomMask(anisotropicGrid({12, 11, 10}, false), 0.7, seed);
      EXPECT_EQ(openWithBall(noise, r, 1).data, bruteForceOpening(noise, r).data) << r;
    }
  }
}

// Two straight tubes along k, 1.6 and 5 mm across: opening for a 3 mm diameter
// removes the thin one and keeps (almost all of) the thick one.
TEST(OpenWithBall, RemovesTubesThinnerThanTheBall) {
  GridGeometry g = anisotropicGrid({60, 40, 30}, false);
  LabelVolume tubes(g, 0);
  const Eigen::Vector2d thin(8.0, 12.0);  // mm, in the i-j plane
  const Eigen::Vector2d thick(22.0, 12.0);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector2d p(i * g.spacing.x(), j * g.spacing.y());
        if ((p - thin).norm() <= 0.8 || (p - thick).norm() <= 2.5)
          tubes.at(i, j, k) = 1;
      }
    }
  }
  const LabelVolume opened = openWithBall(tubes, 1.5);
  std::size_t thin_left = 0, thick_left = 0, thick_total = 0;
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector2d p(i * g.spacing.x(), j * g.spacing.y());
        EXPECT_FALSE(opened.at(i, j, k) != 0 && tubes.at(i, j, k) == 0) << "grew";
        if ((p - thin).norm() <= 0.8)
          thin_left += opened.at(i, j, k);
        if ((p - thick).norm() <= 2.5) {
          ++thick_total;
          thick_left += opened.at(i, j, k);
        }
      }
    }
  }
  EXPECT_EQ(thin_left, 0U);
  EXPECT_GT(static_cast<double>(thick_left), 0.9 * static_cast<double>(thick_total));
}

TEST(OpenWithBall, ZeroRadiusKeepsTheMaskAndTheResultIsThreadIndependent) {
  const LabelVolume blobs = blobMask(anisotropicGrid({30, 25, 20}, true), 8, 4);
  EXPECT_EQ(count(openWithBall(blobs, 0.0)), count(blobs));
  EXPECT_EQ(openWithBall(blobs, 1.1, 1).data, openWithBall(blobs, 1.1, 3).data);
  EXPECT_THROW(openWithBall(blobs, -1.0), std::invalid_argument);
  EXPECT_THROW(openWithBall(blobs, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
