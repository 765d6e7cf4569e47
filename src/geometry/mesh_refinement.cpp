#include "geometry/mesh_refinement.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace bullseye {

namespace {

std::uint64_t edgeKey(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(a < b ? a : b);
  const auto hi = static_cast<std::uint32_t>(a < b ? b : a);
  return (static_cast<std::uint64_t>(hi) << 32) | lo;
}

// Index k of the longest edge (corner k -> corner k+1); ties go to the lowest k.
int longestEdge(const TriangleMesh& mesh, const std::array<int, 3>& t) {
  int best = 0;
  double best_length = -1.0;
  for (int k = 0; k < 3; ++k) {
    const double length =
        (mesh.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] -
         mesh.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])])
            .squaredNorm();
    if (length > best_length) {
      best_length = length;
      best = k;
    }
  }
  return best;
}

}  // namespace

TriangleMesh subdivideLongEdges(TriangleMesh mesh, double max_edge_mm) {
  if (!(max_edge_mm > 0.0))
    return mesh;
  const std::size_t vertex_count = mesh.vertices.size();
  for (const auto& t : mesh.triangles) {
    for (int v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= vertex_count)
        throw std::invalid_argument("mesh triangle refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(vertex_count));
    }
  }
  const double limit2 = max_edge_mm * max_edge_mm;
  for (;;) {
    // Edges to split, mapped to their midpoint vertex (-1 until created).
    std::unordered_map<std::uint64_t, int> marked;
    std::vector<int> longest(mesh.triangles.size());
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      const auto& t = mesh.triangles[i];
      longest[i] = longestEdge(mesh, t);
      const int a = t[static_cast<std::size_t>(longest[i])];
      const int b = t[static_cast<std::size_t>((longest[i] + 1) % 3)];
      if ((mesh.vertices[static_cast<std::size_t>(a)] - mesh.vertices[static_cast<std::size_t>(b)])
              .squaredNorm() > limit2)
        marked.emplace(edgeKey(a, b), -1);
    }
    if (marked.empty())
      return mesh;
    // Closure: a triangle with any marked edge has its longest edge marked too.
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const auto& t = mesh.triangles[i];
        bool any = false;
        for (int k = 0; k < 3 && !any; ++k)
          any = marked.count(edgeKey(t[static_cast<std::size_t>(k)],
                                     t[static_cast<std::size_t>((k + 1) % 3)])) != 0;
        if (!any)
          continue;
        const std::uint64_t key = edgeKey(t[static_cast<std::size_t>(longest[i])],
                                          t[static_cast<std::size_t>((longest[i] + 1) % 3)]);
        if (marked.emplace(key, -1).second)
          changed = true;
      }
    }
    // Midpoints, created in triangle order so the result is reproducible.
    const auto midpoint = [&](int a, int b) {
      const auto it = marked.find(edgeKey(a, b));
      if (it == marked.end())
        return -1;
      if (it->second < 0) {
        it->second = static_cast<int>(mesh.vertices.size());
        mesh.vertices.push_back(0.5 * (mesh.vertices[static_cast<std::size_t>(a)] +
                                       mesh.vertices[static_cast<std::size_t>(b)]));
      }
      return it->second;
    };
    std::vector<std::array<int, 3>> refined;
    refined.reserve(mesh.triangles.size() * 2);
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      const auto& t = mesh.triangles[i];
      const auto k = static_cast<std::size_t>(longest[i]);
      // (a, b) the longest edge, c opposite: the winding a -> b -> c is the triangle's.
      const int a = t[k];
      const int b = t[(k + 1) % 3];
      const int c = t[(k + 2) % 3];
      const int m = midpoint(a, b);
      if (m < 0) {
        refined.push_back(t);
        continue;
      }
      const int on_bc = midpoint(b, c);
      const int on_ca = midpoint(c, a);
      if (on_ca < 0) {
        refined.push_back({a, m, c});
      } else {
        refined.push_back({a, m, on_ca});
        refined.push_back({m, c, on_ca});
      }
      if (on_bc < 0) {
        refined.push_back({m, b, c});
      } else {
        refined.push_back({m, b, on_bc});
        refined.push_back({m, on_bc, c});
      }
    }
    mesh.triangles = std::move(refined);
  }
}

}  // namespace bullseye
