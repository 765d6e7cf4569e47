#include "robustness/guarantee_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "env/surface_point_sampler.hpp"
#include "geometry/angles.hpp"
#include "geometry/steering.hpp"

namespace bullseye {

namespace {

// Smallest oracle clearance along an arc, sampled every `step` (and at the end).
double minClearanceAlong(const Arc& arc, const ClearanceField& oracle, double step,
                         double stop_below) {
  double worst = std::numeric_limits<double>::infinity();
  const auto steps = static_cast<long>(std::ceil(arc.length / step));
  for (long j = 0; j <= steps; ++j) {
    const double s = std::min(arc.length, static_cast<double>(j) * step);
    worst = std::min(worst, oracle.clearance(arc.positionAt(s)));
    if (worst < stop_below)
      break;
  }
  return worst;
}

// The nominal's arc length closest to p, searched near a previous answer.
double closestArcLength(const std::vector<PlanSample>& samples, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  double at = 0.0;
  for (const PlanSample& s : samples) {
    const double d = (s.pose.position - p).squaredNorm();
    if (d < best) {
      best = d;
      at = s.arc_length;
    }
  }
  return at;
}

// A needle entered at `start` steered like a controller would: arcs toward a point
// `lookahead` mm ahead on the nominal (curvature clamped to 1/r_min), in `segment`
// mm pieces, finishing with one exact arc to the target as soon as that arc is
// feasible and clear. Returns the path and its smallest clearance.
struct Pursuit {
  const Plan& nominal;
  const std::vector<PlanSample>& samples;
  const ClearanceField& oracle;
  const NeedleParameters& needle;
  double step;
  double required;

  std::optional<std::pair<Plan, double>> run(const Pose& start, double lookahead,
                                             double segment) const {
    const Eigen::Vector3d target = nominal.target();
    const double length = nominal.totalLength();
    Pose tip = start;
    Plan path;
    double used = 0.0;
    double worst = std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration < 600; ++iteration) {
      const SteeringArc finish = steerToPoint(tip, target);
      if (finish.feasible(needle.min_radius_mm) &&
          used + finish.length <= needle.max_length_mm + 1e-6) {
        const Arc last = finish.fromPose(tip);
        const double clearance = minClearanceAlong(last, oracle, step, required);
        if (clearance >= required) {
          path.append(last);
          return std::make_pair(path, std::min(worst, clearance));
        }
      }
      const double u = closestArcLength(samples, tip.position);
      const Eigen::Vector3d aim = nominal.poseAt(std::min(length, u + lookahead)).position;
      const SteeringArc toward = steerToPoint(tip, aim);
      if (!toward.ahead || toward.length <= 1e-9)
        return std::nullopt;
      const Arc piece{tip, std::max(toward.radius, needle.min_radius_mm),
                      std::min(segment, toward.length), toward.gamma};
      const double clearance = minClearanceAlong(piece, oracle, step, required);
      used += piece.length;
      if (clearance < required || used > needle.max_length_mm)
        return std::nullopt;
      worst = std::min(worst, clearance);
      path.append(piece);
      tip = piece.end();
    }
    return std::nullopt;
  }
};

}  // namespace

std::vector<int> rimTriangles(const ValidInsertionSurface& valid, const InsertionSurface& surface) {
  std::vector<char> in_u(surface.triangleCount(), 0);
  for (int t : valid.valid_triangles)
    in_u[static_cast<std::size_t>(t)] = 1;
  std::vector<int> rim;
  for (int t : valid.valid_triangles) {
    for (int n : surface.adjacency().neighbours(static_cast<std::size_t>(t))) {
      if (n == MeshAdjacency::kNoNeighbour || in_u[static_cast<std::size_t>(n)] == 0) {
        rim.push_back(t);
        break;
      }
    }
  }
  return rim;
}

