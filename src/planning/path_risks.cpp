#include "planning/path_risks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <queue>
#include <stdexcept>

#include "env/brute_force_clearance.hpp"
#include "env/grid_index_map.hpp"
#include "env/structure_mask.hpp"
#include "env/volume_ops.hpp"
#ifdef BULLSEYE_HAVE_NANOFLANN
#include "env/kdtree_clearance.hpp"
#endif

namespace bullseye {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The exact distance to the nearest voxel centre of a mask (0 where the nearest
// voxel is in it): the k-d tree when this build has nanoflann, else a scan.
std::unique_ptr<ClearanceField> exactDistanceTo(const LabelVolume& mask) {
#ifdef BULLSEYE_HAVE_NANOFLANN
  return std::make_unique<KdTreeClearance>(mask);
#else
  return std::make_unique<BruteForceClearance>(mask);
#endif
}

// The index box of every voxel within `radius_mm` of any of `points`: the direction
// matrix is orthonormal, so an index offset along axis a is at most the distance
// over that axis' spacing.
std::pair<Eigen::Vector3i, Eigen::Vector3i> boxAround(const std::vector<Eigen::Vector3d>& points,
                                                      const GridGeometry& grid, double radius_mm) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInfinity);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-kInfinity);
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d ijk = grid.indexFromRas(p);
    lo = lo.cwiseMin(ijk);
    hi = hi.cwiseMax(ijk);
  }
  Eigen::Vector3i box_lo;
  Eigen::Vector3i box_hi;
  for (int a = 0; a < 3; ++a) {
    const double reach = radius_mm / grid.spacing[a] + 1.0;
    box_lo[a] = std::max(0, static_cast<int>(std::floor(lo[a] - reach)));
    box_hi[a] = std::min(grid.size[a], static_cast<int>(std::ceil(hi[a] + reach)) + 1);
  }
  return {box_lo, box_hi};
}

std::uint8_t valueAt(const LabelVolume& volume, const GridIndexMap& map, const Eigen::Vector3d& p) {
  const Eigen::Vector3i v = GridIndexMap::nearestVoxel(map.indexFromRas(p));
  if (!volume.grid.inBounds(v.x(), v.y(), v.z()))
    return structure::kOutsideLung;  // beyond the domain: not parenchyma
  return volume.at(v.x(), v.y(), v.z());
}

// The stretches inside an airway lumen after the plan has left the lumen it starts
// from (farther than `contact_mm` from every lumen voxel centre).
std::vector<AirwayCrossing> airwayCrossings(const std::vector<PlanSample>& samples,
                                            const std::vector<Eigen::Vector3d>& points,
                                            const LabelVolume& window,
                                            const LabelVolume& structures, const GridIndexMap& map,
                                            double contact_mm) {
  std::vector<AirwayCrossing> crossings;
  const std::unique_ptr<ClearanceField> lumen =
      exactDistanceTo(structureMask(window, structure::kAirway));
  bool left = false;
  bool in_lumen = false;
  std::size_t first = 0;  // of the current stretch in a lumen
  const auto close = [&](std::size_t last) {
    const std::size_t middle = (first + last) / 2;
    crossings.push_back({samples[middle].arc_length,
                         samples[last].arc_length - samples[first].arc_length, points[middle]});
    in_lumen = false;
  };
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!left) {
      left = lumen->clearance(points[i]) > contact_mm;
      continue;
    }
    const bool inside = (valueAt(structures, map, points[i]) & structure::kAirway) != 0;
    if (inside && !in_lumen) {
      in_lumen = true;
      first = i;
    }
    if (!inside && in_lumen)
      close(i - 1);
  }
  if (in_lumen)
    close(samples.size() - 1);
  return crossings;
}

}  // namespace

