#include "robustness/start_region_ceiling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <vector>

#include "geometry/angles.hpp"
#include "robustness/insertion_plane.hpp"

namespace bullseye {

namespace {

// A wall point in the reach order: a mesh vertex, or a point inside a triangle.
struct Reached {
  double reach = 0.0;  // the largest projected distance along the way to it
  int vertex = -1;     // or -1 for a triangle's inner point
  int triangle = -1;
  int inner = -1;  // which of the triangle's inner points
  // A min-heap on the reach, ties by vertex then triangle and point (deterministic).
  bool operator<(const Reached& other) const {
    if (reach != other.reach)
      return reach > other.reach;
    if (vertex != other.vertex)
      return vertex > other.vertex;
    if (triangle != other.triangle)
      return triangle > other.triangle;
    return inner > other.inner;
  }
};

// The triangles of each vertex, in one flat table.
struct VertexTriangles {
  std::vector<int> first;
  std::vector<int> triangles;

  explicit VertexTriangles(const TriangleMesh& mesh) : first(mesh.vertices.size() + 1, 0) {
    for (const auto& corners : mesh.triangles)
      for (int v : corners)
        ++first[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 1; v < first.size(); ++v)
      first[v] += first[v - 1];
    triangles.resize(static_cast<std::size_t>(first.back()));
    std::vector<int> next(first.begin(), first.end() - 1);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int v : mesh.triangles[t])
        triangles[static_cast<std::size_t>(next[static_cast<std::size_t>(v)]++)] =
            static_cast<int>(t);
  }
};

// The centroid and the points a quarter of the way from each corner to it: inside the
// triangle, so they belong to it alone and its normal is theirs.
Eigen::Vector3d innerPoint(const TriangleMesh& mesh, std::size_t triangle, int inner) {
  const Eigen::Vector3d centroid = mesh.centroid(triangle);
  if (inner == 3)
    return centroid;
  const Eigen::Vector3d corner = mesh.corner(triangle, inner);
  return corner + 0.25 * (centroid - corner);
}

}  // namespace

const char* toString(StartRegionCeiling::Limit limit) {
  switch (limit) {
    case StartRegionCeiling::Limit::FacesAway:
      return "faces_away";
    case StartRegionCeiling::Limit::NearObstacle:
      return "near_obstacle";
    case StartRegionCeiling::Limit::OpenEdge:
      return "open_edge";
    case StartRegionCeiling::Limit::WholeComponent:
      return "whole_component";
    case StartRegionCeiling::Limit::NotApplicable:
      break;
  }
  return "not_applicable";
}

bool mayReachTargetFrom(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                        const Eigen::Vector3d& target, const NeedleParameters& needle,
                        const InsertionLimits& insertion) {
  const Eigen::Vector3d chord = target - point;
  const double distance = chord.norm();
  if (distance > needle.max_length_mm)
    return false;
  if (distance == 0.0 || normal.norm() == 0.0)
    return true;
  const double turn = 0.5 * std::asin(std::min(1.0, distance / needle.min_radius_mm));
  const double facing = std::acos(std::clamp(normal.normalized().dot(chord / distance), -1.0, 1.0));
  // Rounding only ever admits a point.
  return facing <= degreesToRadians(insertion.normalConeDeg()) + turn + 1e-12;
}

namespace {

// What a wall point says about every circle that reaches it, for one target and one
// set of obstacles: unknown until first tested, then kept for every later centre.
enum class Verdict : signed char { Unknown, Admits, FacesAway, NearObstacle };

// What one ceiling's search marks, reset after it for the next centre: only the
// entries it touched, so many centres cost what each one reaches, not the mesh. The
// verdicts stay: they depend on the point, the target and the obstacles alone, and a
// point is reached from many centres.
struct ReachWorkspace {
  std::vector<double> vertex_reach;
  std::vector<char> vertex_done;
  std::vector<char> triangle_seen;
  std::vector<int> touched_vertices;
  std::vector<int> touched_triangles;
  std::vector<Verdict> vertex_verdict;
  std::vector<Verdict> inner_verdict;  // four per triangle

  explicit ReachWorkspace(const TriangleMesh& mesh)
      : vertex_reach(mesh.vertices.size(), std::numeric_limits<double>::infinity()),
        vertex_done(mesh.vertices.size(), 0),
        triangle_seen(mesh.triangleCount(), 0),
        vertex_verdict(mesh.vertices.size(), Verdict::Unknown),
        inner_verdict(4 * mesh.triangleCount(), Verdict::Unknown) {}

