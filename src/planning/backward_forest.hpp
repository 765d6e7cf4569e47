#pragma once

#include <optional>
#include <vector>

#include "env/surface_point_sampler.hpp"
#include "geometry/random.hpp"
#include "geometry/steering.hpp"
#include "planning/node_index.hpp"
#include "planning/planner.hpp"

namespace bullseye {

// The backward multi-tree strategy of IV-D, shared by the needle RRT and AO-RRT:
// trees rooted at the target with sampled orientations grow toward the insertion
// surface. Reversing the needle's heading makes the backward problem an ordinary
// forward one with the same curvature bound; a path that meets the surface is
// reversed into insertion -> target order.
class BackwardForest {
 public:
  struct Node {
    Pose pose;          // tip pose with the *backward* heading (from the target outward)
    int parent = -1;    // -1 for a root
    SteeringArc arc;    // from the parent's pose to this one
    double cost = 0.0;  // path length from the root
    int tree = 0;       // index of its root's tree, in creation order
  };

  BackwardForest(const PlanningProblem& problem, const PlannerOptions& options);

  // Found when the problem can be attempted; otherwise why not.
  PlannerStatus feasibility() const { return feasibility_; }

  const std::vector<Node>& nodes() const { return nodes_; }
  long trees() const { return trees_; }
  PlannerStatistics& statistics() { return statistics_; }
  Random& random() { return random_; }
  const Environment& environment() const { return *problem_.environment; }
  double maxLength() const { return problem_.environment->needle.max_length_mm; }

  // A new tree at the target with a freshly sampled heading (IV-D, probability p).
  void addRoot();

  // A sample to grow toward: a point of the surface within reach (goal bias) or a
  // point of the workspace around the target.
  struct Sample {
    Eigen::Vector3d point;
    bool on_surface = false;
  };
  Sample drawSample();

  // The node minimising metric(node, steering arc to the point) among nodes that can
  // reach the point with r >= r_min within the needle length; `metric` must be >= the
  // arc length (the search prunes by Euclidean distance).
  using Metric = std::function<double(const Node&, const SteeringArc&)>;
  struct Candidate {
    int node = -1;
    SteeringArc arc;
  };
  std::optional<Candidate> nearest(const Eigen::Vector3d& point, const Metric& metric) const;

  // Follows the candidate's arc for up to `length` mm, checking obstacles every half
  // voxel and the surface on every chord. Returns the plan when the arc meets the
  // surface with an admissible insertion direction; adds the end node otherwise,
  // unless the arc collides, crosses the surface wrongly, or the node could no
  // longer reach the surface within the needle length (pruned).
  std::optional<FoundPlan> extend(const Candidate& candidate, double length);

  // The search loop both planners share, from iteration `statistics.iterations`
  // until `termination`: with probability p (or when there is none) a new tree,
  // a sample, with direct connections the straight plan from the target to a
  // surface sample, the nearest node under the metric `make_metric()` returns
  // (called after the sample is drawn), an extension (all the way for a surface
  // sample, max_step_mm otherwise), and each plan that `accept` keeps reported to
  // `on_plan`. Updates `statistics`; Found once any plan was reported.
  using Acceptance = std::function<bool(const FoundPlan&)>;
  PlannerStatus grow(const Termination& termination, const std::function<Metric()>& make_metric,
                     const Acceptance& accept, const NeedlePlanner::PlanCallback& on_plan,
                     PlannerStatistics& statistics);

  // Potential goal sampling: the best R so far. Goal samples are then drawn only from
  // wall that may beat it, and plans from other wall are not reported. The potential
  // is an estimate, not a bound (env/wall_potential.hpp): wall counts as able to beat
  // R when kPotentialOvershoot times its potential does.
  void raiseRobustnessFloor(double radius_mm);
  static constexpr double kPotentialOvershoot = 1.5;
  // NeedlePlanner::aimNearBest: direct connections also aim at the wall within
  // max(radius, kNearBestMinMm) of `start` (the reachable goal triangles there).
  void aimNearBest(const Eigen::Vector3d& start, double radius_mm);
  static constexpr double kNearBestMinMm = 1.0;
  // Whether a plan starting on `triangle` may beat the floor (always, before any R).
  bool mayBeatFloor(int triangle) const;
  // Whether a plan starting on `triangle` starts on a goal (always, unless the problem
  // names its goal triangles): a path that meets the wall elsewhere on its way to a
  // goal is no plan to it and is not reported.
  bool onGoal(int triangle) const;
  // The triangles goal samples are drawn from now.
  const std::vector<int>& goalTriangles() const { return reachable_surface_->triangles(); }

 private:
  Plan planTo(int node, const SteeringArc& arc, double length) const;
  // extend() from `from`; from_id -1 is a root outside the forest, whose arc is
  // never added as a node.
  std::optional<FoundPlan> extendFrom(const Node& from, int from_id, const SteeringArc& arc,
                                      double length);
  // Direct connections: the straight plan from the target (whose heading is free)
  // to a goal sample, through the same checks as a tree's connection. Its FoundPlan
  // has tree -1.
  std::optional<FoundPlan> connectStraightFromTarget(const Eigen::Vector3d& point);
  void addNode(const Node& node);
  void aimGoalSamples();

  PlanningProblem problem_;
  PlannerOptions options_;
  PlannerStatus feasibility_ = PlannerStatus::Found;
  Random random_;
  std::vector<Node> nodes_;
  NodeIndex index_;
  long trees_ = 0;
  PlannerStatistics statistics_;
  std::optional<SurfacePointSampler> reachable_surface_;  // where goal samples come from
  std::optional<SurfacePointSampler> near_best_;          // the wall around the best start
  std::vector<int> reachable_;                            // every goal triangle within reach
  std::shared_ptr<const std::vector<double>> potential_;  // per surface triangle; guided only
  double robustness_floor_ = 0.0;
  // A ball around the goal triangles: what pruning measures the remaining reach to.
  Eigen::Vector3d goal_centre_ = Eigen::Vector3d::Zero();
  double goal_radius_ = 0.0;
  bool restricted_goals_ = false;
  Eigen::Vector3d sample_lo_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sample_hi_ = Eigen::Vector3d::Zero();
};

}  // namespace bullseye