PathRisks pathRisks(const Plan& plan, const LabelVolume& structures,
                    const std::vector<std::uint8_t>& bits, const PathRiskOptions& options) {
  if (plan.empty())
    throw std::invalid_argument("path risks: the plan is empty");
  validateVolume(structures, "structure mask");
  PathRisks risks;
  risks.plan_length_mm = plan.totalLength();
  risks.sample_step_mm = options.sample_step_mm > 0.0 ? options.sample_step_mm
                                                      : 0.25 * structures.grid.spacing.minCoeff();
  const double cell_reach = options.voxel_cells ? 0.5 * structures.grid.spacing.norm() : 0.0;
  std::vector<PlanSample> samples = plan.sample(risks.sample_step_mm);
  std::vector<Eigen::Vector3d> points;
  points.reserve(samples.size());
  for (const PlanSample& s : samples)
    points.push_back(s.pose.position);

  const auto [lo, hi] = boxAround(points, structures.grid, options.horizon_mm);
  const LabelVolume window = cropVolume(structures, lo, hi);
  // A point inside a voxel is within its circumradius of the centre; the nearest
  // sample may be half a step farther. Stretches closer than a voxel diagonal along
  // the plan are one crossing (a plan running along a sheet is not many).
  const double contact_mm = 0.5 * structures.grid.spacing.norm() + 0.5 * risks.sample_step_mm;
  const double merge_mm = structures.grid.spacing.norm();
  for (const std::uint8_t bit : bits) {
    const std::unique_ptr<ClearanceField> distance = exactDistanceTo(structureMask(window, bit));
    StructureClearance c;
    c.bit = bit;
    double best = kInfinity;
    // The current stretch in contact with a fissure: its least distance and the
    // first and last samples at it (a plateau of 0 through a voxel: its middle).
    double stretch_best = kInfinity;
    std::size_t stretch_first = 0;
    std::size_t stretch_last = 0;
    std::size_t stretch_end = 0;  // the last sample in contact
    bool pending = false;         // a stretch ended, kept open for merging
    const auto emit = [&] {
      const std::size_t middle = (stretch_first + stretch_last) / 2;
      risks.fissure_crossings.push_back({samples[middle].arc_length, points[middle]});
      pending = false;
      stretch_best = kInfinity;
    };
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double d = distance->clearance(points[i]);
      if (d < best) {
        best = d;
        c.at_mm = samples[i].arc_length;
      }
      if (bit != structure::kFissure)
        continue;
      if (d <= contact_mm) {
        // A new stretch: samples out of contact in between, over more than a voxel.
        if (pending && i > stretch_end + 1 &&
            samples[i].arc_length - samples[stretch_end].arc_length > merge_mm)
          emit();
        if (d < stretch_best) {
          stretch_best = d;
          stretch_first = i;
        }
        if (d <= stretch_best)
          stretch_last = i;
        stretch_end = i;
        pending = true;
      }
    }
    if (pending)
      emit();
    c.beyond_horizon = !(best <= options.horizon_mm);
    // A lower bound either way: beyond the horizon, every sample is farther than it.
    c.clearance_mm = std::max(0.0, (c.beyond_horizon ? options.horizon_mm : best) -
                                       0.5 * risks.sample_step_mm - cell_reach);
    risks.clearances.push_back(c);
  }

  const GridIndexMap map(structures.grid);
  risks.airway_crossings = airwayCrossings(samples, points, window, structures, map, contact_mm);
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const Eigen::Vector3d middle = 0.5 * (points[i] + points[i + 1]);
    if (valueAt(structures, map, middle) == 0)
      risks.parenchyma_depth_mm += samples[i + 1].arc_length - samples[i].arc_length;
  }
  return risks;
}

