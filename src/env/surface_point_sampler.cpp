#include "env/surface_point_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bullseye {

SurfacePointSampler::SurfacePointSampler(const TriangleMesh& mesh, std::vector<int> triangles)
    : SurfacePointSampler(mesh, std::move(triangles), {}) {}

SurfacePointSampler::SurfacePointSampler(const TriangleMesh& mesh, std::vector<int> triangles,
                                         const std::vector<double>& weights)
    : mesh_(&mesh), triangles_(std::move(triangles)) {
  if (!weights.empty() && weights.size() != triangles_.size())
    throw std::invalid_argument("surface sampler: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(triangles_.size()) + " triangles");
  cumulative_.reserve(triangles_.size());
  double total = 0.0;
  for (std::size_t k = 0; k < triangles_.size(); ++k) {
    const double weight = weights.empty() ? 1.0 : weights[k];
    if (!(weight >= 0.0) || !std::isfinite(weight))
      throw std::invalid_argument("surface sampler: weight " + std::to_string(weight) +
                                  " of triangle " + std::to_string(triangles_[k]));
    total += weight * mesh.area(static_cast<std::size_t>(triangles_[k]));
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
