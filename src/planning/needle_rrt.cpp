#include "planning/needle_rrt.hpp"

#include <cmath>
#include <limits>

namespace bullseye {

NeedleRrt::NeedleRrt(const PlanningProblem& problem, const PlannerOptions& options)
    : forest_(problem, options), options_(options) {}

PlannerStatus NeedleRrt::solve(const Termination& termination, const PlanCallback& on_plan) {
  return forest_.grow(
      termination,
      [] { return [](const BackwardForest::Node&, const SteeringArc& arc) { return arc.length; }; },
      [](const FoundPlan&) { return true; }, on_plan, statistics_);
}

NeedleAoRrt::NeedleAoRrt(const PlanningProblem& problem, const PlannerOptions& options)
    : forest_(problem, options), options_(options), best_cost_(forest_.maxLength()) {}

PlannerStatus NeedleAoRrt::solve(const Termination& termination, const PlanCallback& on_plan) {
  // Samples live in (point, cost) space below the best plan's cost; only shorter
  // plans than the best so far are kept.
  const auto metric = [this]() -> BackwardForest::Metric {
    const double sampled_cost = forest_.random().uniform(0.0, best_cost_);
    const double best = best_cost_;
    const double weight = options_.cost_weight;
    return [best, sampled_cost, weight](const BackwardForest::Node& node, const SteeringArc& arc) {
      if (node.cost + arc.length >= best)
        return std::numeric_limits<double>::infinity();
      return arc.length + weight * std::abs(node.cost - sampled_cost);
    };
  };
  const auto shorter = [this](const FoundPlan& found) {
    const double cost = found.plan.totalLength();
    if (cost >= best_cost_)
      return false;
    best_cost_ = cost;
    return true;
  };
  return forest_.grow(termination, metric, shorter, on_plan, statistics_);
}

}  // namespace bullseye
