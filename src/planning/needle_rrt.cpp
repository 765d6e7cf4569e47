#include "planning/needle_rrt.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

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
    : forest_(problem, options), options_(options) {}

double NeedleAoRrt::costBound(int tree) const {
  if (tree < 0)
    throw std::logic_error("AO-RRT: a direct connection has no tree cost bound");
  const auto t = static_cast<std::size_t>(tree);
  return t < best_cost_.size() ? best_cost_[t] : forest_.maxLength();
}

PlannerStatus NeedleAoRrt::solve(const Termination& termination, const PlanCallback& on_plan) {
  // Samples live in (point, cost) space; a node is extended only below its own
  // tree's best cost, so each tree's plans get shorter while new trees still report
  // their first connection.
  const auto metric = [this]() -> BackwardForest::Metric {
    const double sampled_cost = forest_.random().uniform(0.0, forest_.maxLength());
    const double weight = options_.cost_weight;
    return [this, sampled_cost, weight](const BackwardForest::Node& node, const SteeringArc& arc) {
      if (node.cost + arc.length >= costBound(node.tree))
        return std::numeric_limits<double>::infinity();
      return arc.length + weight * std::abs(node.cost - sampled_cost);
    };
  };
  const auto shorter = [this](const FoundPlan& found) {
    // A direct connection is the shortest plan to its wall point, and belongs to no
    // tree: always reported, so AO-RRT gains the same straight plans as the RRT.
    if (found.tree < 0)
      return true;
    const double cost = found.plan.totalLength();
    if (cost >= costBound(found.tree))
      return false;
    const auto t = static_cast<std::size_t>(found.tree);
    if (best_cost_.size() <= t)
      best_cost_.resize(t + 1, forest_.maxLength());
    best_cost_[t] = cost;
    return true;
  };
  return forest_.grow(termination, metric, shorter, on_plan, statistics_);
}

}  // namespace bullseye
