#include "geometry/triangle_mesh.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

namespace bullseye {

Eigen::Vector3d TriangleMesh::centroid(std::size_t t) const {
  return (corner(t, 0) + corner(t, 1) + corner(t, 2)) / 3.0;
}

Eigen::Vector3d TriangleMesh::normal(std::size_t t) const {
  const Eigen::Vector3d n = (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

double TriangleMesh::area(std::size_t t) const {
  return 0.5 * (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).norm();
}

double TriangleMesh::totalArea() const {
  double total = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t)
    total += area(t);
  return total;
}

double TriangleMesh::enclosingRadius(std::size_t t) const {
  const Eigen::Vector3d g = centroid(t);
  return std::max(
      {(corner(t, 0) - g).norm(), (corner(t, 1) - g).norm(), (corner(t, 2) - g).norm()});
}

void TriangleMesh::validate() const {
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    if (!vertices[v].allFinite()) {
      throw std::invalid_argument("mesh vertex " + std::to_string(v) + " is not finite");
    }
  }
  const auto count = static_cast<int>(vertices.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int index : triangles[t]) {
      if (index < 0 || index >= count) {
        std::ostringstream msg;
        msg << "mesh triangle " << t << " refers to vertex " << index << " of " << count;
        throw std::invalid_argument(msg.str());
      }
    }
  }
}

namespace {
std::uint64_t edgeKey(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32U) | lo;
}
}  // namespace

MeshAdjacency::MeshAdjacency(const TriangleMesh& mesh) {
  const std::size_t n = mesh.triangles.size();
  neighbours_.assign(n, {kNoNeighbour, kNoNeighbour, kNoNeighbour});
  // Every (edge, triangle, slot) use, sorted so that the uses of an edge are
  // neighbours in triangle order: one array and one sort, where a hash map of
  // per-edge lists made a heap allocation per edge (0.25 s on a 280k-triangle wall).
  struct EdgeUse {
    std::uint64_t key;
    int triangle;
    int slot;
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int a = tri[static_cast<std::size_t>(k)];
      const int b = tri[static_cast<std::size_t>((k + 1) % 3)];
      if (a != b)
        uses.push_back({edgeKey(a, b), static_cast<int>(t), k});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key
                          : (x.triangle != y.triangle ? x.triangle < y.triangle : x.slot < y.slot);
  });
  for (std::size_t first = 0; first < uses.size();) {
    std::size_t last = first + 1;
    while (last < uses.size() && uses[last].key == uses[first].key)
      ++last;
    if (last - first == 1) {
      ++open_edges_;
    } else if (last - first == 2) {
      const EdgeUse& u0 = uses[first];
      const EdgeUse& u1 = uses[first + 1];
      neighbours_[static_cast<std::size_t>(u0.triangle)][static_cast<std::size_t>(u0.slot)] =
          u1.triangle;
      neighbours_[static_cast<std::size_t>(u1.triangle)][static_cast<std::size_t>(u1.slot)] =
          u0.triangle;
    } else {
      ++non_manifold_edges_;
    }
    first = last;
  }
}

bool MeshAdjacency::hasOpenEdge(std::size_t triangle) const {
  const auto& n = neighbours_[triangle];
  return std::any_of(n.begin(), n.end(), [](int v) { return v == kNoNeighbour; });
}

}  // namespace bullseye
