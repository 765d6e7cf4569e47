#include "report/scene_3d.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/tube_mesh.hpp"
#include "palette.hpp"
#include "report/report_images.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

// Triangles as the viewer takes them: positions relative to the origin, indices,
// and optional per-vertex colours.
struct LayerMesh {
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
  std::vector<float> colours;  // r, g, b per vertex, or empty

  std::uint32_t addVertex(const Eigen::Vector3d& ras, const Eigen::Vector3d& origin) {
    const Eigen::Vector3d p = ras - origin;
    positions.insert(positions.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())});
    return static_cast<std::uint32_t>(positions.size() / 3 - 1);
  }
};

template <typename T>
std::string base64Of(const std::vector<T>& values) {
  static_assert(sizeof(float) == 4 && sizeof(std::uint32_t) == 4, "32-bit values");
  std::string bytes(values.size() * sizeof(T), '\0');
  if (!values.empty())
    std::memcpy(bytes.data(), values.data(), bytes.size());
  const std::uint32_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  if (first != 1) {  // a big-endian machine: the format is little-endian
    for (std::size_t at = 0; at + 4 <= bytes.size(); at += 4) {
      std::swap(bytes[at], bytes[at + 3]);
      std::swap(bytes[at + 1], bytes[at + 2]);
    }
  }
  return base64Encode(bytes);
}

json layerJson(const std::string& name, const LayerMesh& mesh, const std::array<double, 3>& colour,
               double opacity) {
  json layer = {{"name", name},
                {"vertex_count", mesh.positions.size() / 3},
                {"triangle_count", mesh.indices.size() / 3},
                {"positions", base64Of(mesh.positions)},
                {"indices", base64Of(mesh.indices)},
                {"colour", colour},
                {"opacity", opacity}};
  if (!mesh.colours.empty())
    layer["colours"] = base64Of(mesh.colours);
  return layer;
}

// The plan every 2 mm (or the target alone without one): what "near the plan" means.
std::vector<Eigen::Vector3d> pathPoints(const render::TargetScene& target) {
  std::vector<Eigen::Vector3d> points;
  if (target.hasPlan()) {
    for (const PlanSample& s : target.plan->sample(2.0))
      points.push_back(s.pose.position);
  }
  points.push_back(target.target);
  return points;
}

// The triangles of `mesh` with a corner within `radius` of a path point (the
// corners, not the faces: a large face crossing the neighbourhood is left out, which
// only trims the picture), vertices re-indexed.
LayerMesh cropNear(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& path,
                   double radius, const Eigen::Vector3d& origin) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& p : path) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo.array() -= radius;
  hi.array() += radius;
  const double r2 = radius * radius;
  std::vector<char> near(mesh.vertices.size(), 0);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d& x = mesh.vertices[v];
    if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any())
      continue;
    for (const Eigen::Vector3d& p : path) {
      if ((x - p).squaredNorm() <= r2) {
        near[v] = 1;
        break;
      }
    }
  }
  LayerMesh out;
  std::vector<std::int64_t> remap(mesh.vertices.size(), -1);
  for (const auto& tri : mesh.triangles) {
    if (!near[static_cast<std::size_t>(tri[0])] && !near[static_cast<std::size_t>(tri[1])] &&
        !near[static_cast<std::size_t>(tri[2])])
      continue;
    for (const int corner : tri) {
      std::int64_t& index = remap[static_cast<std::size_t>(corner)];
      if (index < 0)
        index = out.addVertex(mesh.vertices[static_cast<std::size_t>(corner)], origin);
      out.indices.push_back(static_cast<std::uint32_t>(index));
    }
  }
  return out;
}

