#include "robustness/guarantee_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace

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

  std::vector<double> joins;
  for (double u = 0.0; u < length; u += options.join_step_mm)
    joins.push_back(u);
  joins.push_back(length);

  const SurfacePointSampler sampler(surface.mesh(), valid.valid_triangles);
  Random random(options.seed);
  report.worst_witness_clearance_mm = std::numeric_limits<double>::infinity();
  for (int n = 0; n < options.samples; ++n) {
    WitnessSample sample;
    const SurfacePointSampler::Sample drawn = sampler.draw(random);
    sample.triangle = drawn.triangle;
    sample.point = drawn.point;
    const Eigen::Vector3d normal = surface.normal(sample.triangle);
    for (double u : joins) {
      const double rest_clearance = nominalClearanceFrom(u);
      if (rest_clearance < required) {
        ++sample.rejected.collision;
        continue;
      }
      // An arc that ends at the plan point with the plan's heading, found by steering
      // backward from it (heading reversed) to the sample point.
      const Pose join = nominal.poseAt(u);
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
      const Plan rest = nominal.tail(u);
      for (const Arc& section : rest.sections())
        witness.append(section);
      sample.witness = std::move(witness);
      break;
    }
    ++report.sampled;
    if (sample.found) {
      ++report.witnessed;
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
