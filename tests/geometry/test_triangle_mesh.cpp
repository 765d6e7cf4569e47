#include "geometry/triangle_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>

namespace bullseye {
namespace {

// A unit square in z = 0 split into two triangles, normals +z.
TriangleMesh square() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

// A closed tetrahedron with outward normals.
TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return mesh;
}

TEST(TriangleMesh, MeasuresOfATriangle) {
  const TriangleMesh mesh = square();
  EXPECT_TRUE(mesh.normal(0).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_DOUBLE_EQ(mesh.area(0), 0.5);
  EXPECT_DOUBLE_EQ(mesh.totalArea(), 1.0);
  EXPECT_TRUE(mesh.centroid(0).isApprox(Eigen::Vector3d(2.0 / 3.0, 1.0 / 3.0, 0.0)));
  // Farthest corner from the centroid (2/3, 1/3): (0,0) at sqrt(5)/3.
  EXPECT_NEAR(mesh.enclosingRadius(0), std::sqrt(5.0) / 3.0, 1e-12);
}

TEST(TriangleMesh, AdjacencyOfAnOpenSquare) {
  const TriangleMesh mesh = square();
  const MeshAdjacency adjacency(mesh);
  EXPECT_EQ(adjacency.openEdgeCount(), 4U);
  EXPECT_EQ(adjacency.nonManifoldEdgeCount(), 0U);
  // Triangle 0's edge 2 (corners 2 -> 0) is the diagonal shared with triangle 1.
  EXPECT_EQ(adjacency.neighbours(0)[2], 1);
  EXPECT_EQ(adjacency.neighbours(1)[0], 0);
  EXPECT_TRUE(adjacency.hasOpenEdge(0));
}

TEST(TriangleMesh, ClosedTetrahedronHasNoOpenEdges) {
  const TriangleMesh mesh = tetrahedron();
  const MeshAdjacency adjacency(mesh);
  EXPECT_EQ(adjacency.openEdgeCount(), 0U);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    EXPECT_FALSE(adjacency.hasOpenEdge(t));
    // Outward: the normal points away from the interior point.
    const Eigen::Vector3d inside(0.2, 0.2, 0.2);
    EXPECT_GT(mesh.normal(t).dot(mesh.centroid(t) - inside), 0.0);
  }
}

TEST(TriangleMesh, NonManifoldEdgeIsCounted) {
  TriangleMesh mesh = square();
  mesh.vertices.push_back({0.5, 0.5, 1.0});
  mesh.triangles.push_back({0, 2, 4});  // a third triangle on the diagonal
  const MeshAdjacency adjacency(mesh);
  EXPECT_EQ(adjacency.nonManifoldEdgeCount(), 1U);
}

// Against a scan of every pair of triangles, on a grid of quads with random holes,
// duplicated triangles (non-manifold edges) and collapsed triangles (a repeated
// corner): the same neighbours, open and non-manifold edge counts.
TEST(TriangleMesh, AdjacencyMatchesAPairwiseScan) {
  std::mt19937 rng(11);
  TriangleMesh mesh;
  const int side = 14;
  for (int j = 0; j <= side; ++j)
    for (int i = 0; i <= side; ++i)
      mesh.vertices.push_back({static_cast<double>(i), static_cast<double>(j), 0.0});
  auto vertex = [&](int i, int j) { return j * (side + 1) + i; };
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const int roll = static_cast<int>(rng() % 20);
      if (roll == 0)
        continue;  // a hole
      mesh.triangles.push_back({vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)});
      mesh.triangles.push_back({vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)});
      if (roll == 1)
        mesh.triangles.push_back({vertex(i + 1, j + 1), vertex(i, j), vertex(i + 1, j)});
      if (roll == 2)
        mesh.triangles.push_back({vertex(i, j), vertex(i, j), vertex(i + 1, j)});
    }
  std::shuffle(mesh.triangles.begin(), mesh.triangles.end(), rng);
  const MeshAdjacency adjacency(mesh);

  auto edge = [&](std::size_t t, int k) {
    const int a = mesh.triangles[t][static_cast<std::size_t>(k)];
    const int b = mesh.triangles[t][static_cast<std::size_t>((k + 1) % 3)];
    return std::make_pair(std::min(a, b), std::max(a, b));
  };
  std::size_t open = 0;
  std::size_t non_manifold = 0;
  std::size_t edges_seen_twice_or_more = 0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto e = edge(t, k);
      std::vector<std::pair<std::size_t, int>> users;
      for (std::size_t u = 0; u < mesh.triangleCount(); ++u)
        for (int l = 0; l < 3; ++l)
          if (e.first != e.second && edge(u, l) == e)
            users.emplace_back(u, l);
      int expected = MeshAdjacency::kNoNeighbour;
      if (users.size() == 2)
        expected = static_cast<int>(users[0].first == t && users[0].second == k ? users[1].first
                                                                                : users[0].first);
      EXPECT_EQ(adjacency.neighbours(t)[static_cast<std::size_t>(k)], expected)
          << "triangle " << t << " edge " << k;
      // Count each edge once, at its first use.
      if (!users.empty() && users[0].first == t && users[0].second == k) {
        open += users.size() == 1 ? 1 : 0;
        non_manifold += users.size() > 2 ? 1 : 0;
        edges_seen_twice_or_more += users.size() >= 2 ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(adjacency.openEdgeCount(), open);
  EXPECT_EQ(adjacency.nonManifoldEdgeCount(), non_manifold);
  EXPECT_GT(open, 0U);
  EXPECT_GT(non_manifold, 0U);
  EXPECT_GT(edges_seen_twice_or_more, 100U);
}

TEST(TriangleMesh, ValidateRejectsBadIndices) {
  TriangleMesh mesh = square();
  EXPECT_NO_THROW(mesh.validate());
  mesh.triangles.push_back({0, 1, 9});
  EXPECT_THROW(mesh.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
