#include "env/wall_potential.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "parallel_for.hpp"

namespace bullseye {

namespace {

// The clearance term alone: cheap, and an upper bound of the potential.
double clearanceCap(const Environment& environment, const Eigen::Vector3d& point) {
  return std::max(0.0, environment.clearance->clearance(point) - environment.collisionDistance());
}

double potentialAt(const Environment& environment, const Eigen::Vector3d& point, double cap) {
  if (cap <= 0.0)
    return 0.0;
  return std::min(cap, environment.surface->lumenWidth(point));
}

}  // namespace

double trianglePotential(const Environment& environment, int triangle) {
  const Eigen::Vector3d c =
      environment.surface->mesh().centroid(static_cast<std::size_t>(triangle));
  return potentialAt(environment, c, clearanceCap(environment, c));
}

double pointPotential(const Environment& environment, const Eigen::Vector3d& wall_point) {
  return potentialAt(environment, wall_point, clearanceCap(environment, wall_point));
}

std::vector<double> wallPotential(const Environment& environment, int threads) {
  std::vector<double> potential(environment.surface->triangleCount());
  parallelForBlocks(potential.size(), threads, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t t = begin; t < end; ++t)
      potential[t] = trianglePotential(environment, static_cast<int>(t));
  });
  return potential;
}

TargetCeiling targetCeiling(const Environment& environment, const Eigen::Vector3d& target) {
  const TriangleMesh& mesh = environment.surface->mesh();
  const double reach = environment.needle.max_length_mm;
  // Branch and bound: the clearance term bounds the potential from above, so the
  // airway's width (a ray cast) is needed only while that bound beats the best.
  std::vector<std::pair<double, int>> candidates;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Eigen::Vector3d c = mesh.centroid(t);
    if ((c - target).norm() <= reach)
      candidates.emplace_back(clearanceCap(environment, c), static_cast<int>(t));
  }
  // Larger bounds first; among equal bounds the lower triangle index (deterministic).
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  TargetCeiling best;
  for (const auto& [cap, t] : candidates) {
    if (cap <= best.ceiling_mm && best.triangle >= 0)
      break;
    const double potential =
        potentialAt(environment, mesh.centroid(static_cast<std::size_t>(t)), cap);
    if (best.triangle < 0 || potential > best.ceiling_mm) {
      best.ceiling_mm = potential;
      best.triangle = t;
    }
  }
  return best;
}

}  // namespace bullseye