double distanceToStructure(const Eigen::Vector3d& p, const LabelVolume& structures,
                           std::uint8_t bits) {
  validateVolume(structures, "structure mask");
  if (!p.allFinite())
    return std::nan("");
  const GridGeometry& grid = structures.grid;
  const double whole = grid.spacing.cwiseProduct(grid.size.cast<double>()).norm() +
                       (p - grid.rasFromIndex(Eigen::Vector3d::Zero())).norm();
  for (double radius = 8.0;; radius *= 2.0) {
    const auto [lo, hi] = boxAround({p}, grid, radius);
    double best_squared = kInfinity;
    for (int k = lo.z(); k < hi.z(); ++k) {
      for (int j = lo.y(); j < hi.y(); ++j) {
        for (int i = lo.x(); i < hi.x(); ++i) {
          if ((structures.at(i, j, k) & bits) == 0)
            continue;
          const Eigen::Vector3d centre = grid.rasFromIndex(Eigen::Vector3d(
              static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)));
          best_squared = std::min(best_squared, (centre - p).squaredNorm());
        }
      }
    }
    const double best = std::sqrt(best_squared);
    // Every voxel within `radius` of p is in the box, so a nearer one would be found.
    if (best <= radius || radius > whole)
      return best;
  }
}

std::optional<bool> sameRegion(const LabelVolume& structures, std::uint8_t blocking,
                               const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               const std::vector<Eigen::Vector3d>& near, double margin_mm) {
  validateVolume(structures, "structure mask");
  const GridGeometry& grid = structures.grid;
  const GridIndexMap map(grid);
  const Eigen::Vector3i start = GridIndexMap::nearestVoxel(map.indexFromRas(from));
  const Eigen::Vector3i goal = GridIndexMap::nearestVoxel(map.indexFromRas(to));
  std::vector<Eigen::Vector3d> box_points = near;
  box_points.push_back(from);
  box_points.push_back(to);
  // Not a structured binding: C++17 lambdas cannot capture those (Clang refuses).
  const std::pair<Eigen::Vector3i, Eigen::Vector3i> box = boxAround(box_points, grid, margin_mm);
  const Eigen::Vector3i lo = box.first;
  const Eigen::Vector3i hi = box.second;
  const auto open = [&](const Eigen::Vector3i& v) {
    return (v.array() >= lo.array()).all() && (v.array() < hi.array()).all() &&
           (structures.at(v.x(), v.y(), v.z()) & blocking) == 0;
  };
  if (!open(start) || !open(goal))
    return std::nullopt;
  // Best-first toward the goal (distance in mm as the priority): in one region the
  // search usually walks almost straight there; across a cut it floods the region.
  const auto priority = [&](const Eigen::Vector3i& v) {
    return grid.spacing.cwiseProduct((v - goal).cast<double>()).norm();
  };
  std::vector<std::uint64_t> seen((grid.voxelCount() + 63) / 64, 0);
  const auto mark = [&](const Eigen::Vector3i& v) {
    const std::size_t i = grid.linearIndex(v.x(), v.y(), v.z());
    const std::uint64_t bit = std::uint64_t{1} << (i % 64);
    if ((seen[i / 64] & bit) != 0)
      return false;
    seen[i / 64] |= bit;
    return true;
  };
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> frontier;
  const auto push = [&](const Eigen::Vector3i& v) {
    if (open(v) && mark(v))
      frontier.push({priority(v), grid.linearIndex(v.x(), v.y(), v.z())});
  };
  push(start);
  // Bounded work: a box flooded this far without an answer is left undetermined.
  constexpr std::size_t kMaxVisited = 40'000'000;
  std::size_t visited = 0;
  const std::size_t nx = static_cast<std::size_t>(grid.size.x());
  const std::size_t ny = static_cast<std::size_t>(grid.size.y());
  while (!frontier.empty()) {
    const std::size_t i = frontier.top().second;
    frontier.pop();
    const Eigen::Vector3i v(static_cast<int>(i % nx), static_cast<int>((i / nx) % ny),
                            static_cast<int>(i / (nx * ny)));
    if (v == goal)
      return true;
    if (++visited > kMaxVisited)
      return std::nullopt;
    for (int a = 0; a < 3; ++a) {
      for (const int step : {-1, 1}) {
        Eigen::Vector3i next = v;
        next[a] += step;
        push(next);
      }
    }
  }
  return false;
}

}  // namespace bullseye