  void reset() {
    for (int v : touched_vertices) {
      vertex_reach[static_cast<std::size_t>(v)] = std::numeric_limits<double>::infinity();
      vertex_done[static_cast<std::size_t>(v)] = 0;
    }
    for (int t : touched_triangles)
      triangle_seen[static_cast<std::size_t>(t)] = 0;
    touched_vertices.clear();
    touched_triangles.clear();
  }
};

// The verdict on inner point `inner` of `triangle`, tested once.
Verdict innerVerdict(const InsertionSurface& surface, ReachWorkspace& work, std::size_t triangle,
                     int inner, const Eigen::Vector3d& target, const NeedleParameters& needle,
                     const InsertionLimits& insertion, const CeilingObstacles& obstacles) {
  Verdict& verdict = work.inner_verdict[4 * triangle + static_cast<std::size_t>(inner)];
  if (verdict == Verdict::Unknown) {
    const Eigen::Vector3d point = innerPoint(surface.mesh(), triangle, inner);
    if (!mayReachTargetFrom(point, surface.normal(static_cast<int>(triangle)), target, needle,
                            insertion))
      verdict = Verdict::FacesAway;
    else
      verdict = obstacles.blocks(point) ? Verdict::NearObstacle : Verdict::Admits;
  }
  return verdict;
}

StartRegionCeiling ceilingFrom(const InsertionSurface& surface, const VertexTriangles& incident,
                               ReachWorkspace& work, const InsertionSurface::ClosestPoint& closest,
                               const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                               const NeedleParameters& needle, const InsertionLimits& insertion,
                               const CeilingObstacles& obstacles) {
  StartRegionCeiling ceiling;
  if (closest.triangle < 0)
    return ceiling;
  const TriangleMesh& mesh = surface.mesh();
  const InsertionPlane plane{centre, surface.normal(closest.triangle)};
  const MeshAdjacency& adjacency = surface.adjacency();

  std::vector<double>& vertex_reach = work.vertex_reach;
  std::vector<char>& vertex_done = work.vertex_done;
  std::vector<char>& triangle_seen = work.triangle_seen;
  std::priority_queue<Reached> queue;
  const auto offer_vertex = [&](int v, double reach) {
    if (reach < vertex_reach[static_cast<std::size_t>(v)]) {
      if (std::isinf(vertex_reach[static_cast<std::size_t>(v)]))
        work.touched_vertices.push_back(v);
      vertex_reach[static_cast<std::size_t>(v)] = reach;
      queue.push({reach, v, -1, -1});
    }
  };
  const auto see_triangle = [&](std::size_t t) {
    triangle_seen[t] = 1;
    work.touched_triangles.push_back(static_cast<int>(t));
  };
  // From the centre's foot on its triangle straight to the triangle's corners and
  // inner points (the triangle is convex, the projected distance convex along a line).
  const double foot = plane.distance(closest.point);
  const auto t0 = static_cast<std::size_t>(closest.triangle);
  see_triangle(t0);
  for (int k = 0; k < 3; ++k) {
    offer_vertex(mesh.triangles[t0][static_cast<std::size_t>(k)],
                 std::max(foot, plane.distance(mesh.corner(t0, k))));
    queue.push({std::max(foot, plane.distance(innerPoint(mesh, t0, k))), -1, closest.triangle, k});
  }
  queue.push({std::max(foot, plane.distance(innerPoint(mesh, t0, 3))), -1, closest.triangle, 3});

  double extent = foot;
  while (!queue.empty()) {
    const Reached item = queue.top();
    queue.pop();
    if (item.vertex < 0) {
      const auto t = static_cast<std::size_t>(item.triangle);
      const Eigen::Vector3d point = innerPoint(mesh, t, item.inner);
      extent = std::max(extent, item.reach);
      const Verdict verdict =
          innerVerdict(surface, work, t, item.inner, target, needle, insertion, obstacles);
      if (verdict != Verdict::Admits) {
        ceiling.radius_mm = item.reach;
        ceiling.limited_by = verdict == Verdict::FacesAway
                                 ? StartRegionCeiling::Limit::FacesAway
                                 : StartRegionCeiling::Limit::NearObstacle;
        ceiling.limiting_point = point;
        return ceiling;
      }
      continue;
    }
    const auto v = static_cast<std::size_t>(item.vertex);
    if (vertex_done[v] != 0 || item.reach > vertex_reach[v])
      continue;
    vertex_done[v] = 1;
    extent = std::max(extent, item.reach);
    Verdict& verdict = work.vertex_verdict[v];
    if (verdict == Verdict::Unknown)
      verdict = obstacles.blocks(mesh.vertices[v]) ? Verdict::NearObstacle : Verdict::Admits;
    if (verdict == Verdict::NearObstacle) {
      ceiling.radius_mm = item.reach;
      ceiling.limited_by = StartRegionCeiling::Limit::NearObstacle;
      ceiling.limiting_point = mesh.vertices[v];
      return ceiling;
    }
    for (int i = incident.first[v]; i < incident.first[v + 1]; ++i) {
      const int triangle = incident.triangles[static_cast<std::size_t>(i)];
      const auto t = static_cast<std::size_t>(triangle);
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.triangles[t][static_cast<std::size_t>(k)];
        const int b = mesh.triangles[t][static_cast<std::size_t>((k + 1) % 3)];
        if (adjacency.neighbours(t)[static_cast<std::size_t>(k)] == MeshAdjacency::kNoNeighbour &&
            (a == item.vertex || b == item.vertex)) {
          // The circle cannot promise wall past the mesh's end (R's open edges).
          ceiling.radius_mm = item.reach;
          ceiling.limited_by = StartRegionCeiling::Limit::OpenEdge;
          ceiling.limiting_point = mesh.vertices[v];
          return ceiling;
        }
      }
      for (int k = 0; k < 3; ++k) {
        const int other = mesh.triangles[t][static_cast<std::size_t>(k)];
        if (vertex_done[static_cast<std::size_t>(other)] == 0)
          offer_vertex(other, std::max(item.reach, plane.distance(mesh.corner(t, k))));
      }
      // The first corner reached is the nearest way into the triangle's inside.
      if (triangle_seen[t] == 0) {
        see_triangle(t);
        for (int inner = 0; inner < 4; ++inner)
          queue.push({std::max(item.reach, plane.distance(innerPoint(mesh, t, inner))), -1,
                      triangle, inner});
      }
    }
  }
  ceiling.radius_mm = extent;
  ceiling.limited_by = StartRegionCeiling::Limit::WholeComponent;
  return ceiling;
}

}  // namespace

