#include "env/scope_reach.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "env/distance_field.hpp"
#include "env/volume_ops.hpp"

namespace bullseye {

namespace {

// The lumen's bounding box grown by `margin` voxels, so that every lumen voxel's
// nearest outside voxel and every wall point near a reached voxel is inside it.
LabelVolume croppedLumen(const LabelVolume& lumen, int margin) {
  const auto bounds = nonZeroBounds(lumen);
  if (!bounds)
    throw std::invalid_argument("scope reach: the airway lumen is empty");
  const Eigen::Vector3i lo = bounds->first - Eigen::Vector3i::Constant(margin);
  const Eigen::Vector3i hi = bounds->second + Eigen::Vector3i::Constant(margin);
  return cropVolume(lumen, lo, hi);
}

}  // namespace

ScopeReach scopeReach(const LabelVolume& full_lumen, const TriangleMesh& wall,
                      const ScopeReachOptions& options) {
  if (!(options.outer_diameter_mm > 0.0) || !std::isfinite(options.outer_diameter_mm))
    throw std::invalid_argument("scope reach: the outer diameter must be > 0");
  const double radius = 0.5 * options.outer_diameter_mm;
  const double fine = full_lumen.grid.spacing.minCoeff();
  const double coarse = full_lumen.grid.spacing.maxCoeff();
  const double reach_mm = radius + 2.0 * coarse;
  const LabelVolume lumen = croppedLumen(
      full_lumen, 2 + static_cast<int>(std::ceil(reach_mm / full_lumen.grid.spacing.minCoeff())));
  const GridGeometry& g = lumen.grid;

  LabelVolume outside(g, 0);
  for (std::size_t v = 0; v < lumen.data.size(); ++v)
    outside.data[v] = lumen.data[v] == 0 ? 1 : 0;
  const ScalarVolume free_radius = euclideanDistanceTransform(outside, options.threads);

  // The superior end: RAS z grows superior.
  double top = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i)
        if (lumen.at(i, j, k) != 0)
          top = std::max(top, g.rasFromIndex(Eigen::Vector3d(i, j, k)).z());

  const auto fits = [&](std::size_t v) {
    return lumen.data[v] != 0 && free_radius.data[v] - 0.5 * fine >= radius;
  };
  ScopeReach result;
  LabelVolume reached(g, 0);
  std::vector<Eigen::Vector3i> frontier;
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const std::size_t v = g.linearIndex(i, j, k);
        if (fits(v) &&
            g.rasFromIndex(Eigen::Vector3d(i, j, k)).z() >= top - options.seed_depth_mm) {
          reached.data[v] = 1;
          frontier.emplace_back(i, j, k);
        }
      }
  result.seed_voxels = frontier.size();
  while (!frontier.empty()) {
    const Eigen::Vector3i p = frontier.back();
    frontier.pop_back();
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const Eigen::Vector3i q = p + Eigen::Vector3i(di, dj, dk);
          if (!g.inBounds(q.x(), q.y(), q.z()))
            continue;
          const std::size_t v = g.linearIndex(q.x(), q.y(), q.z());
          if (reached.data[v] == 0 && fits(v)) {
            reached.data[v] = 1;
            frontier.push_back(q);
          }
        }
  }
  result.reached_voxels =
      static_cast<std::size_t>(std::count(reached.data.begin(), reached.data.end(), 1));

  result.reached.assign(wall.triangleCount(), false);
  if (result.reached_voxels == 0)
    return result;
  const ScalarVolume to_reached = euclideanDistanceTransform(reached, options.threads);
  for (std::size_t t = 0; t < wall.triangleCount(); ++t) {
    const Eigen::Vector3d ijk = g.indexFromRas(wall.centroid(t));
    const int i = static_cast<int>(std::lround(ijk.x()));
    const int j = static_cast<int>(std::lround(ijk.y()));
    const int k = static_cast<int>(std::lround(ijk.z()));
    result.reached[t] = g.inBounds(i, j, k) && to_reached.at(i, j, k) <= reach_mm;
  }
  return result;
}

}  // namespace bullseye
