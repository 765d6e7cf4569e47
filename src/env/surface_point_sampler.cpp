#include "env/surface_point_sampler.hpp"

#include <algorithm>
#include <cmath>

namespace bullseye {

SurfacePointSampler::SurfacePointSampler(const TriangleMesh& mesh, std::vector<int> triangles)
    : mesh_(&mesh), triangles_(std::move(triangles)) {
  cumulative_.reserve(triangles_.size());
  double total = 0.0;
  for (int t : triangles_) {
    total += mesh.area(static_cast<std::size_t>(t));
    cumulative_.push_back(total);
  }
}

SurfacePointSampler::Sample SurfacePointSampler::draw(Random& random) const {
  const double pick = random.uniform() * cumulative_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), pick);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_.begin()),
                                              triangles_.size() - 1);
  const auto t = static_cast<std::size_t>(triangles_[k]);
  // Uniform barycentric coordinates by the square-root warp.
  const double r1 = std::sqrt(random.uniform());
  const double r2 = random.uniform();
  const Eigen::Vector3d p = (1.0 - r1) * mesh_->corner(t, 0) +
                            r1 * (1.0 - r2) * mesh_->corner(t, 1) + r1 * r2 * mesh_->corner(t, 2);
  return {triangles_[k], p};
}

}  // namespace bullseye
