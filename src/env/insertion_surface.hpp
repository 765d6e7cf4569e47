#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// The insertion surface S (the airway wall inside the lung) with the queries the
// funnel and the planners need, accelerated by a bounding-volume hierarchy over the
// triangles. Normals point out of the airway lumen into the parenchyma.
// Immutable after construction; safe to query from many threads at once.
class InsertionSurface {
 public:
  // Throws std::invalid_argument for an empty or invalid mesh.
  explicit InsertionSurface(TriangleMesh mesh);
  ~InsertionSurface();
  InsertionSurface(InsertionSurface&&) noexcept;
  InsertionSurface& operator=(InsertionSurface&&) noexcept;

  const TriangleMesh& mesh() const { return mesh_; }
  const MeshAdjacency& adjacency() const { return *adjacency_; }
  std::size_t triangleCount() const { return mesh_.triangleCount(); }
  Eigen::Vector3d normal(int triangle) const {
    return normals_[static_cast<std::size_t>(triangle)];
  }

  struct SegmentHit {
    int triangle = -1;
    double t = 0.0;  // in [0, 1] along the segment a -> b
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
  };
  // The first intersection of segment a -> b with the surface, if any.
  std::optional<SegmentHit> firstHit(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  struct ClosestPoint {
    int triangle = -1;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    double distance = 0.0;
  };
  ClosestPoint closestPoint(const Eigen::Vector3d& p) const;

  // The airway's width at a wall point: from the closest point of the surface,
  // against its triangle's normal (into the lumen), to the next wall; +infinity
  // when none lies within max_mm. On a bronchus this is its lumen diameter, which
  // bounds how far an insertion can stray around it and what a bronchoscope must fit.
  double lumenWidth(const Eigen::Vector3d& wall_point, double max_mm = 100.0) const;

  // Every triangle with a point within `radius` of p, in increasing index order.
  std::vector<int> trianglesWithin(const Eigen::Vector3d& p, double radius) const;

  // Axis-aligned bounds of the whole surface.
  Eigen::Vector3d boundsMin() const;
  Eigen::Vector3d boundsMax() const;

 private:
  struct Bvh;
  TriangleMesh mesh_;
  std::vector<Eigen::Vector3d> normals_;
  std::unique_ptr<MeshAdjacency> adjacency_;
  std::unique_ptr<Bvh> bvh_;
};

}  // namespace bullseye
