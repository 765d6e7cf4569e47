#include "env/distance_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "env/volume_ops.hpp"
#include "parallel_for.hpp"

namespace bullseye {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Lines are gathered into contiguous buffers in groups of this many neighbours
// along the fastest index axis, so a strided pass reads and writes whole cache lines
// instead of one float per line.
constexpr int kLinesPerGroup = 16;

// Per-thread buffers of the 1-D transform, sized for the longest line.
struct LineScratch {
  explicit LineScratch(int longest)
      : group(static_cast<std::size_t>(longest) * kLinesPerGroup),
        apex(static_cast<std::size_t>(longest)),
        boundary(static_cast<std::size_t>(longest) + 1),
        result(static_cast<std::size_t>(longest) * kLinesPerGroup) {}
  std::vector<double> group;     // squared distances of a group of lines, line-major
  std::vector<int> apex;         // sample index of each parabola on the envelope
  std::vector<double> boundary;  // mm position where envelope parabola k starts
  std::vector<double> result;    // the transformed group, line-major
};

// The 1-D transform of samples [lo, hi] of a line, written for [from, to] only:
// result[q] = min_p values[p] + ((q - p) * spacing)^2 over p in [lo, hi], the lower
// envelope of the parabolas rooted at the samples. Infinite samples (no obstacle
// seen yet) root no parabola; a piece that is all infinite stays so.
void transformPiece(const double* values, double* result, int lo, int hi, int from, int to,
                    double spacing, LineScratch& scratch) {
  int* apex = scratch.apex.data();
  double* boundary = scratch.boundary.data();
  int top = -1;  // index of the last parabola on the envelope
  for (int q = lo; q <= hi; ++q) {
    const double fq = values[q];
    if (fq == kInfinity)
      continue;
    const double xq = q * spacing;
    double start = -kInfinity;
    while (top >= 0) {
      const double xp = apex[top] * spacing;
      // Where parabola q drops below the envelope's last parabola.
      start = ((fq + xq * xq) - (values[apex[top]] + xp * xp)) / (2.0 * (xq - xp));
      if (start > boundary[top])
        break;
      --top;  // parabola top is nowhere lowest: q covers all of its interval
    }
    if (top < 0)
      start = -kInfinity;
    ++top;
    apex[top] = q;
    boundary[top] = start;
  }
  if (top < 0) {
    std::fill(result + from, result + to + 1, kInfinity);
    return;
  }
  boundary[top + 1] = kInfinity;
  int piece = 0;
  for (int q = from; q <= to; ++q) {
    const double xq = q * spacing;
    while (boundary[piece + 1] < xq)
      ++piece;
    const double offset = xq - apex[piece] * spacing;
    result[q] = offset * offset + values[apex[piece]];
  }
}

// The 1-D transform of one line: result[q] = min_p values[p] + ((q - p) * spacing)^2.
// For q on one side of a zero sample p (an obstacle voxel), every sample beyond p is
// higher at q than p's parabola, since values are >= 0: so each run of non-zero
// samples needs only itself and the zeros bounding it, and zeros stay zero. On a
// lung, where most voxels are obstacles, this skips most of the envelope work; the
// minimum is the same.
void transformLine(const double* values, double* result, int length, double spacing,
                   LineScratch& scratch) {
  int q = 0;
  while (q < length) {
    if (values[q] == 0.0) {
      result[q++] = 0.0;
      continue;
    }
    const int first = q;
    while (q < length && values[q] != 0.0)
      ++q;
    transformPiece(values, result, std::max(0, first - 1), std::min(length - 1, q), first, q - 1,
                   spacing, scratch);
  }
}

// One pass of the transform along index axis `axis` of the whole volume; the last
// pass (`take_roots`) stores the square roots, the distances.
void transformAxis(std::vector<float>& data, const GridGeometry& grid, int axis, bool take_roots,
                   std::vector<LineScratch>& scratch) {
  const std::size_t strides[3] = {
      1, static_cast<std::size_t>(grid.size.x()),
      static_cast<std::size_t>(grid.size.x()) * static_cast<std::size_t>(grid.size.y())};
  // Lines are numbered by the two other axes, the faster-varying one first; groups
  // of neighbours along it share cache lines when the pass axis is not i.
  const int across = axis == 0 ? 1 : 0;
  const int outer = axis == 2 ? 1 : 2;
  const int across_count = grid.size[across];
  const int groups_per_row = (across_count + kLinesPerGroup - 1) / kLinesPerGroup;
  const std::size_t groups =
      static_cast<std::size_t>(groups_per_row) * static_cast<std::size_t>(grid.size[outer]);
  const int length = grid.size[axis];
  const std::size_t stride = strides[axis];
  const double spacing = grid.spacing[axis];
  float* base = data.data();
  parallelForBlocks(
      groups, static_cast<int>(scratch.size()),
      [&](std::size_t begin, std::size_t end, int worker) {
        LineScratch& s = scratch[static_cast<std::size_t>(worker)];
        for (std::size_t g = begin; g < end; ++g) {
          const int first =
              static_cast<int>(g % static_cast<std::size_t>(groups_per_row)) * kLinesPerGroup;
          const int count = std::min(kLinesPerGroup, across_count - first);
          float* corner = base + static_cast<std::size_t>(first) * strides[across] +
                          (g / static_cast<std::size_t>(groups_per_row)) * strides[outer];
          const std::size_t step = strides[across];
          bool any_free = false;
          for (int q = 0; q < length; ++q) {
            const float* sample = corner + static_cast<std::size_t>(q) * stride;
            for (int l = 0; l < count; ++l) {
              const float value = sample[static_cast<std::size_t>(l) * step];
              any_free |= value != 0.0F;
              s.group[static_cast<std::size_t>(l * length + q)] = static_cast<double>(value);
            }
          }
          // Lines of obstacle voxels only (most of a lung's box outside the lung)
          // stay 0: nothing to transform or write back.
          if (!any_free)
            continue;
          for (int l = 0; l < count; ++l) {
            const auto offset = static_cast<std::size_t>(l * length);
            transformLine(&s.group[offset], &s.result[offset], length, spacing, s);
          }
          for (int q = 0; q < length; ++q) {
            float* sample = corner + static_cast<std::size_t>(q) * stride;
            for (int l = 0; l < count; ++l) {
              const auto squared =
                  static_cast<float>(s.result[static_cast<std::size_t>(l * length + q)]);
              sample[static_cast<std::size_t>(l) * step] =
                  take_roots ? std::sqrt(squared) : squared;
            }
          }
        }
      });
}

}  // namespace

