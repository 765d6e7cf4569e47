#include "airway_surface.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace bullseye::pipeline {
namespace {

// A solid ball of radius r (mm) at `centre` on an anisotropic, offset grid.
LabelVolume ball(double r, const Eigen::Vector3d& centre) {
  GridGeometry g;
  g.size = {70, 64, 52};
  g.spacing = {0.55, 0.62, 0.7};
  g.origin = {-20.0, -18.0, -17.0};
  LabelVolume v(g, 0);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        if ((g.rasFromIndex(Eigen::Vector3d(i, j, k)) - centre).norm() <= r)
          v.at(i, j, k) = 1;
      }
    }
  }
  return v;
}

double area(const TriangleMesh& m) {
  double a = 0.0;
  for (std::size_t t = 0; t < m.triangleCount(); ++t)
    a += m.area(t);
  return a;
}

// The ball's surface, at full resolution and contoured in 3^3 blocks: every vertex
// near the sphere (blocks sit at their centres and count by majority, so the coarse
// surface is not shifted), and the area close to 4 pi r^2.
TEST(LabelSurface, BallAtFullAndCoarseSampling) {
  const double r = 9.0;
  const Eigen::Vector3d centre(-1.3, 2.1, 0.4);
  const LabelVolume label = ball(r, centre);
  for (int step : {1, 3}) {
    LabelSurfaceOptions options;
    options.sample_step = step;
    options.target_edge_mm = 0.0;
    const TriangleMesh mesh = extractLabelSurface(label, options);
    ASSERT_GT(mesh.triangleCount(), 100U) << step;
    double worst = 0.0;
    for (const Eigen::Vector3d& p : mesh.vertices)
      worst = std::max(worst, std::abs((p - centre).norm() - r));
    EXPECT_LT(worst, 0.5 * step * 0.7 + 0.35) << "step " << step;
    EXPECT_NEAR(area(mesh), 4.0 * M_PI * r * r, 0.08 * 4.0 * M_PI * r * r) << "step " << step;
  }
}

// Blocks are inside when most of their voxels are: a tube one voxel across
// vanishes in 3^3 blocks (and shows at full resolution).
TEST(LabelSurface, CoarseSamplingDropsWhatIsThinnerThanHalfABlock) {
  GridGeometry g;
  g.size = {30, 30, 30};
  LabelVolume tube(g, 0);
  for (int k = 0; k < 30; ++k)
    tube.at(14, 16, k) = 1;
  LabelSurfaceOptions options;
  options.target_edge_mm = 0.0;
  options.smoothing_iterations = 0;
  EXPECT_GT(extractLabelSurface(tube, options).triangleCount(), 0U);
  options.sample_step = 3;
  EXPECT_EQ(extractLabelSurface(tube, options).triangleCount(), 0U);
  options.sample_step = 0;
  EXPECT_THROW(extractLabelSurface(tube, options), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye::pipeline
