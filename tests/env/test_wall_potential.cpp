#include "env/wall_potential.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "support/analytic_clearance.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

using testing::SphereClearance;

Environment environmentOf(TriangleMesh mesh, std::vector<SphereClearance::Sphere> spheres) {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(std::move(spheres));
  env.surface = std::make_shared<InsertionSurface>(std::move(mesh));
  env.needle.diameter_mm = 1.0;
  env.needle.max_length_mm = 30.0;
  env.safety_margin_mm = 0.25;
  return env;
}

// On an open wall the potential is the clearance less the needle radius and the
// margin (never negative); on a bronchus far from obstacles it is the bronchus'
// diameter.
TEST(WallPotential, IsTheClearanceLessTheNeedleCappedByTheAirwaysWidth) {
  const std::vector<SphereClearance::Sphere> spheres = {{{2.0, -1.0, 4.0}, 1.5},
                                                        {{-6.0, 5.0, 1.0}, 0.5}};
  const Environment wall = environmentOf(testing::flatWall(10.0, 1.0), spheres);
  const std::vector<double> potential = wallPotential(wall);
  ASSERT_EQ(potential.size(), wall.surface->triangleCount());
  int zero = 0;
  for (std::size_t t = 0; t < potential.size(); ++t) {
    const Eigen::Vector3d c = wall.surface->mesh().centroid(t);
    const double expected = std::max(0.0, wall.clearance->clearance(c) - 0.5 - 0.25);
    EXPECT_DOUBLE_EQ(potential[t], expected) << t;
    zero += potential[t] == 0.0 ? 1 : 0;
  }
  EXPECT_GT(zero, 0) << "the sphere at (-6, 5, 1) touches the wall's margin";

  const double a = 3.0;
  const double half = M_PI * a;
  const Environment bronchus =
      environmentOf(testing::airwayCylinder(a, half, 2.0 * half / 60.0), {});
  const double faceting = 2.0 * a * (1.0 - std::cos(M_PI / 60.0));
  for (int t : {0, 100, 2000, 3500})
    EXPECT_NEAR(trianglePotential(bronchus, t), 2.0 * a, faceting + 1e-6);
}

// The ceiling's branch and bound finds the best potential within the needle's
// length, as a brute-force scan of every triangle does.
TEST(WallPotential, TheCeilingIsTheBestReachablePotentialAsBruteForceFindsIt) {
  const std::vector<SphereClearance::Sphere> spheres = {
      {{2.0, -1.0, 4.0}, 1.5}, {{-6.0, 5.0, 3.0}, 2.0}, {{7.0, 7.0, 2.0}, 1.0}};
  const Environment env = environmentOf(testing::flatWall(10.0, 0.5), spheres);
  const std::vector<double> potential = wallPotential(env);
  EXPECT_EQ(wallPotential(env, 1), potential) << "the same on one thread as on all";
  EXPECT_EQ(wallPotential(env, 3), potential);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-25.0, 25.0);
  int reachable = 0;
  for (int n = 0; n < 40; ++n) {
    const Eigen::Vector3d target(coordinate(rng), coordinate(rng), 5.0 + coordinate(rng));
    double brute = 0.0;
    bool any = false;
    for (std::size_t t = 0; t < potential.size(); ++t) {
      if ((env.surface->mesh().centroid(t) - target).norm() <= env.needle.max_length_mm) {
        brute = any ? std::max(brute, potential[t]) : potential[t];
        any = true;
      }
    }
    const TargetCeiling ceiling = targetCeiling(env, target);
    SCOPED_TRACE(n);
    if (!any) {
      EXPECT_EQ(ceiling.triangle, -1);
      EXPECT_EQ(ceiling.ceiling_mm, 0.0);
      continue;
    }
    ++reachable;
    ASSERT_GE(ceiling.triangle, 0);
    EXPECT_EQ(ceiling.ceiling_mm, brute);
    EXPECT_EQ(potential[static_cast<std::size_t>(ceiling.triangle)], ceiling.ceiling_mm);
    EXPECT_LE(
        (env.surface->mesh().centroid(static_cast<std::size_t>(ceiling.triangle)) - target).norm(),
        env.needle.max_length_mm);
  }
  EXPECT_GT(reachable, 10);
  EXPECT_EQ(targetCeiling(env, Eigen::Vector3d(0.0, 0.0, 200.0)).triangle, -1);
}

}  // namespace
}  // namespace bullseye