// The bullseye view's map (the one palette): pale at the funnel boundary, deep at the
// most robust part of U.
std::array<float, 3> robustnessColour(double distance, double max_distance) {
  const palette::Colour c = palette::robustness(distance, max_distance);
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

LayerMesh validSurface(const TriangleMesh& wall, const render::TargetScene& target,
                       const Eigen::Vector3d& origin) {
  LayerMesh out;
  double max_distance = 0.0;
  for (const double d : target.boundary_distance_mm)
    max_distance = std::max(max_distance, d);
  for (const render::TargetScene::ValidPiece& piece : target.valid_pieces)
    max_distance = std::max(max_distance, piece.boundary_distance_mm);
  for (std::size_t k = 0; k < target.valid_triangles.size(); ++k) {
    const int t = target.valid_triangles[k];
    if (t < 0 || static_cast<std::size_t>(t) >= wall.triangles.size())
      continue;
    const double d = k < target.boundary_distance_mm.size() ? target.boundary_distance_mm[k] : 0.0;
    const std::array<float, 3> colour = robustnessColour(d, max_distance);
    // Lifted off the wall by 0.05 mm along its normal so that it is drawn over it.
    const Eigen::Vector3d lift = 0.05 * wall.normal(static_cast<std::size_t>(t));
    for (int c = 0; c < 3; ++c) {
      out.indices.push_back(
          out.addVertex(wall.corner(static_cast<std::size_t>(t), c) + lift, origin));
      out.colours.insert(out.colours.end(), colour.begin(), colour.end());
    }
  }
  // The valid pieces of the triangles valid only in part, lifted as the whole ones.
  for (const render::TargetScene::ValidPiece& piece : target.valid_pieces) {
    const auto& [a, b, c] = piece.corners;
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    if (!(normal.norm() > 0.0))
      continue;
    const Eigen::Vector3d lift = 0.05 * normal.normalized();
    const std::array<float, 3> colour = robustnessColour(piece.boundary_distance_mm, max_distance);
    for (const Eigen::Vector3d& corner : piece.corners) {
      out.indices.push_back(out.addVertex(corner + lift, origin));
      out.colours.insert(out.colours.end(), colour.begin(), colour.end());
    }
  }
  return out;
}

// A tube through `rings`, open at both ends, lofted by the one tube lofting
// (geometry/tube_mesh.hpp) that the exported meshes and the PNG views use.
LayerMesh tube(const std::vector<TubeRing>& rings, int sides, const Eigen::Vector3d& origin) {
  LayerMesh out;
  if (rings.size() < 2)
    return out;
  const TriangleMesh mesh = tubeMesh(rings, sides, TubeEnds::Open);
  for (const Eigen::Vector3d& v : mesh.vertices)
    out.addVertex(v, origin);
  for (const auto& triangle : mesh.triangles)
    for (const int corner : triangle)
      out.indices.push_back(static_cast<std::uint32_t>(corner));
  return out;
}

}  // namespace

json scene3dJson(const render::AnatomyScene& anatomy, const render::TargetScene& target,
                 const Scene3dOptions& options) {
  const Eigen::Vector3d origin = target.target;
  const std::vector<Eigen::Vector3d> path = pathPoints(target);
  json layers = json::array();
  const auto add = [&](const std::string& name, const LayerMesh& mesh,
                       const std::array<double, 3>& colour, double opacity) {
    if (!mesh.indices.empty())
      layers.push_back(layerJson(name, mesh, colour, opacity));
  };
  if (anatomy.airway_wall)
    add("airway", cropNear(*anatomy.airway_wall, path, options.airway_radius_mm, origin),
        palette::kWall, 1.0);
  if (anatomy.vessels)
    add("vessels", cropNear(*anatomy.vessels, path, options.vessel_radius_mm, origin),
        palette::kVessels, 1.0);
  if (anatomy.lung)
    add("lung", cropNear(*anatomy.lung, path, options.lung_radius_mm, origin), palette::kLung,
        0.18);
  json points = {{"target", {0.0, 0.0, 0.0}}};
  if (target.hasPlan()) {
    if (anatomy.airway_wall)
      add("valid_surface", validSurface(*anatomy.airway_wall, target, origin), {1.0, 1.0, 1.0},
          1.0);
    std::vector<TubeRing> funnel;
    // At most about 100 rings: the funnel's discs are a voxel apart, far finer than
    // its radius changes.
    const std::size_t stride = std::max<std::size_t>(1, target.funnel.size() / 100);
    for (std::size_t k = 0; k < target.funnel.size(); k += stride) {
      const render::FunnelDisc& disc = target.funnel[k];
      funnel.push_back({disc.centre, disc.tangent, std::max(disc.radius_mm, 1e-3)});
    }
    if (!target.funnel.empty() && (target.funnel.size() - 1) % stride != 0) {
      const render::FunnelDisc& last = target.funnel.back();
      funnel.push_back({last.centre, last.tangent, std::max(last.radius_mm, 1e-3)});
    }
    add("funnel", tube(funnel, options.funnel_sides, origin), palette::kFunnel, 0.25);
    std::vector<TubeRing> needle;
    for (const PlanSample& s : target.plan->sample(1.0))
      needle.push_back({s.pose.position, s.pose.heading(), 0.5});
    add("plan", tube(needle, 12, origin), palette::kPlan, 1.0);
    const Eigen::Vector3d p1 = target.insertion_point - origin;
    points["insertion"] = {p1.x(), p1.y(), p1.z()};
  }
  return {{"format", "bullseye-scene/1"},
          {"coordinate_system", "RAS"},
          {"units", "mm"},
          {"name", target.name},
          {"origin_ras", {origin.x(), origin.y(), origin.z()}},
          {"layers", layers},
          {"points", points}};
}

}  // namespace bullseye::pipeline
