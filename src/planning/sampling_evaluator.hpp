#pragma once

#include <cstdint>
#include <limits>

#include "env/insertion_limits.hpp"
#include "planning/anytime_search.hpp"

namespace bullseye {

struct SamplingEvaluationOptions {
  double goal_bias = 0.1;        // as in the paper (and [19])
  double patience_factor = 2.0;  // stop when no new triangle was reached in factor * t_i
  double min_patience_s = 0.05;  // floor for plans found almost at once
  double max_seconds = 30.0;     // hard cap per evaluated plan
  long max_iterations = 200000;  // and in iterations
  // The budget of the search being evaluated: an evaluation never runs past it
  // (elapsed_s + evaluation <= search_budget_s), so a time-boxed search stays boxed.
  double search_budget_s = std::numeric_limits<double>::infinity();
  // The rules the funnel evaluation uses, so the comparison is fair: a plan may enter
  // a triangle at most this far from its normal, and R is capped at p_1's clearance
  // less the needle radius (and safety margin).
  InsertionLimits insertion;
};

// The sampling-based robustness evaluation of the paper's section V, the baseline
// the funnel beats: for a plan found after t_i seconds, take every surface triangle
// closer to p_1 than p_1's clearance less the needle radius, re-plan backward from the target with
// those triangles as goals without stopping at the first connection, until all are reached or none
// new was reached for 2 t_i, and report R as the distance from p_1 to the closest triangle that was
// not reached (p_1's clearance if all were). Uses the same planner kind as the search it evaluates.
class SamplingEvaluator : public RobustnessEvaluator {
 public:
  SamplingEvaluator(std::shared_ptr<const Environment> environment, Eigen::Vector3d target,
                    PlannerKind kind, PlannerOptions planner_options,
                    SamplingEvaluationOptions options = {});
  Score score(const Plan& plan, double elapsed_s) override;
  std::string name() const override { return "sampling"; }

  // Of the last score(): eligible and reached triangle counts.
  std::size_t lastEligible() const { return last_eligible_; }
  std::size_t lastReached() const { return last_reached_; }

 private:
  std::shared_ptr<const Environment> environment_;
  Eigen::Vector3d target_;
  PlannerKind kind_;
  PlannerOptions planner_options_;
  SamplingEvaluationOptions options_;
  std::uint64_t evaluations_ = 0;
  std::size_t last_eligible_ = 0;
  std::size_t last_reached_ = 0;
};

}  // namespace bullseye