ScalarVolume euclideanDistanceTransform(const LabelVolume& obstacles, int threads) {
  validateVolume(obstacles, "obstacle mask");
  const int workers = resolveThreadCount(threads);
  const GridGeometry& grid = obstacles.grid;

  ScalarVolume result(grid);
  const std::size_t count = grid.voxelCount();
  parallelForBlocks(count, workers, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t v = begin; v < end; ++v)
      result.data[v] = obstacles.data[v] != 0 ? 0.0F : std::numeric_limits<float>::infinity();
  });

  std::vector<LineScratch> scratch(static_cast<std::size_t>(workers),
                                   LineScratch(grid.size.maxCoeff()));
  for (int axis = 0; axis < 3; ++axis)
    transformAxis(result.data, grid, axis, axis == 2, scratch);
  return result;
}

DistanceFieldClearance::DistanceFieldClearance(ScalarVolume distances, int threads)
    : distances_(std::move(distances)) {
  validateVolume(distances_, "distance volume");
  // Checked on every core; the error names the first bad voxel whatever the threads.
  const int workers = resolveThreadCount(threads);
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> first_bad(static_cast<std::size_t>(workers), kNone);
  parallelForBlocks(distances_.data.size(), workers,
                    [&](std::size_t begin, std::size_t end, int block) {
                      for (std::size_t v = begin; v < end; ++v) {
                        float& d = distances_.data[v];
                        if (std::isnan(d) || d < 0.0F) {
                          first_bad[static_cast<std::size_t>(block)] = v;
                          return;
                        }
                        if (std::isinf(d))
                          d = static_cast<float>(kUnboundedMm);
                      }
                    });
  const std::size_t bad = *std::min_element(first_bad.begin(), first_bad.end());
  if (bad != kNone) {
    std::ostringstream msg;
    msg << "distance volume value " << distances_.data[bad] << " at voxel " << bad
        << " is not a distance (>= 0)";
    throw std::invalid_argument(msg.str());
  }
  const GridGeometry& grid = distances_.grid;
  index_map_ = GridIndexMap(grid);
  resolution_ = grid.spacing.minCoeff();
  spacing_ = grid.spacing;
  last_cell_ = (grid.size - Eigen::Vector3i::Constant(2)).cwiseMax(0);
  const std::size_t strides[3] = {
      1, static_cast<std::size_t>(grid.size.x()),
      static_cast<std::size_t>(grid.size.x()) * static_cast<std::size_t>(grid.size.y())};
  for (int a = 0; a < 3; ++a)
    step_[a] = grid.size[a] > 1 ? strides[a] : 0;
}

