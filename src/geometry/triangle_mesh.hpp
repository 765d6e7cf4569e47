#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace bullseye {

// An indexed triangle mesh in RAS millimetres. Triangles wind counter-clockwise
// seen from the side their normal points to; for the insertion surface that side is
// the parenchyma (out of the airway lumen).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;

  std::size_t triangleCount() const { return triangles.size(); }
  Eigen::Vector3d corner(std::size_t triangle, int k) const {
    return vertices[static_cast<std::size_t>(triangles[triangle][static_cast<std::size_t>(k)])];
  }
  Eigen::Vector3d centroid(std::size_t triangle) const;
  // Unit normal from the winding; zero for a degenerate triangle.
  Eigen::Vector3d normal(std::size_t triangle) const;
  double area(std::size_t triangle) const;
  double totalArea() const;
  // Radius of the smallest circle centred at the centroid that covers the triangle.
  double enclosingRadius(std::size_t triangle) const;

  // Throws std::invalid_argument for out-of-range indices or non-finite vertices.
  void validate() const;
};

// Edge-adjacency of a mesh, for breadth-first search over its surface. Each
// triangle has up to three neighbours across its edges (k joins corners k, k+1);
// an edge used by one triangle only is open (kNoNeighbour). An edge shared by more
// than two triangles is non-manifold: its triangles are left unconnected across it.
class MeshAdjacency {
 public:
  static constexpr int kNoNeighbour = -1;

  explicit MeshAdjacency(const TriangleMesh& mesh);

  const std::array<int, 3>& neighbours(std::size_t triangle) const { return neighbours_[triangle]; }
  bool hasOpenEdge(std::size_t triangle) const;
  std::size_t openEdgeCount() const { return open_edges_; }
  std::size_t nonManifoldEdgeCount() const { return non_manifold_edges_; }

 private:
  std::vector<std::array<int, 3>> neighbours_;
  std::size_t open_edges_ = 0;
  std::size_t non_manifold_edges_ = 0;
};

}  // namespace bullseye
