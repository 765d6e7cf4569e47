#pragma once

#include <Eigen/Core>

namespace bullseye {

// The plane of eq. 2: through p_1, normal to n_1 (a unit vector). R and the circle
// it promises are measured in it.
struct InsertionPlane {
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d n1 = Eigen::Vector3d::UnitZ();

  // g' = g - ((g - p_1) . n_1) n_1
  Eigen::Vector3d project(const Eigen::Vector3d& g) const;
  // ||g' - p_1||; 1-Lipschitz in g, so a ball of radius r about g holds no point
  // nearer than distance(g) - r.
  double distance(const Eigen::Vector3d& g) const;
  // The point of the segment [a, b] whose projection is nearest p_1, as its
  // parameter t in [0, 1] (a + t (b - a)).
  double nearestOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // The smallest distance() over the segment [a, b].
  double segmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

// The projection of eq. 2: g' = g - ((g - p_1) . n_1) n_1, n_1 a unit vector.
Eigen::Vector3d projectOntoInsertionPlane(const Eigen::Vector3d& g, const Eigen::Vector3d& p1,
                                          const Eigen::Vector3d& n1);

}  // namespace bullseye
