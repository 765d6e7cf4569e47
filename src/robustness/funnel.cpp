#include "robustness/funnel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "robustness/funnel_growth.hpp"

namespace bullseye {

const FunnelSample& Funnel::atInsertion() const {
  for (const FunnelSample& sample : samples) {
    if (sample.arc_length >= 0.0)
      return sample;
  }
  throw std::logic_error("funnel has no samples");
}

namespace {

// Applies the obstacle rule at one disc and records it.
struct FunnelBuilder {
  const Environment& environment;
  double step;
  std::vector<FunnelSample> reversed;  // target first
  Funnel funnel;
  FunnelState state;

  // Returns false, recording nothing, when the disc's centre itself is not clear.
  bool addDisc(double arc_length, int section, double curvature, const Pose& pose) {
    const double needle = environment.collisionDistance();
    // Decided exactly where the disc as grown, or the plan itself, would not fit.
    const double needed = std::max(environment.clearanceCovering(state.radius + needle, step),
                                   environment.clearanceCovering(needle, 0.5 * step));
    const double clearance = environment.clearance->clearanceAtLeast(pose.position, needed);
    const double allowed = environment.coveredRadius(clearance, step) - needle;
    if (environment.coveredRadius(clearance, 0.5 * step) < needle) {
      if (section < 0)
        return false;
      funnel.plan_collides = true;
    }
    // The plan's clearance: not the straight extension's, whose last disc may be the
    // one an obstacle stopped (the report's "Min. clearance" is the plan's).
    if (section >= 0)
      funnel.min_plan_clearance = std::min(funnel.min_plan_clearance, clearance);
    FunnelSample sample;
    sample.arc_length = arc_length;
    sample.section = section;
    sample.centre = pose.position;
    sample.tangent = pose.heading();
    sample.clearance = clearance;
    sample.curvature = curvature;
    if (!(state.radius <= allowed)) {
      // The boundary upstream continues the arc of radius r_min that lands on the
      // plan from the new radius on the slow side (internal tangency).
      double radius = std::max(0.0, allowed);
      const double r_min = environment.needle.min_radius_mm;
      if (curvature > 0.0)
        radius = std::min(radius, std::max(0.0, 2.0 * (1.0 / curvature - r_min)));
      state.radius = radius;
      state.beta = landingTilt(radius, curvature, r_min);
      if (!(state.beta >= 0.0))
        state.beta = 0.0;
      sample.shrunk = true;
    }
    sample.radius = state.radius;
    sample.beta = state.beta;
    reversed.push_back(sample);
    return true;
  }
};

Plan splitAtShrinkRuns(const Plan& plan, const std::vector<FunnelSample>& samples) {
  // Local arc lengths, per section, where a run of shrunk discs begins (seen from the
  // target, i.e. the most downstream disc of each run).
  std::vector<std::vector<double>> cuts(plan.sections().size());
  std::vector<double> section_starts(plan.sections().size(), 0.0);
  double start = 0.0;
  for (std::size_t i = 0; i < plan.sections().size(); ++i) {
    section_starts[i] = start;
    start += plan.sections()[i].length;
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const FunnelSample& s = samples[k];
    if (!s.shrunk || s.section < 0)
      continue;
    const bool downstream_shrunk = k + 1 < samples.size() && samples[k + 1].shrunk;
    if (downstream_shrunk)
      continue;
    const auto i = static_cast<std::size_t>(s.section);
    const double local = s.arc_length - section_starts[i];
    if (local > 1e-9 && local < plan.sections()[i].length - 1e-9)
      cuts[i].push_back(local);
  }
  Plan split;
  for (std::size_t i = 0; i < plan.sections().size(); ++i) {
    Arc rest = plan.sections()[i];
    std::sort(cuts[i].begin(), cuts[i].end());
    double consumed = 0.0;
    for (double cut : cuts[i]) {
      Arc head = rest;
      head.length = cut - consumed;
      split.append(head);
      rest = Arc{head.end(), rest.radius, rest.length - head.length, 0.0};
      consumed = cut;
    }
    split.append(rest);
  }
  return split;
}

}  // namespace

Funnel computeFunnel(const Plan& plan, const Environment& environment,
                     const FunnelOptions& options) {
  if (plan.empty())
    throw std::invalid_argument("cannot compute the funnel of an empty plan");
  if (!environment.clearance)
    throw std::invalid_argument("environment has no clearance field");
  const double step = options.step_mm > 0.0 ? std::min(options.step_mm, environment.checkStep())
                                            : environment.checkStep();
  if (!(step > 0.0))
    throw std::invalid_argument("funnel step must be positive");
  const double min_radius = environment.needle.min_radius_mm;

  FunnelBuilder builder{environment, step, {}, {}, {}};
  builder.funnel.min_plan_clearance = std::numeric_limits<double>::infinity();
  const auto& sections = plan.sections();
  double section_end = plan.totalLength();

  // The target: the funnel converges to a point, {q_t, 0, 0} (Alg. 1 line 2).
  builder.addDisc(section_end, static_cast<int>(sections.size()) - 1, sections.back().curvature(),
                  plan.endPose());
  for (std::size_t idx = sections.size(); idx-- > 0;) {
    const Arc& arc = sections[idx];
    const double section_start = section_end - arc.length;
    const auto steps = static_cast<long>(std::ceil(arc.length / step - 1e-9));
    double local = arc.length;
    for (long j = 1; j <= steps; ++j) {
      const double next = std::max(0.0, arc.length - static_cast<double>(j) * step);
      builder.state = growFunnelBackward(builder.state, arc.curvature(), local - next, min_radius);
      local = next;
      builder.addDisc(section_start + local, static_cast<int>(idx), arc.curvature(),
                      arc.poseAt(local));
    }
    section_end = section_start;
  }

  // Straight extension before q_1, within the needle length the plan leaves.
  const double spare = std::max(0.0, environment.needle.max_length_mm - plan.totalLength());
  const double extension = std::min(std::max(0.0, options.extension_mm), spare);
  const Pose insertion = plan.sections().front().bendingFrame();
  const auto extension_steps = static_cast<long>(std::ceil(extension / step - 1e-9));
  double back = 0.0;
  bool blocked = false;
  for (long j = 1; j <= extension_steps; ++j) {
    const double next = std::min(extension, static_cast<double>(j) * step);
    const FunnelState before = builder.state;
    builder.state = growFunnelBackward(builder.state, 0.0, next - back, min_radius);
    Pose pose = insertion;
    pose.position -= next * insertion.heading();
    if (!builder.addDisc(-next, -1, 0.0, pose)) {
      builder.state = before;
      blocked = true;
      break;
    }
    back = next;
  }

  Funnel funnel = std::move(builder.funnel);
  funnel.extension_length = back;
  funnel.min_radius_mm = min_radius;
  funnel.needle_length_mm = environment.needle.max_length_mm;
  funnel.collision_distance_mm = environment.collisionDistance();
  funnel.extension_blocked = blocked;
  funnel.samples.assign(builder.reversed.rbegin(), builder.reversed.rend());
  funnel.split_plan = splitAtShrinkRuns(plan, funnel.samples);
  return funnel;
}

}  // namespace bullseye
