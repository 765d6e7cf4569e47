#include "ingest/surface_tools.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace bullseye::pipeline {

bool insideMask(const LabelVolume& mask, const Eigen::Vector3d& ras) {
  const Eigen::Vector3d ijk = mask.grid.indexFromRas(ras);
  const int i = static_cast<int>(std::lround(ijk.x()));
  const int j = static_cast<int>(std::lround(ijk.y()));
  const int k = static_cast<int>(std::lround(ijk.z()));
  return mask.grid.inBounds(i, j, k) && mask.at(i, j, k) != 0;
}

TriangleMesh keepTrianglesInside(const TriangleMesh& mesh, const LabelVolume& mask) {
  std::vector<bool> keep(mesh.triangleCount());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
    keep[t] = insideMask(mask, mesh.centroid(t));
  return keepTriangles(mesh, keep);
}

TriangleMesh keepTriangles(const TriangleMesh& mesh, const std::vector<bool>& keep) {
  if (keep.size() != mesh.triangleCount())
    throw std::invalid_argument("keepTriangles: one flag per triangle expected");
  TriangleMesh out;
  std::vector<int> remap(mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    if (!keep[t])
      continue;
    std::array<int, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      const auto v = static_cast<std::size_t>(mesh.triangles[t][static_cast<std::size_t>(c)]);
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[v]);
      }
      tri[static_cast<std::size_t>(c)] = remap[v];
    }
    out.triangles.push_back(tri);
  }
  return out;
}

OrientationResult orientOutOfLumen(TriangleMesh& mesh, const LabelVolume& lumen, double probe_mm) {
  OrientationResult result;
  std::size_t outward = 0;
  std::size_t counted = 0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Eigen::Vector3d n = mesh.normal(t);
    if (n.isZero())
      continue;
    ++counted;
    if (!insideMask(lumen, mesh.centroid(t) + probe_mm * n))
      ++outward;
  }
  if (counted == 0)
    return result;
  double fraction = static_cast<double>(outward) / static_cast<double>(counted);
  if (fraction < 0.5) {
    for (auto& tri : mesh.triangles)
      std::swap(tri[1], tri[2]);
    result.flipped = true;
    fraction = 1.0 - fraction;
  }
  result.outward_fraction = fraction;
  return result;
}

double meanEdgeLength(const TriangleMesh& mesh) {
  if (mesh.triangles.empty())
    return 0.0;
  double sum = 0.0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (int c = 0; c < 3; ++c)
      sum += (mesh.corner(t, c) - mesh.corner(t, (c + 1) % 3)).norm();
  }
  return sum / (3.0 * static_cast<double>(mesh.triangleCount()));
}

}  // namespace bullseye::pipeline
