#include "env/airway_tree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

#include "env/grid_index_map.hpp"
#include "geometry/random.hpp"

namespace bullseye {
namespace {

struct Tube {
  Eigen::Vector3d a, b;
  double radius;
  int generation;
};

double segmentDistance(const Eigen::Vector3d& p, const Tube& t) {
  const Eigen::Vector3d ab = t.b - t.a;
  const double u = std::clamp((p - t.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (t.a + u * ab - p).norm();
}

// A trachea down z from the top of the grid (cut by it), two main bronchi, four
// lobar ones: generations 0, 1, 2 with known radii; a 2 mm bud on one main bronchus
// (a spur, not a generation); a loose blob of lumen beside the tree.
struct SyntheticTree {
  GridGeometry grid;
  std::vector<Tube> tubes;
  LabelVolume lumen;
  SyntheticTree() {
    grid.size = Eigen::Vector3i(120, 60, 140);
    grid.spacing = Eigen::Vector3d(0.5, 0.5, 0.5);
    grid.origin = Eigen::Vector3d(-30.0, -15.0, -50.0);
    const Eigen::Vector3d carina(0.0, 0.0, 0.0);
    tubes.push_back({Eigen::Vector3d(0.0, 0.0, 25.0), carina, 4.0, 0});  // beyond the top
    for (int side : {-1, 1}) {
      const Eigen::Vector3d split(side * 12.0, 0.0, -12.0);
      tubes.push_back({carina, split, 3.0, 1});
      tubes.push_back({split, split + Eigen::Vector3d(side * 12.0, 0.0, -10.0), 2.0, 2});
      tubes.push_back({split, split + Eigen::Vector3d(side * 2.0, 0.0, -20.0), 2.0, 2});
    }
    lumen = LabelVolume(grid, 0);
    for (int k = 0; k < grid.size.z(); ++k)
      for (int j = 0; j < grid.size.y(); ++j)
        for (int i = 0; i < grid.size.x(); ++i) {
          const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(i, j, k));
          bool inside = (p - Eigen::Vector3d(20.0, 0.0, 15.0)).norm() <= 2.0;  // the blob
          for (const Tube& t : tubes)
            inside = inside || segmentDistance(p, t) <= t.radius;
          // The bud: 2 mm out of the left main bronchus's middle.
          inside = inside || segmentDistance(p, {Eigen::Vector3d(-6.0, 0.0, -6.0),
                                                 Eigen::Vector3d(-6.0, 5.0, -6.0), 1.0, 1}) <= 1.0;
          lumen.at(i, j, k) = inside ? 1 : 0;
        }
  }
  // The tube whose axis lies nearest p.
  const Tube& nearest(const Eigen::Vector3d& p) const {
    return *std::min_element(tubes.begin(), tubes.end(), [&](const Tube& a, const Tube& b) {
      return segmentDistance(p, a) < segmentDistance(p, b);
    });
  }
};

TEST(AirwayTree, TracesGenerationsRadiiAndLengthsOfAKnownTree) {
  const SyntheticTree s;
  const AirwayTree tree = extractAirwayTree(s.lumen);
  ASSERT_EQ(tree.branches.size(), 7u) << "trachea, two main and four lobar bronchi; no bud";
  EXPECT_EQ(tree.maxGeneration(), 2);
  EXPECT_GT(tree.disconnected_voxels, 100u) << "the blob";
  std::multiset<int> generations;
  for (const AirwayBranch& b : tree.branches)
    generations.insert(b.generation);
  EXPECT_EQ(generations, (std::multiset<int>{0, 1, 1, 2, 2, 2, 2}));
  const GridIndexMap map(tree.grid);
  for (const AirwayNode& n : tree.nodes) {
    // Inside the lumen, on the axis of its tube within a voxel, with its radius.
    const Eigen::Vector3i v = GridIndexMap::nearestVoxel(map.indexFromRas(n.ras));
    ASSERT_TRUE(tree.grid.inBounds(v.x(), v.y(), v.z()));
    const Tube& t = s.nearest(n.ras);
    const double off_axis = segmentDistance(n.ras, t);
    // Where the front spans two branches (a fork) or a spur, its piece's centroid lies
    // between their axes.
    bool blurred = (n.ras - Eigen::Vector3d(-6.0, 0.0, -6.0)).norm() < 8.0 ||     // the bud
                   (t.generation == 2 && (n.ras - t.b).norm() < 2.0 * t.radius);  // an end
    for (const Eigen::Vector3d& fork :
         {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(-12.0, 0.0, -12.0),
          Eigen::Vector3d(12.0, 0.0, -12.0)})
      blurred = blurred || (n.ras - fork).norm() < 8.0;
    if (blurred)
      continue;
    EXPECT_LT(off_axis, 0.75) << n.ras.transpose();
    EXPECT_NEAR(n.radius_mm, t.radius, 0.6) << n.ras.transpose();
    EXPECT_EQ(tree.branches[static_cast<std::size_t>(n.branch)].generation, t.generation)
        << n.ras.transpose();
  }
  // Each lobar branch's length along the front: its tube's length and rounded end, less
  // up to the fork's blur (the front splits past the fork's centre).
  for (const AirwayBranch& b : tree.branches) {
    if (b.generation != 2)
      continue;
    const Tube& t = s.nearest(tree.nodes[static_cast<std::size_t>(b.nodes.back())].ras);
    const double tube = (t.b - t.a).norm() + t.radius;
    EXPECT_LE(b.length_mm, tube + 1.0);
    EXPECT_GE(b.length_mm, tube - 2.0 * 3.0 - 1.0) << "less than the parent's diameter short";
    EXPECT_NEAR(b.min_radius_mm, t.radius, 0.6);
  }
  // Every traced lumen voxel knows its node, and a point names the nearest one.
  EXPECT_EQ(tree.lumen_voxels.size(), tree.lumen_nodes.size());
  EXPECT_TRUE(std::is_sorted(tree.lumen_voxels.begin(), tree.lumen_voxels.end()));
  const int deep = tree.nodeNear(Eigen::Vector3d(22.0, 0.0, -21.0), 2.0);
  ASSERT_GE(deep, 0);
  EXPECT_EQ(
      tree.branches[static_cast<std::size_t>(tree.nodes[static_cast<std::size_t>(deep)].branch)]
          .generation,
      2);
  EXPECT_EQ(tree.nodeNear(Eigen::Vector3d(25.0, 10.0, 20.0), 1.0), -1);
}

TEST(AirwayTree, ParentsComeFirstAndEveryPathFallsBackToTheTrachea) {
  const SyntheticTree s;
  const AirwayTree tree = extractAirwayTree(s.lumen);
  for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
    const int parent = tree.nodes[n].parent;
    if (parent < 0) {
      EXPECT_EQ(tree.nodes[n].branch, 0);
      continue;
    }
    EXPECT_LT(static_cast<std::size_t>(parent), n);
    EXPECT_LT(tree.nodes[static_cast<std::size_t>(parent)].path_mm, tree.nodes[n].path_mm);
  }
  for (std::size_t b = 1; b < tree.branches.size(); ++b) {
    const int parent = tree.branches[b].parent;
    ASSERT_GE(parent, 0);
    EXPECT_EQ(tree.branches[b].generation,
              tree.branches[static_cast<std::size_t>(parent)].generation + 1);
  }
}

// nodeNear searches boxes that grow until nothing outside can be nearer: the same node
// as a scan of every traced voxel, for points in the lumen, on its walls and beside it.
TEST(AirwayTree, NodeNearIsTheBruteForceNearest) {
  const SyntheticTree s;
  const AirwayTree tree = extractAirwayTree(s.lumen);
  Random random(17);
  const Eigen::Vector3d lo = tree.grid.rasFromIndex(Eigen::Vector3d::Zero());
  const Eigen::Vector3d hi =
      tree.grid.rasFromIndex((tree.grid.size - Eigen::Vector3i::Ones()).cast<double>());
  for (int k = 0; k < 400; ++k) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a)
      p[a] = random.uniform(std::min(lo[a], hi[a]) - 2.0, std::max(lo[a], hi[a]) + 2.0);
    for (double max_mm : {0.4, 3.0, 8.0}) {
      // Distances as nodeNear measures them, in index space scaled by the spacing, and
      // ties to the lower voxel index as its scan breaks them.
      const Eigen::Vector3d centre = GridIndexMap(tree.grid).indexFromRas(p);
      int expected = -1;
      double best = max_mm * max_mm;
      for (std::size_t v = 0; v < tree.lumen_voxels.size(); ++v) {
        const std::size_t index = tree.lumen_voxels[v];
        const auto nx = static_cast<std::size_t>(tree.grid.size.x());
        const auto ny = static_cast<std::size_t>(tree.grid.size.y());
        const Eigen::Vector3d ijk(static_cast<double>(index % nx),
                                  static_cast<double>((index / nx) % ny),
                                  static_cast<double>(index / (nx * ny)));
        const double squared = (ijk - centre).cwiseProduct(tree.grid.spacing).squaredNorm();
        if (squared <= best && (expected < 0 || squared < best)) {
          best = squared;
          expected = tree.lumen_nodes[v];
        }
      }
      EXPECT_EQ(tree.nodeNear(p, max_mm), expected) << p.transpose() << " within " << max_mm;
    }
  }
}