double DistanceFieldClearance::interpolated(const Eigen::Vector3d& ras) const {
  const Eigen::Vector3d ijk = index_map_.indexFromRas(ras);
  if (!index_map_.withinCentres(ijk))
    return 0.0;
  int cell[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::max(ijk[a], 0.0);
    cell[a] = std::min(static_cast<int>(x), last_cell_[a]);
    t[a] = step_[a] == 0 ? 0.0 : x - cell[a];
  }
  const float* v = &distances_.data[distances_.grid.linearIndex(cell[0], cell[1], cell[2])];
  const std::size_t sx = step_[0];
  const std::size_t sy = step_[1];
  const std::size_t sz = step_[2];
  const auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
  const double c00 = lerp(v[0], v[sx], t[0]);
  const double c10 = lerp(v[sy], v[sy + sx], t[0]);
  const double c01 = lerp(v[sz], v[sz + sx], t[0]);
  const double c11 = lerp(v[sz + sy], v[sz + sy + sx], t[0]);
  return lerp(lerp(c00, c10, t[1]), lerp(c01, c11, t[1]), t[2]);
}

DistanceFieldClearance::Bound DistanceFieldClearance::bound(const Eigen::Vector3d& ras) const {
  Bound result;
  const Eigen::Vector3d ijk = index_map_.indexFromRas(ras);
  if (!index_map_.withinCentres(ijk))
    return result;
  result.inside = true;
  // Inside an obstacle voxel (its nearest centre is one) the clearance is 0, as the
  // k-d tree's: the voxel is solid, not a point.
  const Eigen::Vector3i nearest = GridIndexMap::nearestVoxel(ijk).cwiseMax(0).cwiseMin(
      distances_.grid.size - Eigen::Vector3i::Ones());
  if (distances_.at(nearest.x(), nearest.y(), nearest.z()) == 0.0F)
    return result;
  int cell[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::max(ijk[a], 0.0);
    cell[a] = std::min(static_cast<int>(x), last_cell_[a]);
    t[a] = step_[a] == 0 ? 0.0 : std::min(1.0, x - cell[a]);
  }
  const float* v = &distances_.data[distances_.grid.linearIndex(cell[0], cell[1], cell[2])];
  const std::size_t offsets[8] = {0,
                                  step_[0],
                                  step_[1],
                                  step_[1] + step_[0],
                                  step_[2],
                                  step_[2] + step_[0],
                                  step_[2] + step_[1],
                                  step_[2] + step_[1] + step_[0]};
  double spread = 0.0;  // S = sum_a t_a (1 - t_a) h_a^2 = sum_j w_j B_j^2
  double farthest2 = 0.0;
  double near[3];
  double far[3];
  for (int a = 0; a < 3; ++a) {
    const double h = spacing_[a];
    spread += t[a] * (1.0 - t[a]) * h * h;
    near[a] = t[a] * h;
    far[a] = (1.0 - t[a]) * h;
    const double longest = std::max(near[a], far[a]);
    farthest2 += longest * longest;
  }
  const auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
  const double c00 = lerp(v[offsets[0]], v[offsets[1]], t[0]);
  const double c10 = lerp(v[offsets[2]], v[offsets[3]], t[0]);
  const double c01 = lerp(v[offsets[4]], v[offsets[5]], t[0]);
  const double c11 = lerp(v[offsets[6]], v[offsets[7]], t[0]);
  const double value = lerp(lerp(c00, c10, t[1]), lerp(c01, c11, t[1]), t[2]);
  if (spread <= 0.0) {
    result.certified = value;  // at a voxel centre (or on a grid line between two): exact
    return result;
  }
  const double lipschitz = std::sqrt(spread);
  double error = lipschitz;
  const double lower = value - lipschitz;
  const double farthest = std::sqrt(farthest2);
  if (lower > farthest)
    error = std::min(error, spread / (2.0 * (lower - farthest)));
  result.error_bound = error;
  result.certified = std::max(0.0, value - error);
  return result;
}

