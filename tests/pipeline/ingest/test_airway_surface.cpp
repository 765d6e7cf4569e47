#include "ingest/airway_surface.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "errors.hpp"
#include "geometry/mesh_refinement.hpp"
#include "ingest/surface_tools.hpp"
#include "robustness/funnel_growth.hpp"
#include "robustness/plan_evaluation.hpp"
#include "support/analytic_clearance.hpp"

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

// Meshing several label maps at once gives each exactly its own extraction, in job
// order, whatever the thread count.
TEST(LabelSurface, SurfacesExtractedTogetherAreEachTheSerialOne) {
  GridGeometry g;
  g.size = {40, 36, 30};
  g.spacing = {0.6, 0.6, 0.8};
  LabelVolume ball(g, 0);
  LabelVolume slab(g, 0);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d p = g.rasFromIndex(Eigen::Vector3d(i, j, k));
        if ((p - Eigen::Vector3d(12.0, 11.0, 12.0)).norm() < 7.0)
          ball.at(i, j, k) = 1;
        if (k > 5 && k < 20 && i > 3 && i < 30)
          slab.at(i, j, k) = 2;
      }
  LabelSurfaceOptions coarse;
  coarse.sample_step = 2;
  coarse.target_edge_mm = 2.0;
  const std::vector<LabelSurfaceJob> jobs = {{&ball, {}}, {&slab, coarse}, {&ball, coarse}};
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    const std::vector<TriangleMesh> meshes = extractLabelSurfaces(jobs, threads);
    ASSERT_EQ(meshes.size(), jobs.size());
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const TriangleMesh serial = extractLabelSurface(*jobs[i].label, jobs[i].options);
      EXPECT_GT(serial.triangleCount(), 0U);
      EXPECT_EQ(meshes[i].vertices, serial.vertices);
      EXPECT_EQ(meshes[i].triangles, serial.triangles);
    }
  }
  const LabelVolume empty(g, 0);
  EXPECT_THROW(extractLabelSurfaces({{&ball, {}}, {&empty, {}}}, 2), InputError);
}

// Each undirected edge of `mesh` and how many triangles use it, and whether any
// directed edge is used twice (two neighbours wound against each other).
struct EdgeUse {
  std::map<std::pair<int, int>, int> uses;
  bool consistent = true;
};
EdgeUse edgeUse(const TriangleMesh& mesh) {
  EdgeUse e;
  std::set<std::pair<int, int>> directed;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k];
      const int b = t[(k + 1) % 3];
      ++e.uses[{std::min(a, b), std::max(a, b)}];
      if (!directed.insert({a, b}).second)
        e.consistent = false;
    }
  }
  return e;
}

double enclosedVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += m.vertices[static_cast<std::size_t>(t[0])].dot(
             m.vertices[static_cast<std::size_t>(t[1])].cross(
                 m.vertices[static_cast<std::size_t>(t[2])])) /
         6.0;
  return std::abs(v);
}

// A view mesh built in slabs (smoothed and decimated piece by piece on the threads)
// is one closed, consistently wound surface, its cut planes welded: every edge has
// exactly two triangles. It keeps the ellipsoid's volume and the whole mesh's area,
// and it is the same for every thread count.
TEST(LabelSurface, SlabsMeetWithoutACrack) {
  GridGeometry grid;
  grid.size = {40, 40, 70};
  grid.spacing = {0.55, 0.62, 0.7};
  grid.origin = {-11.0, -12.4, -24.5};
  const Eigen::Vector3d axes(8.0, 7.0, 20.0);
  LabelVolume label(grid, 0);
  for (int k = 0; k < grid.size.z(); ++k)
    for (int j = 0; j < grid.size.y(); ++j)
      for (int i = 0; i < grid.size.x(); ++i)
        if (grid.rasFromIndex(Eigen::Vector3d(i, j, k)).cwiseQuotient(axes).squaredNorm() <= 1.0)
          label.at(i, j, k) = 1;
  const double volume = 4.0 / 3.0 * M_PI * axes.prod();
  LabelSurfaceOptions whole_options;
  whole_options.target_edge_mm = 1.0;
  const TriangleMesh whole = extractLabelSurface(label, whole_options);
  EXPECT_NEAR(enclosedVolume(whole), volume, 0.04 * volume);
  // The ellipsoid is 57 voxels tall: up to 3 slabs of 16 or more layers.
  std::vector<TriangleMesh> by_slabs;
  for (int slabs : {2, 3, 7}) {
    SCOPED_TRACE(slabs);
    LabelSurfaceOptions options = whole_options;
    options.slabs = slabs;
    const TriangleMesh mesh = extractLabelSurface(label, options);
    const EdgeUse use = edgeUse(mesh);
    int open_or_non_manifold = 0;
    for (const auto& [edge, count] : use.uses)
      open_or_non_manifold += count != 2;
    EXPECT_EQ(open_or_non_manifold, 0);
    EXPECT_TRUE(use.consistent);
    EXPECT_NEAR(area(mesh), area(whole), 0.03 * area(whole));
    EXPECT_NEAR(enclosedVolume(mesh), volume, 0.04 * volume);
    EXPECT_NE(mesh.vertices, whole.vertices);  // it was cut
    for (int threads : {1, 2, 3}) {
      const TriangleMesh threaded =
          std::move(extractLabelSurfaces({{&label, options}}, threads).front());
      EXPECT_EQ(threaded.vertices, mesh.vertices) << threads;
      EXPECT_EQ(threaded.triangles, mesh.triangles) << threads;
    }
    by_slabs.push_back(mesh);
  }
  EXPECT_NE(by_slabs[0].vertices, by_slabs[1].vertices);
  EXPECT_EQ(by_slabs[1].vertices, by_slabs[2].vertices);  // 7 asked, 3 fit
  // A map too thin for slabs is meshed whole.
  GridGeometry g;
  g.size = {20, 20, 3};
  LabelVolume sheet(g, 0);
  for (int j = 5; j < 15; ++j)
    for (int i = 5; i < 15; ++i)
      sheet.at(i, j, 1) = 1;
  LabelSurfaceOptions many;
  many.slabs = 8;
  many.target_edge_mm = 0.0;
  LabelSurfaceOptions one = many;
  one.slabs = 1;
  EXPECT_EQ(extractLabelSurface(sheet, many).vertices, extractLabelSurface(sheet, one).vertices);
  many.slabs = 0;
  EXPECT_THROW(extractLabelSurface(sheet, many), std::invalid_argument);
}

