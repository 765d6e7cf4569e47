#include "robustness/robustness_metric.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bullseye {

RobustnessRadius computeRobustnessRadius(const ValidInsertionSurface& valid,
                                         const InsertionSurface& surface) {
  RobustnessRadius result;
  if (valid.empty()) {
    result.limited_by = RadiusLimit::EmptySurface;
    return result;
  }
  const TriangleMesh& mesh = surface.mesh();
  const InsertionPlane plane{valid.insertion_point, valid.insertion_normal};
  double radius = std::numeric_limits<double>::infinity();
  for (const auto& edge : valid.open_edges) {
    const double w = plane.segmentDistance(mesh.vertices[static_cast<std::size_t>(edge[0])],
                                           mesh.vertices[static_cast<std::size_t>(edge[1])]);
    if (w < radius) {
      radius = w;
      result.limited_by = RadiusLimit::OpenEdge;
    }
  }
  if (valid.nearest_invalid_mm < radius) {
    radius = valid.nearest_invalid_mm;
    result.limited_by = RadiusLimit::RejectedTriangle;
    result.limiting_triangle = valid.nearest_invalid_triangle;
  }
  if (result.limited_by == RadiusLimit::None) {
    double extent = 0.0;
    for (int triangle : valid.valid_triangles) {
      const auto t = static_cast<std::size_t>(triangle);
      extent = std::max(extent, plane.distance(mesh.centroid(t)) + mesh.enclosingRadius(t));
    }
    for (const SurfacePiece& piece : valid.valid_pieces)
      for (const Eigen::Vector3d& corner : piece.corners)
        extent = std::max(extent, plane.distance(corner));
    result.limited_by = RadiusLimit::WholeComponentValid;
    radius = extent;
  }
  result.radius_mm = std::max(0.0, radius);
  return result;
}

}  // namespace bullseye
