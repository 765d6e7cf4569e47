#include "geometry/triangle_mesh.hpp"

#include <gtest/gtest.h>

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

TEST(TriangleMesh, ValidateRejectsBadIndices) {
  TriangleMesh mesh = square();
  EXPECT_NO_THROW(mesh.validate());
  mesh.triangles.push_back({0, 1, 9});
  EXPECT_THROW(mesh.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