GuaranteeReport checkGuarantee(const Plan& nominal, const ValidInsertionSurface& valid,
                               const InsertionSurface& surface, const ClearanceField& oracle,
                               const NeedleParameters& needle,
                               const GuaranteeCheckOptions& options) {
  GuaranteeReport report;
  if (valid.valid_triangles.empty() || nominal.empty() || options.samples <= 0)
    return report;
  const double step = 0.5 * oracle.resolution();
  const double required = needle.radius_mm() + options.safety_margin_mm;
  const double min_cosine = std::cos(degreesToRadians(options.max_insertion_angle_deg)) - 1e-12;
  const double length = nominal.totalLength();

  // Clearance of the nominal from each check point to the target (suffix minima).
  const auto nominal_samples = nominal.sample(step);
  std::vector<double> suffix_clearance(nominal_samples.size());
  double running = std::numeric_limits<double>::infinity();
  for (std::size_t i = nominal_samples.size(); i-- > 0;) {
    running = std::min(running, oracle.clearance(nominal_samples[i].pose.position));
    suffix_clearance[i] = running;
  }
  auto nominalClearanceFrom = [&](double u) {
    const auto it =
        std::lower_bound(nominal_samples.begin(), nominal_samples.end(), u - 1e-9,
                         [](const PlanSample& s, double v) { return s.arc_length < v; });
    const std::size_t i = std::min<std::size_t>(
        static_cast<std::size_t>(it - nominal_samples.begin()), nominal_samples.size() - 1);
    return suffix_clearance[i];
  };

  // Joins on the plan, then on the straight line before q_1 (nearest q_1 first).
  std::vector<double> joins;
  for (double u = 0.0; u < length; u += options.join_step_mm)
    joins.push_back(u);
  joins.push_back(length);
  const double back_limit =
      std::min(std::max(0.0, options.extension_mm), std::max(0.0, needle.max_length_mm - length));
  for (double u = -options.join_step_mm; u >= -back_limit - 1e-9; u -= options.join_step_mm)
    joins.push_back(u);
  const Pose insertion = nominal.insertionPose();
  const auto poseOnPlanOrLine = [&](double u) {
    if (u >= 0.0)
      return nominal.poseAt(u);
    Pose pose = insertion;
    pose.position += u * insertion.heading();
    return pose;
  };
  // The line before q_1 is clear where the oracle says so.
  const auto lineClearance = [&](double u) {
    if (u >= 0.0)
      return std::numeric_limits<double>::infinity();
    double worst = std::numeric_limits<double>::infinity();
    for (double v = u; v < 0.0; v += step)
      worst = std::min(worst, oracle.clearance(poseOnPlanOrLine(v).position));
    return worst;
  };

  const Pursuit pursuit{nominal, nominal_samples, oracle, needle, step, required};
  const SurfacePointSampler sampler(surface.mesh(), valid.valid_triangles);
  const std::vector<int> rim = rimTriangles(valid, surface);
  std::optional<SurfacePointSampler> rim_sampler;
  if (!rim.empty())
    rim_sampler.emplace(surface.mesh(), rim);
  Random random(options.seed);
  report.worst_witness_clearance_mm = std::numeric_limits<double>::infinity();
  const int total = options.samples + (rim_sampler ? std::max(0, options.rim_samples) : 0);
  for (int n = 0; n < total; ++n) {
    WitnessSample sample;
    sample.on_rim = n >= options.samples;
    const SurfacePointSampler::Sample drawn =
        sample.on_rim ? rim_sampler->draw(random) : sampler.draw(random);
    sample.triangle = drawn.triangle;
    sample.point = drawn.point;
    const Eigen::Vector3d normal = surface.normal(sample.triangle);
    // First the needle entered parallel to the plan at the nearest plan point (the
    // orientation the funnel's surface test assumes), steered toward the plan.
    const double u0 = closestArcLength(nominal_samples, sample.point);
    const Eigen::Matrix3d parallel = nominal.poseAt(u0).rotation;
    if (parallel.col(2).dot(normal) >= min_cosine) {
      for (const double lookahead : {1e9, 40.0, 20.0, 10.0}) {
        const auto found = pursuit.run(Pose(parallel, sample.point), lookahead, 2.0);
        if (!found)
          continue;
        sample.found = true;
        sample.witness = found->first;
        sample.min_clearance_mm = found->second;
        break;
      }
      if (!sample.found)
        ++sample.rejected.pursuit_failed;
    } else {
      ++sample.rejected.insertion_angle;
    }
    // Then single arcs that join the plan tangentially and follow it.
    for (double u : sample.found ? std::vector<double>{} : joins) {
      const double rest_clearance =
          std::min(nominalClearanceFrom(std::max(0.0, u)), lineClearance(u));
      if (rest_clearance < required) {
        ++sample.rejected.collision;
        continue;
      }
      // An arc that ends at the plan point with the plan's heading, found by steering
      // backward from it (heading reversed) to the sample point.
      const Pose join = poseOnPlanOrLine(u);
      const SteeringArc back = steerToPoint(join.headingReversed(), sample.point);
      if (!back.ahead || back.radius < needle.min_radius_mm * (1.0 - 1e-9)) {
        ++sample.rejected.behind_or_too_tight;
        continue;
      }
      const Arc approach = back.fromPose(join.headingReversed()).reversed();
      if (approach.length + (length - u) > needle.max_length_mm + 1e-6) {
        ++sample.rejected.too_long;
        continue;
      }
      if (approach.start.heading().dot(normal) < min_cosine) {
        ++sample.rejected.insertion_angle;
        continue;
      }
      const double clearance = minClearanceAlong(approach, oracle, step, required);
      if (clearance < required) {
        ++sample.rejected.collision;
        continue;
      }
      sample.found = true;
      sample.min_clearance_mm = std::min(clearance, rest_clearance);
      Plan witness;
      witness.append(approach);
      if (u < 0.0)
        witness.append(Arc{join, kStraight, -u, 0.0});
      const Plan rest = nominal.tail(std::max(0.0, u));
      for (const Arc& section : rest.sections())
        witness.append(section);
      sample.witness = std::move(witness);
      break;
    }
    ++report.sampled;
    report.rim_sampled += sample.on_rim ? 1 : 0;
    if (sample.found) {
      ++report.witnessed;
      report.rim_witnessed += sample.on_rim ? 1 : 0;
      report.worst_witness_clearance_mm =
          std::min(report.worst_witness_clearance_mm, sample.min_clearance_mm);
    }
    report.samples.push_back(std::move(sample));
  }
  if (report.witnessed == 0)
    report.worst_witness_clearance_mm = 0.0;
  return report;
}

}  // namespace bullseye
