#pragma once

#include <utility>
#include <vector>

#include "geometry/random.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// Draws points uniformly by area from a subset of a mesh's triangles. Keeps a
// reference to the mesh, which must outlive it.
class SurfacePointSampler {
 public:
  SurfacePointSampler(const TriangleMesh& mesh, std::vector<int> triangles);

  bool empty() const { return triangles_.empty(); }
  const std::vector<int>& triangles() const { return triangles_; }
  double area() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }

  struct Sample {
    int triangle = -1;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
  };
  Sample draw(Random& random) const;

 private:
  const TriangleMesh* mesh_;
  std::vector<int> triangles_;
  std::vector<double> cumulative_;
};

}  // namespace bullseye
