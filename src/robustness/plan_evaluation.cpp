#include "robustness/plan_evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "geometry/angles.hpp"

namespace bullseye {

namespace {
double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}
}  // namespace

PlanEvaluation evaluatePlan(const Plan& plan, const Environment& environment,
                            const EvaluationOptions& options) {
  if (!environment.surface)
    throw std::invalid_argument("environment has no insertion surface");
  PlanEvaluation evaluation;
  auto start = std::chrono::steady_clock::now();
  evaluation.funnel = computeFunnel(plan, environment, options.funnel);
  evaluation.funnel_ms = millisecondsSince(start);

  if (evaluation.funnel.plan_collides) {
    // A plan through an obstacle certifies no start: R = 0, U empty, and why.
    evaluation.surface = insertionStart(evaluation.funnel, *environment.surface);
    evaluation.radius.limited_by = RadiusLimit::PlanCollides;
    addHeadingRobustness(evaluation, environment, options.heading_errors_deg, options);
    return evaluation;
  }
  start = std::chrono::steady_clock::now();
  LandingCertificate certificate(evaluation.funnel);
  evaluation.surface = findValidInsertionSurface(evaluation.funnel, *environment.surface,
                                                 options.surface, &certificate);
  evaluation.search_ms = millisecondsSince(start);

  start = std::chrono::steady_clock::now();
  evaluation.radius = computeRobustnessRadius(evaluation.surface, *environment.surface);
  evaluation.metric_ms = millisecondsSince(start);
  addHeadingRobustness(evaluation, environment, options.heading_errors_deg, options);
  return evaluation;
}

void addHeadingRobustness(PlanEvaluation& evaluation, const Environment& environment,
                          const std::vector<double>& heading_errors_deg,
                          const EvaluationOptions& options) {
  if (!environment.surface)
    throw std::invalid_argument("environment has no insertion surface");
  std::vector<double> wanted;
  for (const double alpha : heading_errors_deg) {
    const bool known =
        std::any_of(evaluation.heading.begin(), evaluation.heading.end(),
                    [&](const HeadingRobustness& h) { return h.heading_error_deg == alpha; });
    if (alpha > 0.0 && !known && std::find(wanted.begin(), wanted.end(), alpha) == wanted.end())
      wanted.push_back(alpha);
  }
  if (wanted.empty())
    return;
  const auto start = std::chrono::steady_clock::now();
  LandingCertificate certificate(evaluation.funnel);
  for (const double alpha : wanted) {
    HeadingRobustness h;
    h.heading_error_deg = alpha;
    if (evaluation.funnel.plan_collides) {
      h.radius.limited_by = RadiusLimit::PlanCollides;
    } else if (!evaluation.surface.empty()) {
      HeadingCertificate heading(certificate, degreesToRadians(alpha));
      h.surface = findValidInsertionSurface(evaluation.funnel, *environment.surface,
                                            options.surface, &certificate, &heading);
      h.radius = computeRobustnessRadius(h.surface, *environment.surface);
    } else {
      h.radius.limited_by = RadiusLimit::EmptySurface;
    }
    evaluation.heading.push_back(std::move(h));
  }
  std::sort(evaluation.heading.begin(), evaluation.heading.end(),
            [](const HeadingRobustness& a, const HeadingRobustness& b) {
              return a.heading_error_deg < b.heading_error_deg;
            });
  // U(alpha) lies in U(alpha') for alpha' < alpha, so an invalid point of the smaller
  // tolerance's frontier is invalid for the larger one too; the larger tolerance's
  // search may not visit it (its region stops earlier), so R(alpha) is the smaller of
  // its own frontier's bound and R(alpha').
  const RobustnessRadius* previous = &evaluation.radius;
  for (HeadingRobustness& h : evaluation.heading) {
    if (previous->radius_mm < h.radius.radius_mm)
      h.radius = *previous;
    previous = &h.radius;
  }
  evaluation.heading_ms += millisecondsSince(start);
}

double PlanEvaluation::radiusFor(double heading_error_deg) const {
  if (heading_error_deg <= 0.0)
    return radius.radius_mm;
  for (const HeadingRobustness& h : heading)
    if (h.heading_error_deg == heading_error_deg)
      return h.radius.radius_mm;
  throw std::out_of_range("R(alpha) was not evaluated for this heading error");
}

}  // namespace bullseye
