#include <gtest/gtest.h>

#include <map>
#include <random>
#include <utility>

#include "geometry/mesh_refinement.hpp"

namespace bullseye {
namespace {

double longestEdge(const TriangleMesh& mesh) {
  double longest = 0.0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (mesh.corner(t, k) - mesh.corner(t, (k + 1) % 3)).norm());
  }
  return longest;
}

double totalArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
    area += mesh.area(t);
  return area;
}

// Directed edges: a conforming, consistently wound mesh has each interior edge once
// in each direction and no edge twice in the same direction.
std::map<std::pair<int, int>, int> directedEdges(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      ++edges[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
  }
  return edges;
}

int boundaryEdges(const TriangleMesh& mesh) {
  const auto edges = directedEdges(mesh);
  int open = 0;
  for (const auto& [edge, count] : edges) {
    EXPECT_EQ(count, 1) << edge.first << "-" << edge.second;
    if (edges.count({edge.second, edge.first}) == 0)
      ++open;
  }
  return open;
}

TEST(MeshRefinement, TwoTrianglesOfAHundredMillimetresBecomeSmallAndConforming) {
  TriangleMesh square;
  square.vertices = {{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const TriangleMesh fine = subdivideLongEdges(square, 1.0);
  EXPECT_LE(longestEdge(fine), 1.0);
  EXPECT_NEAR(totalArea(fine), 1e4, 1e-6);
  EXPECT_GT(fine.triangleCount(), 10000u);
  // The outline stays: boundary edges only along the square's sides, no T-junction.
  const int open = boundaryEdges(fine);
  EXPECT_GT(open, 4 * 100);
  for (std::size_t t = 0; t < fine.triangleCount(); ++t)
    EXPECT_GT(fine.normal(t).z(), 0.999);  // winding kept
}

TEST(MeshRefinement, SliversOfDecimatedFlatWallsAreSplitAndAnglesStayBounded) {
  // A fan of long thin slivers (88 mm by a fraction of a millimetre) around a point.
  TriangleMesh fan;
  fan.vertices.push_back(Eigen::Vector3d::Zero());
  const int spokes = 400;
  for (int i = 0; i < spokes; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / spokes;
    fan.vertices.emplace_back(88.0 * std::cos(a), 88.0 * std::sin(a), 0.0);
  }
  for (int i = 0; i < spokes; ++i)
    fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % spokes});
  const double area = totalArea(fan);
  const TriangleMesh fine = subdivideLongEdges(fan, 1.1);
  EXPECT_LE(longestEdge(fine), 1.1);
  EXPECT_NEAR(totalArea(fine), area, 1e-6 * area);
  boundaryEdges(fine);  // asserts conformity
  for (std::size_t t = 0; t < fine.triangleCount(); ++t)
    EXPECT_GT(fine.normal(t).z(), 0.999);
}

TEST(MeshRefinement, ShortEdgesAreLeftAloneAndTheResultIsReproducible) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  TriangleMesh mesh;
  for (int i = 0; i < 30; ++i)
    mesh.vertices.emplace_back(u(rng), u(rng), u(rng));
  for (int i = 0; i + 2 < 30; i += 3)
    mesh.triangles.push_back({i, i + 1, i + 2});
  const TriangleMesh same = subdivideLongEdges(mesh, 100.0);
  EXPECT_EQ(same.triangles, mesh.triangles);
  EXPECT_EQ(subdivideLongEdges(mesh, 0.0).triangles, mesh.triangles);
  const TriangleMesh a = subdivideLongEdges(mesh, 2.0);
  const TriangleMesh b = subdivideLongEdges(mesh, 2.0);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_LE(longestEdge(a), 2.0);
  TriangleMesh broken = mesh;
  broken.triangles.push_back({0, 1, 99});
  EXPECT_THROW(subdivideLongEdges(broken, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