double DistanceFieldClearance::refine(const Eigen::Vector3d& ras, const Bound& b) const {
  if (!b.inside || b.error_bound <= kExactRefinementErrorMm ||
      b.certified >= kExactRefinementWithinMm)
    return b.certified;
  // f(x) <= f(c_j) + |x - c_j| for every corner: the search radius.
  const Eigen::Vector3d ijk = index_map_.indexFromRas(ras);
  double upper = std::numeric_limits<double>::infinity();
  for (int j = 0; j < 8; ++j) {
    int corner[3];
    double distance2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const int base = std::min(static_cast<int>(std::max(ijk[a], 0.0)), last_cell_[a]);
      corner[a] = std::min(base + ((j >> a) & 1), distances_.grid.size[a] - 1);
      const double along = (ijk[a] - corner[a]) * spacing_[a];
      distance2 += along * along;
    }
    upper = std::min(upper, static_cast<double>(distances_.at(corner[0], corner[1], corner[2])) +
                                std::sqrt(distance2));
  }
  // The stored distances are floats: widen the search past their rounding so the
  // nearest centre is never missed (none found keeps the certified bound).
  const double exact = exactWithin(ras, upper * (1.0 + 1e-6) + 1e-9);
  return exact < std::numeric_limits<double>::infinity() ? exact : b.certified;
}

double DistanceFieldClearance::clearance(const Eigen::Vector3d& ras) const {
  return refine(ras, bound(ras));
}

double DistanceFieldClearance::clearanceAtLeast(const Eigen::Vector3d& ras, double needed) const {
  const Bound b = bound(ras);
  return b.certified >= needed ? b.certified : refine(ras, b);
}

double DistanceFieldClearance::clearanceAtMost(const Eigen::Vector3d& ras, double needed) const {
  return exactWithin(ras, needed);
}

double DistanceFieldClearance::exactWithin(const Eigen::Vector3d& ras, double search_mm) const {
  const Eigen::Vector3d ijk = index_map_.indexFromRas(ras);
  const GridGeometry& grid = distances_.grid;
  int lo[3];
  int hi[3];
  for (int a = 0; a < 3; ++a) {
    const double reach = search_mm / spacing_[a];
    lo[a] = std::max(0, static_cast<int>(std::ceil(ijk[a] - reach)));
    hi[a] = std::min(grid.size[a] - 1, static_cast<int>(std::floor(ijk[a] + reach)));
  }
  double best2 = search_mm * search_mm;
  bool found = false;
  for (int k = lo[2]; k <= hi[2]; ++k) {
    const double dz = (k - ijk[2]) * spacing_[2];
    const double dz2 = dz * dz;
    if (dz2 > best2)
      continue;
    for (int j = lo[1]; j <= hi[1]; ++j) {
      const double dy = (j - ijk[1]) * spacing_[1];
      const double dyz2 = dz2 + dy * dy;
      if (dyz2 > best2)
        continue;
      const float* row = &distances_.data[grid.linearIndex(0, j, k)];
      for (int i = lo[0]; i <= hi[0]; ++i) {
        if (row[i] != 0.0F)
          continue;
        const double dx = (i - ijk[0]) * spacing_[0];
        const double d2 = dyz2 + dx * dx;
        if (d2 <= best2) {
          best2 = d2;
          found = true;
        }
      }
    }
  }
  return found ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
}

std::unique_ptr<ClearanceField> makeDistanceFieldClearance(const LabelVolume& obstacles,
                                                           int threads) {
  return std::make_unique<DistanceFieldClearance>(euclideanDistanceTransform(obstacles, threads),
                                                  threads);
}

}  // namespace bullseye
