#include "env/distance_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "env/parallel_lines.hpp"
#include "env/volume_ops.hpp"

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

// The 1-D transform of one line: result[q] = min_p values[p] + ((q - p) * spacing)^2,
// the lower envelope of the parabolas rooted at the samples. Infinite samples (no
// obstacle seen yet) root no parabola; a line that is all infinite stays so.
void transformLine(const double* values, double* result, int length, double spacing,
                   LineScratch& scratch) {
  int* apex = scratch.apex.data();
  double* boundary = scratch.boundary.data();
  int top = -1;  // index of the last parabola on the envelope
  for (int q = 0; q < length; ++q) {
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
    std::fill(result, result + length, kInfinity);
    return;
  }
  boundary[top + 1] = kInfinity;
  int piece = 0;
  for (int q = 0; q < length; ++q) {
    const double xq = q * spacing;
    while (boundary[piece + 1] < xq)
      ++piece;
    const double offset = xq - apex[piece] * spacing;
    result[q] = offset * offset + values[apex[piece]];
  }
}

// One pass of the transform along index axis `axis` of the whole volume.
void transformAxis(std::vector<float>& data, const GridGeometry& grid, int axis,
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
          for (int q = 0; q < length; ++q) {
            const float* sample = corner + static_cast<std::size_t>(q) * stride;
            for (int l = 0; l < count; ++l)
              s.group[static_cast<std::size_t>(l * length + q)] =
                  static_cast<double>(sample[static_cast<std::size_t>(l) * step]);
          }
          for (int l = 0; l < count; ++l) {
            const auto offset = static_cast<std::size_t>(l * length);
            transformLine(&s.group[offset], &s.result[offset], length, spacing, s);
          }
          for (int q = 0; q < length; ++q) {
            float* sample = corner + static_cast<std::size_t>(q) * stride;
            for (int l = 0; l < count; ++l)
              sample[static_cast<std::size_t>(l) * step] =
                  static_cast<float>(s.result[static_cast<std::size_t>(l * length + q)]);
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
  for (std::size_t v = 0; v < count; ++v)
    result.data[v] = obstacles.data[v] != 0 ? 0.0F : std::numeric_limits<float>::infinity();

  std::vector<LineScratch> scratch(static_cast<std::size_t>(workers),
                                   LineScratch(grid.size.maxCoeff()));
  for (int axis = 0; axis < 3; ++axis)
    transformAxis(result.data, grid, axis, scratch);

  parallelForBlocks(count, workers, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t v = begin; v < end; ++v)
      result.data[v] = std::sqrt(result.data[v]);
  });
  return result;
}

DistanceFieldClearance::DistanceFieldClearance(ScalarVolume distances)
    : distances_(std::move(distances)) {
  validateVolume(distances_, "distance volume");
  for (std::size_t v = 0; v < distances_.data.size(); ++v) {
    float& d = distances_.data[v];
    if (std::isnan(d) || d < 0.0F) {
      std::ostringstream msg;
      msg << "distance volume value " << d << " at voxel " << v << " is not a distance (>= 0)";
      throw std::invalid_argument(msg.str());
    }
    if (std::isinf(d))
      d = static_cast<float>(kUnboundedMm);
  }
  const GridGeometry& grid = distances_.grid;
  index_map_ = GridIndexMap(grid);
  resolution_ = grid.spacing.minCoeff();
  last_cell_ = (grid.size - Eigen::Vector3i::Constant(2)).cwiseMax(0);
  const std::size_t strides[3] = {
      1, static_cast<std::size_t>(grid.size.x()),
      static_cast<std::size_t>(grid.size.x()) * static_cast<std::size_t>(grid.size.y())};
  for (int a = 0; a < 3; ++a)
    step_[a] = grid.size[a] > 1 ? strides[a] : 0;
}

double DistanceFieldClearance::clearance(const Eigen::Vector3d& ras) const {
  const Eigen::Vector3d ijk = index_map_.indexFromRas(ras);
  if (!index_map_.withinCentres(ijk))
    return 0.0;
  int cell[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::max(ijk[a], 0.0);
    cell[a] = std::min(static_cast<int>(x), last_cell_[a]);
    t[a] = x - cell[a];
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

std::unique_ptr<ClearanceField> makeDistanceFieldClearance(const LabelVolume& obstacles,
                                                           int threads) {
  return std::make_unique<DistanceFieldClearance>(euclideanDistanceTransform(obstacles, threads));
}

}  // namespace bullseye
