#pragma once

#include <cmath>
#include <functional>

#include "geometry/triangle_mesh.hpp"

namespace bullseye::testing {

// A regular grid of triangles over [-half, half]^2 in a local (u, v) chart mapped to
// 3D by `embed`; cells for which `keep(u, v)` is false are left out (holes).
inline TriangleMesh gridMesh(double half, double cell,
                             const std::function<Eigen::Vector3d(double, double)>& embed,
                             const std::function<bool(double, double)>& keep = nullptr) {
  TriangleMesh mesh;
  const int n = static_cast<int>(std::round(2.0 * half / cell));
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i)
      mesh.vertices.push_back(embed(-half + i * cell, -half + j * cell));
  }
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double uc = -half + (i + 0.5) * cell;
      const double vc = -half + (j + 0.5) * cell;
      if (keep && !keep(uc, vc))
        continue;
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return mesh;
}

// The plane z = 0 (normal +z), optionally with holes.
inline TriangleMesh flatWall(double half, double cell,
                             const std::function<bool(double, double)>& keep = nullptr) {
  return gridMesh(
      half, cell, [](double u, double v) { return Eigen::Vector3d(u, v, 0.0); }, keep);
}

// An airway: the cylinder y^2 + z^2 = a^2 around the x axis, normals pointing out of
// the lumen (away from the axis). The chart is (x, arc length around the axis) with
// arc 0 at the top (0, 0, a).
inline TriangleMesh airwayCylinder(double a, double half, double cell) {
  return gridMesh(half, cell, [a](double x, double arc) {
    const double phi = arc / a;
    return Eigen::Vector3d(x, a * std::sin(phi), a * std::cos(phi));
  });
}

}  // namespace bullseye::testing
