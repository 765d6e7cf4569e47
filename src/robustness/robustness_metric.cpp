#include "robustness/robustness_metric.hpp"

#include <algorithm>
#include <limits>

namespace bullseye {

Eigen::Vector3d projectOntoInsertionPlane(const Eigen::Vector3d& g, const Eigen::Vector3d& p1,
                                          const Eigen::Vector3d& n1) {
  return g - (g - p1).dot(n1) * n1;
}

namespace {

double projectedSegmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& p1, const Eigen::Vector3d& n1) {
  const Eigen::Vector3d pa = projectOntoInsertionPlane(a, p1, n1);
  const Eigen::Vector3d pb = projectOntoInsertionPlane(b, p1, n1);
  const Eigen::Vector3d ab = pb - pa;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p1 - pa).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (pa + t * ab - p1).norm();
}

}  // namespace

RobustnessRadius computeRobustnessRadius(const ValidInsertionSurface& surface,
                                         const TriangleMesh& mesh) {
  RobustnessRadius result;
  if (surface.valid_triangles.empty()) {
    result.limited_by = RadiusLimit::EmptySurface;
    return result;
  }
  const Eigen::Vector3d& p1 = surface.insertion_point;
  const Eigen::Vector3d& n1 = surface.insertion_normal;
  double radius = std::numeric_limits<double>::infinity();
  for (int triangle : surface.rejected_triangles) {
    const auto t = static_cast<std::size_t>(triangle);
    const double w =
        (projectOntoInsertionPlane(mesh.centroid(t), p1, n1) - p1).norm() - mesh.enclosingRadius(t);
    if (w < radius) {
      radius = w;
      result.limited_by = RadiusLimit::RejectedTriangle;
      result.limiting_triangle = triangle;
    }
  }
  for (const auto& edge : surface.open_edges) {
    const double w =
        projectedSegmentDistance(mesh.vertices[static_cast<std::size_t>(edge[0])],
                                 mesh.vertices[static_cast<std::size_t>(edge[1])], p1, n1);
    if (w < radius) {
      radius = w;
      result.limited_by = RadiusLimit::OpenEdge;
      result.limiting_triangle = -1;
    }
  }
  if (result.limited_by == RadiusLimit::None) {
    double extent = 0.0;
    for (int triangle : surface.valid_triangles) {
      const auto t = static_cast<std::size_t>(triangle);
      extent = std::max(extent, (projectOntoInsertionPlane(mesh.centroid(t), p1, n1) - p1).norm() +
                                    mesh.enclosingRadius(t));
    }
    result.limited_by = RadiusLimit::WholeComponentValid;
    radius = extent;
  }
  result.radius_mm = std::max(0.0, radius);
  return result;
}

}  // namespace bullseye
