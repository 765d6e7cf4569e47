#include "robustness/insertion_plane.hpp"

#include <algorithm>

namespace bullseye {

Eigen::Vector3d projectOntoInsertionPlane(const Eigen::Vector3d& g, const Eigen::Vector3d& p1,
                                          const Eigen::Vector3d& n1) {
  return g - (g - p1).dot(n1) * n1;
}

Eigen::Vector3d InsertionPlane::project(const Eigen::Vector3d& g) const {
  return projectOntoInsertionPlane(g, p1, n1);
}

double InsertionPlane::distance(const Eigen::Vector3d& g) const {
  return (project(g) - p1).norm();
}

double InsertionPlane::nearestOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Eigen::Vector3d pa = project(a);
  const Eigen::Vector3d ab = project(b) - pa;
  const double len2 = ab.squaredNorm();
  return len2 > 0.0 ? std::clamp((p1 - pa).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

double InsertionPlane::segmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  // Projection is affine: the projection of a + t (b - a) is a' + t (b' - a').
  return distance(a + nearestOnSegment(a, b) * (b - a));
}

}  // namespace bullseye
