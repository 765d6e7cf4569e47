#pragma once

#include <vector>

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
  void raiseRobustnessFloor(double radius_mm) override { forest_.raiseRobustnessFloor(radius_mm); }
  void aimNearBest(const Eigen::Vector3d& start, double radius_mm) override {
    forest_.aimNearBest(start, radius_mm);
  }

 private:
  BackwardForest forest_;
  PlannerOptions options_;
  PlannerStatistics statistics_;
};

// AO-RRT (Hauser and Zhou, 2016) adapted to the needle: nodes carry their path length
// as cost; samples are drawn in (point, cost) space, the nearest node minimises arc
// length + cost_weight * |node cost - sampled cost|, and nothing at or above the
// best cost is extended, so plans get shorter over time.
//
// The cost bound is per tree. IV-D makes every tree started at the target its own
// planning process, repeated as time permits; each is an AO-RRT that reports its
// first connection and then only shorter ones. One bound shared by all trees would
// report only plans shorter than every earlier one (under one per second on
// Med-RAD), and the shortest plans hug the vessels, so R would barely move.
class NeedleAoRrt : public NeedlePlanner {
 public:
  NeedleAoRrt(const PlanningProblem& problem, const PlannerOptions& options);
  PlannerStatus solve(const Termination& termination, const PlanCallback& on_plan) override;
  const PlannerStatistics& statistics() const override { return statistics_; }
  std::string name() const override { return "aorrt"; }
  void raiseRobustnessFloor(double radius_mm) override { forest_.raiseRobustnessFloor(radius_mm); }
  void aimNearBest(const Eigen::Vector3d& start, double radius_mm) override {
    forest_.aimNearBest(start, radius_mm);
  }

 private:
  BackwardForest forest_;
  PlannerOptions options_;
  PlannerStatistics statistics_;
  double costBound(int tree) const;  // the tree's best plan length, else the needle length
  std::vector<double> best_cost_;    // per tree
};

}  // namespace bullseye
