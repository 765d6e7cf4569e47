#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "env/voxel_grid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::test {

// A grid with anisotropic spacing and, when `rotated`, a non-identity direction
// (a proper rotation about an oblique axis) and an off-zero origin.
inline GridGeometry anisotropicGrid(const Eigen::Vector3i& size, bool rotated) {
  GridGeometry grid;
  grid.size = size;
  grid.spacing = Eigen::Vector3d(0.55, 0.62, 0.7);
  grid.origin = Eigen::Vector3d(-12.5, 30.25, -101.0);
  if (rotated) {
    grid.direction =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  }
  return grid;
}

// Each voxel an obstacle with probability `density`, deterministic for a seed.
inline LabelVolume randomMask(const GridGeometry& grid, double density, unsigned seed) {
  LabelVolume mask(grid);
  std::mt19937 rng(seed);
  std::bernoulli_distribution obstacle(density);
  for (auto& v : mask.data)
    v = obstacle(rng) ? std::uint8_t{1} : std::uint8_t{0};
  return mask;
}

// A few solid balls (index space), like vessels in cross-section.
inline LabelVolume blobMask(const GridGeometry& grid, int blobs, unsigned seed) {
  LabelVolume mask(grid);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int b = 0; b < blobs; ++b) {
    const Eigen::Vector3d centre(unit(rng) * grid.size.x(), unit(rng) * grid.size.y(),
                                 unit(rng) * grid.size.z());
    const double radius = 1.0 + unit(rng) * 0.08 * grid.size.minCoeff();
    for (int k = 0; k < grid.size.z(); ++k) {
      for (int j = 0; j < grid.size.y(); ++j) {
        for (int i = 0; i < grid.size.x(); ++i) {
          if ((Eigen::Vector3d(i, j, k) - centre).norm() <= radius)
            mask.at(i, j, k) = 1;
        }
      }
    }
  }
  return mask;
}

// A closed, bumpy, star-shaped surface around `centre` (a UV sphere whose radius
// varies with direction), wound counter-clockwise seen from outside: `rings` x
// `segments` quads split into two triangles plus a triangle fan at each pole.
inline TriangleMesh bumpySphere(int rings, int segments, double radius,
                                const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  const double pi = std::acos(-1.0);
  const auto point = [&](double polar, double azimuth) {
    const Eigen::Vector3d unit(std::sin(polar) * std::cos(azimuth),
                               std::sin(polar) * std::sin(azimuth), std::cos(polar));
    const double r = radius * (1.0 + 0.15 * std::sin(3.0 * polar) * std::cos(5.0 * azimuth));
    return Eigen::Vector3d(centre + r * unit);
  };
  TriangleMesh mesh;
  mesh.vertices.push_back(point(0.0, 0.0));  // north pole
  for (int r = 1; r < rings; ++r) {
    for (int s = 0; s < segments; ++s)
      mesh.vertices.push_back(point(pi * r / rings, 2.0 * pi * s / segments));
  }
  mesh.vertices.push_back(point(pi, 0.0));  // south pole
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  const auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s)
    mesh.triangles.push_back({0, ring(1, s), ring(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      mesh.triangles.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
  }
  for (int s = 0; s < segments; ++s)
    mesh.triangles.push_back({south, ring(rings - 1, s + 1), ring(rings - 1, s)});
  return mesh;
}

}  // namespace bullseye::test
