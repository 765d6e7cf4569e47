#include "robustness/plan_evaluation.hpp"

#include <chrono>
#include <stdexcept>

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

  start = std::chrono::steady_clock::now();
  LandingCertificate certificate(evaluation.funnel);
  evaluation.surface = findValidInsertionSurface(evaluation.funnel, *environment.surface,
                                                 options.surface, &certificate);
  evaluation.search_ms = millisecondsSince(start);

  start = std::chrono::steady_clock::now();
  evaluation.radius = computeRobustnessRadius(evaluation.surface, *environment.surface, certificate,
                                              options.surface, options.radius);
  evaluation.metric_ms = millisecondsSince(start);
  return evaluation;
}

}  // namespace bullseye