// A map that holds two structures as bits meshes each as if it were alone; a poll
// that throws stops the meshing before the next slab.
TEST(LabelSurface, BitsSelectAStructureAndAPollStopsTheRest) {
  GridGeometry grid;
  grid.size = {24, 24, 60};
  grid.spacing = {0.6, 0.6, 0.7};
  LabelVolume ball(grid, 0);
  LabelVolume rod(grid, 0);
  LabelVolume both(grid, 0);
  const Eigen::Vector3d centre(7.0, 7.0, 20.0);
  for (int k = 0; k < grid.size.z(); ++k)
    for (int j = 0; j < grid.size.y(); ++j)
      for (int i = 0; i < grid.size.x(); ++i) {
        const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        const bool in_ball = (p - centre).norm() <= 5.0;
        const bool in_rod = std::hypot(p.x() - 7.0, p.y() - 7.0) <= 2.0 && p.z() > 3.0;
        ball.at(i, j, k) = in_ball ? 1 : 0;
        rod.at(i, j, k) = in_rod ? 9 : 0;
        both.at(i, j, k) = static_cast<std::uint8_t>((in_ball ? 1 : 0) | (in_rod ? 4 : 0));
      }
  LabelSurfaceOptions options;
  options.target_edge_mm = 0.8;
  options.slabs = 2;
  for (const auto& [alone, bits] : {std::pair{&ball, std::uint8_t{1}}, {&rod, std::uint8_t{4}}}) {
    LabelSurfaceOptions selected = options;
    selected.label_bits = bits;
    const TriangleMesh expected = extractLabelSurface(*alone, options);
    const TriangleMesh mesh = extractLabelSurface(both, selected);
    EXPECT_EQ(mesh.vertices, expected.vertices) << int(bits);
    EXPECT_EQ(mesh.triangles, expected.triangles) << int(bits);
  }
  LabelSurfaceOptions none = options;
  none.label_bits = 2;
  EXPECT_THROW(extractLabelSurface(both, none), InputError);

  struct Stop {};
  int polls = 0;
  const auto poll = [&polls] {
    if (++polls == 3)
      throw Stop();
  };
  LabelSurfaceOptions rod_bits = options;
  rod_bits.label_bits = 4;
  // Two masks, then the first slab: the third poll stops it.
  EXPECT_THROW(extractLabelSurfaces({{&both, options}, {&both, rod_bits}}, 1, poll), Stop);
  EXPECT_EQ(polls, 3);
  polls = -100;
  EXPECT_EQ(extractLabelSurfaces({{&both, rod_bits}}, 2, poll).front().vertices,
            extractLabelSurface(rod, options).vertices);
}

// R must not depend on the tessellation, with bullseye's own mesh too: the wall of a
// 100 x 100 mm airway block (0.5 mm voxels) through flying edges, smoothing,
// decimation, orientation and the builder's edge cap, crossed perpendicularly by a
// straight plan of 50.25 mm in free space, gives R = d(L) = 13.54 mm (less at most
// 0.5 mm). Decimation of this flat wall used to take over a minute (quadric
// decimation) and leave slivers up to 88 mm long that emptied U.
TEST(LabelSurface, FlatAirwayWallGivesTheFunnelRadius) {
  GridGeometry g;
  g.size = {200, 200, 30};
  g.spacing = {0.5, 0.5, 0.5};
  g.origin = {-49.75, -49.75, -10.0};
  LabelVolume lumen(g, 0);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i)
        lumen.at(i, j, k) = 1;
  const double wall_z = g.origin.z() + 19.5 * g.spacing.z();
  TriangleMesh mesh = extractLabelSurface(lumen);
  const OrientationResult orientation = orientOutOfLumen(mesh, lumen, 0.6);
  EXPECT_GT(orientation.outward_fraction, 0.99);
  mesh = subdivideLongEdges(std::move(mesh), 2.0 * g.spacing.minCoeff());
  Environment env;
  env.clearance = std::make_shared<testing::SphereClearance>(
      std::vector<testing::SphereClearance::Sphere>{}, 0.5);
  env.surface = std::make_shared<InsertionSurface>(std::move(mesh));
  Plan plan;
  plan.append(Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, -0.2, wall_z)), kStraight,
                  50.25, 0.0});
  const PlanEvaluation e = evaluatePlan(plan, env);
  const double expected = straightFunnelRadius(50.25, 100.0);
  std::printf("  flat airway wall: %zu triangles, R %.3f mm (d(L) %.3f)\n",
              env.surface->triangleCount(), e.radius.radius_mm, expected);
  EXPECT_GE(e.radius.radius_mm, expected - 0.5);
  EXPECT_LE(e.radius.radius_mm, expected + 0.1);
}

}  // namespace
}  // namespace bullseye::pipeline
