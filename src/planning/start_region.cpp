#include "planning/start_region.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <memory>
#include <stdexcept>
#include <string>

#include "geometry/angles.hpp"
#include "robustness/heading_certificate.hpp"

namespace bullseye {

namespace {

// The alphas to evaluate: positive, once each, increasing.
std::vector<double> headingErrors(std::vector<double> alphas) {
  alphas.erase(std::remove_if(alphas.begin(), alphas.end(), [](double a) { return !(a > 0.0); }),
               alphas.end());
  std::sort(alphas.begin(), alphas.end());
  alphas.erase(std::unique(alphas.begin(), alphas.end()), alphas.end());
  return alphas;
}

// The union of evaluated plans about one of them, and of their U(alpha).
StartRegion uniteAbout(std::vector<Plan> plans, std::deque<PlanEvaluation>& evaluations,
                       int centre_plan, const Environment& environment,
                       const EvaluationOptions& options,
                       const std::vector<double>& heading_errors_deg) {
  StartRegion start;
  std::vector<std::unique_ptr<LandingCertificate>> landings;
  std::vector<RegionMember> members;
  for (PlanEvaluation& e : evaluations) {
    landings.push_back(std::make_unique<LandingCertificate>(e.funnel));
    members.push_back({{landings.back().get(), nullptr}, &e.surface, e.radius.radius_mm});
    start.plan_radius_mm.push_back(e.radius.radius_mm);
  }
  const PlanEvaluation& centre = evaluations.at(static_cast<std::size_t>(centre_plan));
  start.region = unionRegionAbout(members, *environment.surface, centre.surface.insertion_point,
                                  centre_plan, options.surface);
  RobustnessRadius previous = start.region.radius;
  for (const double alpha : headingErrors(heading_errors_deg)) {
    std::vector<std::unique_ptr<HeadingCertificate>> headings;
    std::vector<RegionMember> perturbed;
    for (std::size_t m = 0; m < evaluations.size(); ++m) {
      headings.push_back(
          std::make_unique<HeadingCertificate>(*landings[m], degreesToRadians(alpha)));
      perturbed.push_back({{landings[m].get(), headings.back().get()}, nullptr, 0.0});
    }
    // Only the centre plan's own U(alpha) and R(alpha) bound U*(alpha) from below.
    PlanEvaluation& own = evaluations.at(static_cast<std::size_t>(centre_plan));
    addHeadingRobustness(own, environment, {alpha}, options);
    const auto own_alpha =
        std::find_if(own.heading.begin(), own.heading.end(),
                     [&](const HeadingRobustness& h) { return h.heading_error_deg == alpha; });
    perturbed[static_cast<std::size_t>(centre_plan)].surface = &own_alpha->surface;
    perturbed[static_cast<std::size_t>(centre_plan)].radius_mm = own_alpha->radius.radius_mm;
    StartRegion::Heading h{
        alpha, unionRegionAbout(perturbed, *environment.surface, centre.surface.insertion_point,
                                centre_plan, options.surface)};
    // As for R(alpha): U*(alpha) lies in U*(alpha'), so the smaller tolerance's
    // frontier bounds it too.
    if (previous.radius_mm < h.region.radius.radius_mm)
      h.region.radius = previous;
    previous = h.region.radius;
    start.heading.push_back(std::move(h));
  }
  start.ceiling = startRegionCeiling(*environment.surface, centre.surface.insertion_point,
                                     plans.at(static_cast<std::size_t>(centre_plan)).target(),
                                     environment.needle, options.surface.insertion,
                                     ceilingObstaclesOf(environment));
  start.plans = std::move(plans);
  return start;
}

}  // namespace

StartRegion findStartRegion(const RegionMembers& members, const Environment& environment,
                            const EvaluationOptions& options,
                            const std::vector<double>& heading_errors_deg) {
  if (members.empty())
    throw std::invalid_argument("a start region needs at least one kept plan");
  if (!environment.surface)
    throw std::invalid_argument("environment has no insertion surface");
  const auto started = std::chrono::steady_clock::now();
  const UnionRegion widest = mostRobustUnionRegion(members.regionMembers(), *environment.surface,
                                                   members.options().centres, options.surface);
  // Only the plans it names, the centre's first-class: in the members' order.
  std::vector<int> used = membersUsed(widest.surface);
  if (std::find(used.begin(), used.end(), widest.centre_member) == used.end())
    used.push_back(widest.centre_member);
  std::sort(used.begin(), used.end());
  std::vector<Plan> plans;
  std::deque<PlanEvaluation> evaluations;
  int centre = 0;
  for (const int m : used) {
    if (m == widest.centre_member)
      centre = static_cast<int>(plans.size());
    const RegionMembers::Member& member = *members.members()[static_cast<std::size_t>(m)];
    plans.push_back(member.plan);
    evaluations.push_back(member.evaluation);
  }
  StartRegion start =
      uniteAbout(std::move(plans), evaluations, centre, environment, options, heading_errors_deg);
  start.candidates = static_cast<int>(members.members().size());
  std::vector<Eigen::Vector3d> starts;
  for (const auto& member : members.members())
    starts.push_back(member->evaluation.surface.insertion_point);
  for (const StartRegionCeiling& c : startRegionCeilings(
           *environment.surface, starts, start.plans.front().target(), environment.needle,
           options.surface.insertion, ceilingObstaclesOf(environment)))
    start.candidate_ceiling_mm = std::max(start.candidate_ceiling_mm, c.radius_mm);
  start.keep_seconds = members.offerSeconds();
  start.kept_bytes = members.memoryBytes();
  start.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return start;
}

StartRegion startRegionOf(const std::vector<Plan>& plans, int centre_plan,
                          const Environment& environment, const EvaluationOptions& options,
                          const std::vector<double>& heading_errors_deg) {
  if (plans.empty() || centre_plan < 0 || centre_plan >= static_cast<int>(plans.size()))
    throw std::invalid_argument("a start region needs its plans and a centre among them");
  EvaluationOptions own = options;
  own.heading_errors_deg.clear();
  std::deque<PlanEvaluation> evaluations;
  for (std::size_t m = 0; m < plans.size(); ++m) {
    evaluations.push_back(evaluatePlan(plans[m], environment, own));
    if (evaluations.back().funnel.plan_collides)
      throw std::invalid_argument("region plan " + std::to_string(m) +
                                  " passes through an obstacle: it certifies nothing");
  }
  StartRegion start =
      uniteAbout(plans, evaluations, centre_plan, environment, options, heading_errors_deg);
  start.candidates = static_cast<int>(plans.size());
  return start;
}

}  // namespace bullseye
