#pragma once

#include "robustness/funnel.hpp"
#include "robustness/robustness_metric.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

struct EvaluationOptions {
  FunnelOptions funnel;
  ValidSurfaceOptions surface;
  RadiusOptions radius;
};

// A plan scored by the funnel metric: the funnel, U, and R, with the time of each stage.
struct PlanEvaluation {
  Funnel funnel;
  ValidInsertionSurface surface;
  RobustnessRadius radius;
  double funnel_ms = 0.0;
  double search_ms = 0.0;
  double metric_ms = 0.0;
};

// Throws std::invalid_argument when the environment has no insertion surface.
PlanEvaluation evaluatePlan(const Plan& plan, const Environment& environment,
                            const EvaluationOptions& options = {});

}  // namespace bullseye
