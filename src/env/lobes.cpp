#include "env/lobes.hpp"

#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/distance_field.hpp"
#include "env/grid_index_map.hpp"
#include "env/volume_ops.hpp"
#include "parallel_for.hpp"

namespace bullseye {

namespace {

void requireSameGrid(const LabelVolume& a, const LabelVolume& b, const std::string& what) {
  validateVolume(b, what);
  if (!b.grid.matches(a.grid, 0.0))
    throw std::invalid_argument(what + " is not on the lobes' grid");
}

// 1 where the distance to the nearest non-zero voxel of `mask` is at most `radius`.
LabelVolume dilated(const LabelVolume& mask, double radius_mm, int threads) {
  const ScalarVolume distance = euclideanDistanceTransform(mask, threads);
  LabelVolume out(mask.grid, 0);
  for (std::size_t i = 0; i < out.data.size(); ++i)
    out.data[i] = distance.data[i] <= radius_mm ? 1 : 0;
  return out;
}

// Closes `mask` by a ball of radius r on voxel centres: adds the voxels of its dilation
// by r that lie farther than r from the dilation's outside. Voxels beyond the grid are
// not outside, as in openWithBall: a lobe cut by the image's edge is taken to go on.
void closeInPlace(LabelVolume& mask, double radius_mm, int threads) {
  if (radius_mm <= 0.0)
    return;
  const LabelVolume grown = dilated(mask, radius_mm, threads);
  LabelVolume outside(mask.grid, 0);
  for (std::size_t i = 0; i < mask.data.size(); ++i)
    outside.data[i] = grown.data[i] == 0 ? 1 : 0;
  const ScalarVolume to_outside = euclideanDistanceTransform(outside, threads);
  for (std::size_t i = 0; i < mask.data.size(); ++i)
    mask.data[i] =
        mask.data[i] != 0 || (grown.data[i] != 0 && to_outside.data[i] > radius_mm) ? 1 : 0;
}

// Voxels outside `mask` that no 4-connected path of outside voxels joins to the
// border of their slice across `axis`: what the mask encloses in that slice.
LabelVolume enclosedInSlices(const LabelVolume& mask, int axis, int threads) {
  const Eigen::Vector3i n = mask.grid.size;
  const int u_axis = (axis + 1) % 3;
  const int v_axis = (axis + 2) % 3;
  const int nu = n[u_axis];
  const int nv = n[v_axis];
  LabelVolume enclosed(mask.grid, 0);
  parallelForBlocks(static_cast<std::size_t>(n[axis]), threads,
                    [&](std::size_t begin, std::size_t end, int) {
                      std::vector<std::uint8_t> open(static_cast<std::size_t>(nu) * nv);
                      std::vector<int> queue;
                      for (std::size_t s = begin; s < end; ++s) {
                        const auto index = [&](int u, int v) {
                          Eigen::Vector3i ijk;
                          ijk[axis] = static_cast<int>(s);
                          ijk[u_axis] = u;
                          ijk[v_axis] = v;
                          return mask.grid.linearIndex(ijk.x(), ijk.y(), ijk.z());
                        };
                        std::fill(open.begin(), open.end(), 0);
                        queue.clear();
                        const auto visit = [&](int u, int v) {
                          const std::size_t p = static_cast<std::size_t>(u) + nu * v;
                          if (open[p] || mask.data[index(u, v)] != 0)
                            return;
                          open[p] = 1;
                          queue.push_back(static_cast<int>(p));
                        };
                        for (int u = 0; u < nu; ++u) {
                          visit(u, 0);
                          visit(u, nv - 1);
                        }
                        for (int v = 0; v < nv; ++v) {
                          visit(0, v);
                          visit(nu - 1, v);
                        }
                        for (std::size_t q = 0; q < queue.size(); ++q) {
                          const int u = queue[q] % nu;
                          const int v = queue[q] / nu;
                          if (u > 0)
                            visit(u - 1, v);
                          if (u + 1 < nu)
                            visit(u + 1, v);
                          if (v > 0)
                            visit(u, v - 1);
                          if (v + 1 < nv)
                            visit(u, v + 1);
                        }
                        for (int v = 0; v < nv; ++v)
                          for (int u = 0; u < nu; ++u) {
                            const std::size_t i = index(u, v);
                            if (mask.data[i] == 0 && !open[static_cast<std::size_t>(u) + nu * v])
                              enclosed.data[i] = 1;
                          }
                      }
                    });
  return enclosed;
}

// The linear offsets of the 6-neighbours and whether each exists, for voxel (i, j, k).
struct Neighbours {
  std::array<std::size_t, 6> index{};
  std::array<bool, 6> present{};
};

Neighbours neighboursOf(const GridGeometry& grid, int i, int j, int k) {
  constexpr int kSteps[6][3] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
  Neighbours n;
  for (int s = 0; s < 6; ++s) {
    const int a = i + kSteps[s][0], b = j + kSteps[s][1], c = k + kSteps[s][2];
    n.present[s] = grid.inBounds(a, b, c);
    if (n.present[s])
      n.index[s] = grid.linearIndex(a, b, c);
  }
  return n;
}

}  // namespace

LabelVolume lungFromLobes(const LabelVolume& lobes, const LabelVolume& airways,
                          const LabelVolume& vessels, const LungFromLobesOptions& options) {
  validateVolume(lobes, "lobe map");
  requireSameGrid(lobes, airways, "airway map");
  requireSameGrid(lobes, vessels, "vessel map");
  const double r = options.closing_radius_mm;
  if (!(r >= 0.0) || !std::isfinite(r))
    throw std::invalid_argument("lobe closing radius must be >= 0 mm, got " + std::to_string(r));
  const std::size_t count = lobes.data.size();
  LabelVolume tubes(lobes.grid, 0);  // airway lumen and vessels
  for (std::size_t i = 0; i < count; ++i)
    tubes.data[i] = airways.data[i] != 0 || vessels.data[i] != 0 ? 1 : 0;

  // 1. The lobes and the tubes within r of them.
  LabelVolume lung(lobes.grid, 0);
  {
    LabelVolume in_lobe(lobes.grid, 0);
    for (std::size_t i = 0; i < count; ++i)
      in_lobe.data[i] = lobes.data[i] != 0 ? 1 : 0;
    const LabelVolume near_lobe = dilated(in_lobe, r, options.threads);
    for (std::size_t i = 0; i < count; ++i)
      lung.data[i] = in_lobe.data[i] != 0 || (tubes.data[i] != 0 && near_lobe.data[i] != 0) ? 1 : 0;
  }
  // 2. Closed.
  closeInPlace(lung, r, options.threads);
  // 3. The tubes the closed lung encloses in a slice of any of the three orientations,
  // and closed again: the wall between such a lumen and its lobe is a seam now.
  LabelVolume enclosed_tubes(lobes.grid, 0);
  for (int axis = 0; axis < 3; ++axis) {
    const LabelVolume enclosed = enclosedInSlices(lung, axis, options.threads);
    for (std::size_t i = 0; i < count; ++i)
      enclosed_tubes.data[i] |= enclosed.data[i] != 0 && tubes.data[i] != 0 ? 1 : 0;
  }
  for (std::size_t i = 0; i < count; ++i)
    lung.data[i] |= enclosed_tubes.data[i];
  closeInPlace(lung, r, options.threads);
  return lung;
}

LabelVolume lobeTerritories(const LabelVolume& lobes, const LabelVolume& lung) {
  validateVolume(lobes, "lobe map");
  requireSameGrid(lobes, lung, "lung map");
  const GridGeometry& grid = lobes.grid;
  LabelVolume territory(grid, 0);
  std::vector<std::size_t> frontier;
  for (std::size_t i = 0; i < lobes.data.size(); ++i) {
    if (lobes.data[i] != 0 && lung.data[i] != 0) {
      territory.data[i] = lobes.data[i];
      frontier.push_back(i);
    }
  }
  const auto nx = static_cast<std::size_t>(grid.size.x());
  const auto ny = static_cast<std::size_t>(grid.size.y());
  std::vector<std::size_t> next;
  while (!frontier.empty()) {
    next.clear();
    for (std::size_t v : frontier) {
      const int i = static_cast<int>(v % nx);
      const int j = static_cast<int>((v / nx) % ny);
      const int k = static_cast<int>(v / (nx * ny));
      const Neighbours n = neighboursOf(grid, i, j, k);
      for (int s = 0; s < 6; ++s) {
        if (!n.present[s])
          continue;
        const std::size_t w = n.index[s];
        if (territory.data[w] == 0 && lung.data[w] != 0) {
          territory.data[w] = territory.data[v];
          next.push_back(w);
        }
      }
    }
    frontier.swap(next);
  }
  return territory;
}

LabelVolume lobeBoundaries(const LabelVolume& territories, const LabelVolume& excluded) {
  validateVolume(territories, "lobe territories");
  requireSameGrid(territories, excluded, "excluded map");
  const GridGeometry& grid = territories.grid;
  LabelVolume boundary(grid, 0);
  for (int k = 0; k < grid.size.z(); ++k)
    for (int j = 0; j < grid.size.y(); ++j)
      for (int i = 0; i < grid.size.x(); ++i) {
        const std::size_t v = grid.linearIndex(i, j, k);
        const std::uint8_t own = territories.data[v];
        if (own == 0 || excluded.data[v] != 0)
          continue;
        const Neighbours n = neighboursOf(grid, i, j, k);
        for (int s = 0; s < 6; ++s) {
          if (n.present[s] && territories.data[n.index[s]] != 0 &&
              territories.data[n.index[s]] != own) {
            boundary.data[v] = 1;
            break;
          }
        }
      }
  return boundary;
}

std::uint8_t nearestTerritory(const LabelVolume& territories, const Eigen::Vector3d& ras,
                              double max_mm) {
  const GridGeometry& grid = territories.grid;
  const Eigen::Vector3d centre = GridIndexMap(grid).indexFromRas(ras);
  if (!centre.allFinite() || !(max_mm >= 0.0))
    return 0;
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    const double reach = max_mm / grid.spacing[a];
    lo[a] = std::max(0, static_cast<int>(std::floor(centre[a] - reach)));
    hi[a] = std::min(grid.size[a] - 1, static_cast<int>(std::ceil(centre[a] + reach)));
  }
  std::uint8_t best = 0;
  double best_squared = max_mm * max_mm;
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const std::uint8_t t = territories.at(i, j, k);
        if (t == 0)
          continue;
        const double squared =
            (Eigen::Vector3d(i, j, k) - centre).cwiseProduct(grid.spacing).squaredNorm();
        if (squared < best_squared || (best == 0 && squared <= best_squared)) {
          best = t;
          best_squared = squared;
        }
      }
  return best;
}

}  // namespace bullseye
