#pragma once

#include <utility>
#include <vector>

#include "geometry/random.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// Draws points uniformly by area from a subset of a mesh's triangles, or by area
// times a weight per triangle. Keeps a reference to the mesh, which must outlive it.
class SurfacePointSampler {
 public:
  SurfacePointSampler(const TriangleMesh& mesh, std::vector<int> triangles);
  // `weights[k]` (>= 0, finite) scales triangle `triangles[k]`; throws
  // std::invalid_argument when the sizes differ or a weight is bad.
  SurfacePointSampler(const TriangleMesh& mesh, std::vector<int> triangles,
                      const std::vector<double>& weights);

  bool empty() const { return triangles_.empty(); }
  const std::vector<int>& triangles() const { return triangles_; }
  // The total weighted area (the area when unweighted).
  double area() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }

  struct Sample {
    int triangle = -1;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
  };
  // Requires area() > 0.
  Sample draw(Random& random) const;

 private:
  const TriangleMesh* mesh_;
  std::vector<int> triangles_;
  std::vector<double> cumulative_;
};

}  // namespace bullseye
