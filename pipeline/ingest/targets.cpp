#include "ingest/targets.hpp"

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "errors.hpp"
#include "ingest/surface_tools.hpp"

namespace bullseye::pipeline {

std::vector<LabelComponent> connectedComponents26(const LabelVolume& label) {
  const GridGeometry& g = label.grid;
  std::vector<std::uint8_t> seen(label.data.size(), 0);
  std::vector<LabelComponent> components;
  std::vector<Eigen::Vector3i> stack;
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const std::size_t start = g.linearIndex(i, j, k);
        if (label.data[start] == 0 || seen[start])
          continue;
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        std::size_t n = 0;
        seen[start] = 1;
        stack.assign(1, Eigen::Vector3i(i, j, k));
        while (!stack.empty()) {
          const Eigen::Vector3i v = stack.back();
          stack.pop_back();
          sum += v.cast<double>();
          ++n;
          for (int dk = -1; dk <= 1; ++dk) {
            for (int dj = -1; dj <= 1; ++dj) {
              for (int di = -1; di <= 1; ++di) {
                const int a = v.x() + di, b = v.y() + dj, c = v.z() + dk;
                if (!g.inBounds(a, b, c))
                  continue;
                const std::size_t idx = g.linearIndex(a, b, c);
                if (label.data[idx] == 0 || seen[idx])
                  continue;
                seen[idx] = 1;
                stack.emplace_back(a, b, c);
              }
            }
          }
        }
        components.push_back({g.rasFromIndex(sum / static_cast<double>(n)), n});
      }
    }
  }
  return components;
}

std::vector<Eigen::Vector3d> sampleFreePoints(const LabelVolume& lung, const LabelVolume* airways,
                                              const ClearanceField& clearance, int count,
                                              std::uint64_t seed, double min_clearance_mm,
                                              const std::string& what) {
  std::mt19937_64 rng(seed);
  const GridGeometry& g = lung.grid;
  std::uniform_real_distribution<double> ui(-0.5, g.size.x() - 0.5);
  std::uniform_real_distribution<double> uj(-0.5, g.size.y() - 0.5);
  std::uniform_real_distribution<double> uk(-0.5, g.size.z() - 0.5);
  std::vector<Eigen::Vector3d> points;
  const long long max_attempts = 2'000'000LL + 200'000LL * count;
  for (long long attempt = 0; attempt < max_attempts && static_cast<int>(points.size()) < count;
       ++attempt) {
    const Eigen::Vector3d p = g.rasFromIndex(Eigen::Vector3d(ui(rng), uj(rng), uk(rng)));
    if (!insideMask(lung, p) || (airways && insideMask(*airways, p)))
      continue;
    if (clearance.clearance(p) < min_clearance_mm)
      continue;
    points.push_back(p);
  }
  if (static_cast<int>(points.size()) < count) {
    std::ostringstream s;
    s << what << ": found only " << points.size() << " of " << count
      << " random targets inside the lung, outside the airways, at least " << min_clearance_mm
      << " mm from obstacles";
    throw InputError(s.str());
  }
  return points;
}

void checkTarget(Target& target, const GridGeometry& image, const LabelVolume& lung,
                 const LabelVolume* airways, const LabelVolume* obstacles,
                 const ClearanceField& clearance, double min_clearance_mm) {
  std::ostringstream where;
  where << std::fixed << std::setprecision(2) << "target '" << target.name << "' at ("
        << target.ras.x() << ", " << target.ras.y() << ", " << target.ras.z() << ") RAS mm";
  if (!target.ras.allFinite())
    throw InputError(where.str() + ": not a finite position");
  const Eigen::Vector3d ijk = image.indexFromRas(target.ras);
  if ((ijk.array() < -0.5).any() || (ijk.array() > image.size.cast<double>().array() - 0.5).any()) {
    throw InputError(where.str() + ": outside the image (" + image.describe() + ")");
  }
  if (airways && insideMask(*airways, target.ras))
    throw InputError(where.str() +
                     ": inside the airway lumen (segmentations.airways); a needle leaving the "
                     "airway wall cannot reach a point inside a bronchus");
  if (!insideMask(lung, target.ras))
    throw InputError(where.str() + ": outside the lung");
  target.clearance_mm = clearance.clearance(target.ras);
  if (obstacles && insideMask(*obstacles, target.ras)) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << where.str() << ": inside an obstacle (clearance "
      << target.clearance_mm << " mm)";
    throw InputError(s.str());
  }
  if (target.clearance_mm < min_clearance_mm) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << "the target is " << target.clearance_mm
      << " mm from an obstacle; the needle needs at least " << min_clearance_mm
      << " mm (its radius plus the safety margin)";
    target.unplannable_reason = s.str();
  }
}

}  // namespace bullseye::pipeline
