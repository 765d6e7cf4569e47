#include "robustness/valid_insertion_surface.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <stdexcept>

#include "geometry/angles.hpp"

namespace bullseye {

namespace {

double squaredDistanceToSample(const Funnel& funnel, std::size_t i, const Eigen::Vector3d& p) {
  return (funnel.samples[i].centre - p).squaredNorm();
}

}  // namespace

double ValidSurfaceOptions::nominalHeadingLimitDeg() const {
  return std::min(max_insertion_angle_deg, aiming_max_angle_deg);
}

FunnelLocation locateInFunnel(const Funnel& funnel, const Eigen::Vector3d& point,
                              std::size_t hint) {
  const std::size_t n = funnel.samples.size();
  std::size_t best = std::min(hint, n - 1);
  double best_d2 = squaredDistanceToSample(funnel, best, point);
  // Local descent: discs are half a voxel apart on a curve of radius >= r_min, so the
  // distance to a point a few mm away has a single minimum near it.
  for (bool moved = true; moved;) {
    moved = false;
    for (const std::size_t candidate :
         {best > 0 ? best - 1 : best, best + 1 < n ? best + 1 : best}) {
      const double d2 = squaredDistanceToSample(funnel, candidate, point);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = candidate;
        moved = true;
      }
    }
  }
  // Refine on the segment to the better neighbour: the point's foot on the centreline.
  const FunnelSample& s = funnel.samples[best];
  const double along = (point - s.centre).dot(s.tangent);
  std::size_t other = best;
  if (along > 0.0 && best + 1 < n)
    other = best + 1;
  if (along < 0.0 && best > 0)
    other = best - 1;
  FunnelLocation where;
  where.sample = best;
  where.radius_mm = std::min(s.radius, funnel.samples[other].radius);
  if (other == best) {
    // At an end of the funnel: inside only if the point is in the end disc's plane
    // or on the funnel's side of it.
    const bool beyond = (best == 0 && along < -1e-9) || (best + 1 == n && along > 1e-9);
    where.inside_length = !beyond;
    where.offset_mm = std::sqrt(best_d2);
    return where;
  }
  const Eigen::Vector3d a = s.centre;
  const Eigen::Vector3d b = funnel.samples[other].centre;
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  where.offset_mm = (point - (a + t * ab)).norm();
  where.inside_length = true;
  return where;
}

PatchTest classifyPatch(LandingCertificate& certificate, const Eigen::Vector3d& centroid,
                        double enclosing_radius, const Eigen::Vector3d& normal, double area,
                        std::size_t hint, const ValidSurfaceOptions& options,
                        HeadingCertificate* heading) {
  const Funnel& funnel = certificate.funnel();
  PatchTest test;
  test.where = locateInFunnel(funnel, centroid, hint);
  const double farthest = test.where.offset_mm + enclosing_radius;
  if (!test.where.inside_length || farthest > test.where.radius_mm)
    return test;
  // The discs whose planes the patch reaches.
  const std::size_t centre = test.where.sample;
  const double foot = funnel.samples[centre].arc_length;
  std::size_t first = centre;
  std::size_t last = centre;
  const auto within = [&](std::size_t k) {
    return std::abs(funnel.samples[k].arc_length - foot) <= enclosing_radius;
  };
  while (first > 0 && within(first - 1))
    --first;
  while (last + 1 < funnel.samples.size() && within(last + 1))
    ++last;
  first = first > 0 ? first - 1 : first;  // one spacing more either side
  last = last + 1 < funnel.samples.size() ? last + 1 : last;
  const double max_angle = degreesToRadians(options.max_insertion_angle_deg) + 1e-12;
  const double nominal_angle = degreesToRadians(options.nominalHeadingLimitDeg()) + 1e-12;
  // The offset grows by at most r_t^2 / r_min between neighbouring discs' planes.
  const double offset = farthest + enclosing_radius * enclosing_radius / funnel.min_radius_mm;
  test.inside = true;
  bool faces = area > 0.0;
  for (std::size_t k = first; k <= last; ++k) {
    if (offset > certificate.disc(k).offset_mm ||
        (heading != nullptr && offset > heading->disc(k).offset_mm)) {
      test.inside = false;
      return test;
    }
    if (faces) {
      const double to_tangent =
          std::acos(std::clamp(normal.dot(funnel.samples[k].tangent), -1.0, 1.0));
      faces = to_tangent + certificate.tiltBound(k, offset) <= nominal_angle;
      if (faces && heading != nullptr) {
        const double spread = heading->headingSpread(k, offset);
        faces = to_tangent + spread <= max_angle &&
                to_tangent + spread - heading->tolerance() <= nominal_angle;
      }
    }
  }
  test.faces = faces;
  return test;
}

ValidInsertionSurface findValidInsertionSurface(const Funnel& funnel,
                                                const InsertionSurface& surface,
                                                const ValidSurfaceOptions& options,
                                                LandingCertificate* certificate,
                                                HeadingCertificate* heading) {
  ValidInsertionSurface result;
  if (funnel.samples.empty())
    return result;
  std::optional<LandingCertificate> own;
  if (certificate == nullptr) {
    if (heading != nullptr)
      throw std::invalid_argument("a heading certificate needs its landing certificate");
    certificate = &own.emplace(funnel);
  }
  const TriangleMesh& mesh = surface.mesh();
  const FunnelSample& insertion = funnel.atInsertion();
  result.insertion_point = insertion.centre;
  const InsertionSurface::ClosestPoint start = surface.closestPoint(insertion.centre);
  result.start_triangle = start.triangle;
  result.start_offset_mm = start.distance;
  if (start.triangle < 0)
    return result;
  result.insertion_normal = surface.normal(start.triangle);

  const std::size_t insertion_index = static_cast<std::size_t>(&insertion - funnel.samples.data());

  std::vector<char> visited(mesh.triangleCount(), 0);
  // Each queued triangle carries the funnel disc nearest its BFS parent as a hint.
  std::deque<std::pair<int, std::size_t>> queue;
  queue.emplace_back(start.triangle, insertion_index);
  visited[static_cast<std::size_t>(start.triangle)] = 1;
  const MeshAdjacency& adjacency = surface.adjacency();

  while (!queue.empty()) {
    const auto [triangle, hint] = queue.front();
    queue.pop_front();
    const auto t = static_cast<std::size_t>(triangle);
    const Eigen::Vector3d g = mesh.centroid(t);
    const PatchTest test =
        classifyPatch(*certificate, g, mesh.enclosingRadius(t), surface.normal(triangle),
                      mesh.area(t), hint, options, heading);
    const FunnelLocation& where = test.where;
    if (!test.valid()) {
      result.rejected_triangles.push_back(triangle);
      continue;
    }
    result.valid_triangles.push_back(triangle);
    result.boundary_distance_mm.push_back(where.radius_mm - where.offset_mm);
    result.valid_area_mm2 += mesh.area(t);
    const auto& neighbours = adjacency.neighbours(t);
    for (int k = 0; k < 3; ++k) {
      const int next = neighbours[static_cast<std::size_t>(k)];
      if (next == MeshAdjacency::kNoNeighbour) {
        result.open_edges.push_back({mesh.triangles[t][static_cast<std::size_t>(k)],
                                     mesh.triangles[t][static_cast<std::size_t>((k + 1) % 3)]});
        continue;
      }
      if (visited[static_cast<std::size_t>(next)] != 0)
        continue;
      visited[static_cast<std::size_t>(next)] = 1;
      queue.emplace_back(next, where.sample);
    }
  }
  return result;
}

}  // namespace bullseye
