#include "robustness/radius_claim.hpp"

#include <algorithm>
#include <deque>

#include "env/surface_point_sampler.hpp"
#include "geometry/random.hpp"

namespace bullseye {

RadiusCircle findRadiusCircle(const InsertionSurface& surface, int start_triangle,
                              const InsertionPlane& plane, double radius_mm) {
  RadiusCircle circle;
  circle.plane = plane;
  circle.radius_mm = radius_mm;
  if (start_triangle < 0 || !(radius_mm > 0.0))
    return circle;
  const TriangleMesh& mesh = surface.mesh();
  const MeshAdjacency& adjacency = surface.adjacency();
  std::vector<char> reached(mesh.triangleCount(), 0);
  std::deque<int> queue{start_triangle};
  reached[static_cast<std::size_t>(start_triangle)] = 1;
  double nearest_open = radius_mm;
  while (!queue.empty()) {
    const int triangle = queue.front();
    queue.pop_front();
    const auto t = static_cast<std::size_t>(triangle);
    circle.triangles.push_back(triangle);
    circle.area_mm2 += mesh.area(t);
    const auto& neighbours = adjacency.neighbours(t);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = mesh.corner(t, k);
      const Eigen::Vector3d b = mesh.corner(t, (k + 1) % 3);
      const double distance = plane.segmentDistance(a, b);
      if (!(distance < radius_mm))
        continue;
      const int next = neighbours[static_cast<std::size_t>(k)];
      if (next == MeshAdjacency::kNoNeighbour) {
        if (distance < nearest_open) {
          nearest_open = distance;
          // The edge's nearest point to p_1 in the plane, back on the edge.
          circle.open_edge_point = a + plane.nearestOnSegment(a, b) * (b - a);
        }
        continue;
      }
      if (reached[static_cast<std::size_t>(next)] != 0)
        continue;
      reached[static_cast<std::size_t>(next)] = 1;
      queue.push_back(next);
    }
  }
  return circle;
}

std::vector<CirclePoint> sampleRadiusCircle(const RadiusCircle& circle,
                                            const InsertionSurface& surface, int count,
                                            std::uint64_t seed) {
  std::vector<CirclePoint> points;
  if (circle.triangles.empty() || count <= 0)
    return points;
  const SurfacePointSampler sampler(surface.mesh(), circle.triangles);
  if (!(sampler.area() > 0.0))
    return points;
  Random random(seed);
  const long draws = 100L * count;
  for (long n = 0; n < draws && static_cast<int>(points.size()) < count; ++n) {
    const SurfacePointSampler::Sample drawn = sampler.draw(random);
    const double projected = circle.plane.distance(drawn.point);
    if (projected < circle.radius_mm)
      points.push_back({drawn.triangle, drawn.point, projected});
  }
  return points;
}

bool isCertifiedPoint(LandingCertificate& certificate, const Eigen::Vector3d& point, int triangle,
                      const Eigen::Vector3d& normal, const ValidSurfaceOptions& options,
                      HeadingCertificate* heading) {
  const Funnel& funnel = certificate.funnel();
  if (funnel.samples.empty())
    return false;
  // From the insertion disc: the circle lies about p_1, where the descent starts.
  const auto hint = static_cast<std::size_t>(&funnel.atInsertion() - funnel.samples.data());
  // A point has no area; any positive one makes classifyPatch judge its facing.
  return classifyPatch(certificate, point, 0.0, normal, 1.0, hint, options, heading, triangle)
      .valid();
}

}  // namespace bullseye