std::vector<StartRegionCeiling> startRegionCeilings(const InsertionSurface& surface,
                                                    const std::vector<Eigen::Vector3d>& centres,
                                                    const Eigen::Vector3d& target,
                                                    const NeedleParameters& needle,
                                                    const InsertionLimits& insertion,
                                                    const CeilingObstacles& obstacles) {
  std::vector<StartRegionCeiling> ceilings(centres.size());
  if (needle.max_length_mm > 0.5 * kPi * needle.min_radius_mm || centres.empty())
    return ceilings;
  const VertexTriangles incident(surface.mesh());
  ReachWorkspace work(surface.mesh());
  for (std::size_t i = 0; i < centres.size(); ++i) {
    ceilings[i] = ceilingFrom(surface, incident, work, surface.closestPoint(centres[i]), centres[i],
                              target, needle, insertion, obstacles);
    work.reset();
  }
  return ceilings;
}

StartRegionCeiling startRegionCeiling(const InsertionSurface& surface,
                                      const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                                      const NeedleParameters& needle,
                                      const InsertionLimits& insertion,
                                      const CeilingObstacles& obstacles) {
  return startRegionCeilings(surface, {centre}, target, needle, insertion, obstacles).front();
}

LargestStartRegionCeiling largestStartRegionCeiling(const InsertionSurface& surface,
                                                    const Eigen::Vector3d& target,
                                                    const NeedleParameters& needle,
                                                    const InsertionLimits& insertion,
                                                    const CeilingObstacles& obstacles) {
  const auto started = std::chrono::steady_clock::now();
  LargestStartRegionCeiling largest;
  largest.ceiling.radius_mm = 0.0;
  largest.ceiling.limited_by = StartRegionCeiling::Limit::NotApplicable;
  if (needle.max_length_mm > 0.5 * kPi * needle.min_radius_mm) {
    largest.ceiling.radius_mm = std::numeric_limits<double>::infinity();
    return largest;
  }
  const TriangleMesh& mesh = surface.mesh();
  const VertexTriangles incident(mesh);
  ReachWorkspace work(mesh);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Eigen::Vector3d centroid = mesh.centroid(t);
    const int triangle = static_cast<int>(t);
    // No needle enters there, or none clear of the obstacles: the circle about it is empty.
    if (innerVerdict(surface, work, t, 3, target, needle, insertion, obstacles) != Verdict::Admits)
      continue;
    ++largest.centres;
    InsertionSurface::ClosestPoint foot;
    foot.triangle = triangle;
    foot.point = centroid;
    const StartRegionCeiling ceiling =
        ceilingFrom(surface, incident, work, foot, centroid, target, needle, insertion, obstacles);
    work.reset();
    // The first triangle of the largest ceiling, so the same wall gives the same centre.
    if (ceiling.radius_mm > largest.ceiling.radius_mm) {
      largest.ceiling = ceiling;
      largest.centre = centroid;
    }
  }
  largest.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return largest;
}

}  // namespace bullseye
