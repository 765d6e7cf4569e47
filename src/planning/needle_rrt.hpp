#pragma once

#include "planning/backward_forest.hpp"

namespace bullseye {

// The steerable-needle RRT of Patil et al. (T-RO 2014) in the backward multi-tree
// strategy: sample a point (surface points with the goal bias), take the node that
// reaches it with the shortest feasible arc (points behind a tip or needing
// r < r_min are unreachable from it), extend along that arc (all the way for a
// surface sample, max_step_mm otherwise), and report every connection to the surface.
class NeedleRrt : public NeedlePlanner {
 public:
  NeedleRrt(const PlanningProblem& problem, const PlannerOptions& options);
  PlannerStatus solve(const Termination& termination, const PlanCallback& on_plan) override;
  const PlannerStatistics& statistics() const override { return statistics_; }
  std::string name() const override { return "rrt"; }

 private:
  BackwardForest forest_;
  PlannerOptions options_;
  PlannerStatistics statistics_;
};

// AO-RRT (Hauser and Zhou, 2016) adapted to the needle: nodes carry their path length
// as cost; samples are drawn in (point, cost) space below the best plan's cost, the
// nearest node minimises arc length + cost_weight * |node cost - sampled cost|, and
// nothing at or above the best cost is extended, so plans get shorter over time.
class NeedleAoRrt : public NeedlePlanner {
 public:
  NeedleAoRrt(const PlanningProblem& problem, const PlannerOptions& options);
  PlannerStatus solve(const Termination& termination, const PlanCallback& on_plan) override;
  const PlannerStatistics& statistics() const override { return statistics_; }
  std::string name() const override { return "aorrt"; }

 private:
  BackwardForest forest_;
  PlannerOptions options_;
  PlannerStatistics statistics_;
  double best_cost_;
};

}  // namespace bullseye
