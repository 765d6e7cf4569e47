#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "env/surface_point_sampler.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

// 2 x 2 cells of 1 mm: eight triangles of 0.5 mm^2 each.
TriangleMesh eightTriangles() {
  return testing::flatWall(1.0, 1.0);
}

std::vector<int> drawCounts(const SurfacePointSampler& sampler, int draws, std::size_t triangles) {
  Random random(3);
  std::vector<int> counts(triangles, 0);
  for (int k = 0; k < draws; ++k)
    ++counts[static_cast<std::size_t>(sampler.draw(random).triangle)];
  return counts;
}

TEST(SurfacePointSampler, WeightsScaleEachTrianglesShareAndZeroNeverDraws) {
  const TriangleMesh mesh = eightTriangles();
  ASSERT_EQ(mesh.triangleCount(), 8U);
  const SurfacePointSampler sampler(mesh, {0, 3, 5}, {1.0, 3.0, 0.0});
  EXPECT_DOUBLE_EQ(sampler.area(), 0.5 * 4.0);
  constexpr int kDraws = 40000;
  const std::vector<int> counts = drawCounts(sampler, kDraws, mesh.triangleCount());
  EXPECT_EQ(counts[5], 0) << "a zero weight is never drawn";
  // Binomial sd at n = 40000, p = 0.25: 0.0022; 0.01 is over 4 sd.
  EXPECT_NEAR(counts[0] / static_cast<double>(kDraws), 0.25, 0.01);
  EXPECT_NEAR(counts[3] / static_cast<double>(kDraws), 0.75, 0.01);
  for (std::size_t t : {1U, 2U, 4U, 6U, 7U})
    EXPECT_EQ(counts[t], 0) << "only the sampler's triangles are drawn";
}

TEST(SurfacePointSampler, WithoutWeightsItDrawsByArea) {
  const TriangleMesh mesh = eightTriangles();
  const SurfacePointSampler sampler(mesh, {1, 2});
  EXPECT_DOUBLE_EQ(sampler.area(), 1.0);
  const std::vector<int> counts = drawCounts(sampler, 20000, mesh.triangleCount());
  EXPECT_NEAR(counts[1] / 20000.0, 0.5, 0.015);
  // Every point lies on its triangle's plane, inside the wall.
  Random random(5);
  for (int k = 0; k < 100; ++k) {
    const auto s = sampler.draw(random);
    EXPECT_NEAR(s.point.z(), 0.0, 1e-12);
    EXPECT_LE(s.point.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  }
}

TEST(SurfacePointSampler, BadWeightsAreRefused) {
  const TriangleMesh mesh = eightTriangles();
  EXPECT_THROW(SurfacePointSampler(mesh, {0, 1}, {1.0}), std::invalid_argument);
  EXPECT_THROW(SurfacePointSampler(mesh, {0, 1}, {1.0, -0.5}), std::invalid_argument);
  EXPECT_THROW(SurfacePointSampler(mesh, {0}, {std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
