#pragma once

#include <vector>

#include "robustness/funnel.hpp"
#include "robustness/robustness_metric.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

struct EvaluationOptions {
  FunnelOptions funnel;
  ValidSurfaceOptions surface;
  // Heading errors (degrees, > 0; others are skipped) for which U(alpha) and R(alpha)
  // are computed as well (docs/funnel.md section 8).
  std::vector<double> heading_errors_deg;
  // The heading error whose R(alpha) scores a plan in the anytime search
  // (planner.heading_tolerance_deg); 0 scores R itself, the paper's.
  double scored_heading_error_deg = 0.0;
};

// U(alpha) and R(alpha): the start region robust to heading errors up to alpha too.
// R(alpha) never exceeds R or the R of a smaller alpha evaluated with it.
struct HeadingRobustness {
  double heading_error_deg = 0.0;
  ValidInsertionSurface surface;
  RobustnessRadius radius;
};

// A plan scored by the funnel metric: the funnel, U, and R, with the time of each stage.
struct PlanEvaluation {
  Funnel funnel;
  ValidInsertionSurface surface;
  RobustnessRadius radius;
  std::vector<HeadingRobustness> heading;  // increasing heading error, no repeats
  double funnel_ms = 0.0;
  double search_ms = 0.0;
  double metric_ms = 0.0;
  double heading_ms = 0.0;

  // R(alpha): R itself for alpha <= 0; throws std::out_of_range for an alpha that was
  // not evaluated.
  double radiusFor(double heading_error_deg) const;
};

// Throws std::invalid_argument when the environment has no insertion surface.
PlanEvaluation evaluatePlan(const Plan& plan, const Environment& environment,
                            const EvaluationOptions& options = {});

// Adds U(alpha) and R(alpha) for more heading errors to an evaluation of `environment`
// (those it has are kept), e.g. for the plan a search kept.
void addHeadingRobustness(PlanEvaluation& evaluation, const Environment& environment,
                          const std::vector<double>& heading_errors_deg,
                          const EvaluationOptions& options = {});

}  // namespace bullseye
