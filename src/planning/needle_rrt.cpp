#include "planning/needle_rrt.hpp"

namespace bullseye {

NeedleRrt::NeedleRrt(const PlanningProblem& problem, const PlannerOptions& options)
    : forest_(problem, options), options_(options) {}

PlannerStatus NeedleRrt::solve(const Termination& termination, const PlanCallback& on_plan) {
  if (forest_.feasibility() != PlannerStatus::Found)
    return forest_.feasibility();
  long iteration = statistics_.iterations;
  for (; !termination.reached(iteration); ++iteration) {
    if (forest_.trees() == 0 || forest_.random().chance(options_.new_tree_probability))
      forest_.addRoot();
    const BackwardForest::Sample sample = forest_.drawSample();
    const auto candidate = forest_.nearest(
        sample.point,
        [](const BackwardForest::Node&, const SteeringArc& arc) { return arc.length; });
    if (!candidate)
      continue;
    // A surface sample is connected in one go: the arc ends on the wall.
    const double length = sample.on_surface ? candidate->arc.length + 0.5 : options_.max_step_mm;
    if (auto found = forest_.extend(*candidate, length)) {
      found->iteration = iteration;
      found->seconds = termination.elapsedSeconds();
      on_plan(*found);
    }
  }
  statistics_ = forest_.statistics();
  statistics_.iterations = iteration;
  return statistics_.plans > 0 ? PlannerStatus::Found : PlannerStatus::Timeout;
}

NeedleAoRrt::NeedleAoRrt(const PlanningProblem& problem, const PlannerOptions& options)
    : forest_(problem, options), options_(options), best_cost_(forest_.maxLength()) {}

PlannerStatus NeedleAoRrt::solve(const Termination& termination, const PlanCallback& on_plan) {
  if (forest_.feasibility() != PlannerStatus::Found)
    return forest_.feasibility();
  long iteration = statistics_.iterations;
  for (; !termination.reached(iteration); ++iteration) {
    if (forest_.trees() == 0 || forest_.random().chance(options_.new_tree_probability))
      forest_.addRoot();
    const BackwardForest::Sample sample = forest_.drawSample();
    const double sampled_cost = forest_.random().uniform(0.0, best_cost_);
    const double best = best_cost_;
    const double weight = options_.cost_weight;
    const auto candidate = forest_.nearest(
        sample.point,
        [best, sampled_cost, weight](const BackwardForest::Node& node, const SteeringArc& arc) {
          if (node.cost + arc.length >= best)
            return std::numeric_limits<double>::infinity();
          return arc.length + weight * std::abs(node.cost - sampled_cost);
        });
    if (!candidate)
      continue;
    const double length = sample.on_surface ? candidate->arc.length + 0.5 : options_.max_step_mm;
    if (auto found = forest_.extend(*candidate, length)) {
      const double cost = found->plan.totalLength();
      if (cost >= best_cost_)
        continue;  // AO-RRT keeps only improvements
      best_cost_ = cost;
      found->iteration = iteration;
      found->seconds = termination.elapsedSeconds();
      on_plan(*found);
    }
  }
  statistics_ = forest_.statistics();
  statistics_.iterations = iteration;
  return statistics_.plans > 0 ? PlannerStatus::Found : PlannerStatus::Timeout;
}

}  // namespace bullseye