TEST(AirwayTree, RefusesAnEmptyMap) {
  GridGeometry g;
  g.size = Eigen::Vector3i(4, 4, 4);
  EXPECT_THROW(extractAirwayTree(LabelVolume(g, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye

#include "env/airway_route.hpp"

namespace bullseye {
namespace {

// The route to the wall of the right lower lobar bronchus: three branches deep, its
// length the centreline's, the lobar lumen the narrowest, arriving along the lobar
// tube, the tightest bend at the forks.
TEST(AirwayRoute, FollowsTheCentrelineToTheExitPoint) {
  const SyntheticTree s;
  const AirwayTree tree = extractAirwayTree(s.lumen);
  const Tube& lobar = s.tubes[3];  // split (12, 0, -12) to (24, 0, -22)
  const Eigen::Vector3d axis = (lobar.b - lobar.a).normalized();
  const Eigen::Vector3d on_axis = lobar.a + 0.7 * (lobar.b - lobar.a);
  const Eigen::Vector3d exit = on_axis + lobar.radius * Eigen::Vector3d::UnitY();  // on its wall
  const AirwayRoute route = routeTo(tree, exit);
  ASSERT_TRUE(route.found);
  EXPECT_EQ(route.generation, 2);
  ASSERT_GE(route.path.size(), 3u);
  EXPECT_EQ(tree.nodes[static_cast<std::size_t>(route.path.front())].parent, -1);
  // The polyline: from the top of the grid (z 19.75) down the trachea, the main and the
  // lobar bronchus to the exit's node.
  double polyline = 0.0;
  for (std::size_t k = 1; k < route.path.size(); ++k)
    polyline += (tree.nodes[static_cast<std::size_t>(route.path[k])].ras -
                 tree.nodes[static_cast<std::size_t>(route.path[k - 1])].ras)
                    .norm();
  EXPECT_NEAR(route.length_mm, polyline, 1e-9);
  const double centreline =
      (19.75 - 0.0) + (s.tubes[1].b - s.tubes[1].a).norm() + (on_axis - lobar.a).norm();
  EXPECT_NEAR(route.length_mm, centreline, 0.08 * centreline)
      << "the nodes wander off the axis at the forks";
  EXPECT_LT(route.exit_offset_mm, lobar.radius + 1.0);
  EXPECT_NEAR(route.narrowest_radius_mm, lobar.radius, 0.6);
  EXPECT_GT(route.arrival_direction.dot(axis), std::cos(0.3))
      << route.arrival_direction.transpose();
  EXPECT_TRUE(std::isfinite(route.tightest_bend_radius_mm));
  EXPECT_GT(route.tightest_bend_radius_mm, 3.0);
  // Generations never fall along the way.
  int generation = 0;
  for (int n : route.path) {
    const int g =
        tree.branches[static_cast<std::size_t>(tree.nodes[static_cast<std::size_t>(n)].branch)]
            .generation;
    EXPECT_GE(g, generation);
    generation = g;
  }
  // No lumen near: no route.
  EXPECT_FALSE(routeTo(tree, Eigen::Vector3d(-25.0, 12.0, -40.0)).found);
}

}  // namespace
}  // namespace bullseye
