#include "geometry/tube_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "geometry/angles.hpp"
#include "geometry/frames.hpp"

namespace bullseye {

TriangleMesh tubeMesh(const std::vector<TubeRing>& rings, int sides, TubeEnds ends) {
  if (rings.size() < 2)
    throw std::invalid_argument("tubeMesh: needs at least 2 rings, got " +
                                std::to_string(rings.size()));
  if (sides < 3)
    throw std::invalid_argument("tubeMesh: needs at least 3 sides, got " + std::to_string(sides));
  for (std::size_t i = 0; i < rings.size(); ++i) {
    if (!(rings[i].tangent.norm() > 0.0))
      throw std::invalid_argument("tubeMesh: ring " + std::to_string(i) + " has a zero tangent");
  }
  const std::size_t n = rings.size();
  const auto ring = static_cast<std::size_t>(sides);
  TriangleMesh mesh;
  mesh.vertices.reserve(n * ring + 2);
  Eigen::Vector3d previous_tangent = rings.front().tangent.normalized();
  Eigen::Vector3d u = anyPerpendicular(previous_tangent);
  for (const TubeRing& r : rings) {
    const Eigen::Vector3d tangent = r.tangent.normalized();
    u = Eigen::Quaterniond::FromTwoVectors(previous_tangent, tangent) * u;
    u = u - u.dot(tangent) * tangent;
    u = u.norm() > 1e-9 ? u.normalized() : anyPerpendicular(tangent);
    const Eigen::Vector3d v = tangent.cross(u);
    previous_tangent = tangent;
    const double radius = std::max(r.radius_mm, 0.0);
    for (std::size_t k = 0; k < ring; ++k) {
      const double a = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(ring);
      mesh.vertices.push_back(r.centre + radius * (std::cos(a) * u + std::sin(a) * v));
    }
  }
  auto at = [ring](std::size_t i, std::size_t k) { return static_cast<int>(i * ring + k % ring); };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    for (std::size_t k = 0; k < ring; ++k) {
      mesh.triangles.push_back({at(i, k), at(i, k + 1), at(i + 1, k + 1)});
      mesh.triangles.push_back({at(i, k), at(i + 1, k + 1), at(i + 1, k)});
    }
  }
  if (ends == TubeEnds::Capped) {
    const int first = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(rings.front().centre);
    const int last = first + 1;
    mesh.vertices.push_back(rings.back().centre);
    for (std::size_t k = 0; k < ring; ++k) {
      mesh.triangles.push_back({first, at(0, k + 1), at(0, k)});
      mesh.triangles.push_back({last, at(n - 1, k), at(n - 1, k + 1)});
    }
  }
  return mesh;
}

std::vector<TubeRing> tubeRingsThrough(const std::vector<Eigen::Vector3d>& centres,
                                       const std::vector<double>& radii) {
  if (centres.size() < 2)
    throw std::invalid_argument("tubeRingsThrough: needs at least 2 centres, got " +
                                std::to_string(centres.size()));
  if (radii.size() != 1 && radii.size() != centres.size())
    throw std::invalid_argument("tubeRingsThrough: " + std::to_string(radii.size()) +
                                " radii for " + std::to_string(centres.size()) +
                                " centres: give one, or one per centre");
  const std::size_t n = centres.size();
  std::vector<TubeRing> rings(n);
  std::vector<Eigen::Vector3d> chords(n);
  std::size_t first_valid = n;
  for (std::size_t i = 0; i < n; ++i) {
    chords[i] = centres[std::min(i + 1, n - 1)] - centres[i == 0 ? 0 : i - 1];
    if (first_valid == n && chords[i].norm() > 0.0)
      first_valid = i;
  }
  if (first_valid == n)
    throw std::invalid_argument("tubeRingsThrough: all " + std::to_string(n) + " centres coincide");
  // Where neighbours coincide, a ring keeps the direction of the ring before it.
  Eigen::Vector3d tangent = chords[first_valid];
  for (std::size_t i = 0; i < n; ++i) {
    if (chords[i].norm() > 0.0)
      tangent = chords[i];
    rings[i] = {centres[i], tangent, radii.size() == 1 ? radii[0] : radii[i]};
  }
  return rings;
}

}  // namespace bullseye
