#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "env/environment.hpp"
#include "env/insertion_limits.hpp"
#include "geometry/plan.hpp"

namespace bullseye {

// What a planning problem is (OMPL's split): the environment and the target, plus the
// insertion constraint of the aiming device.
struct PlanningProblem {
  std::shared_ptr<const Environment> environment;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // RAS mm
  InsertionLimits insertion;  // the plan's heading at the wall: its nominal cone
  // When non-empty, only these surface triangles are goals: goal samples are drawn
  // from them, nodes that cannot reach them are pruned, and only plans that start on
  // them are reported (`experiment --aim-at-largest-ceiling`). Empty: every triangle
  // within the needle's reach.
  std::vector<int> goal_triangles;
  // Every surface triangle's potential (env/wall_potential.hpp), for potential goal
  // sampling; shared by the searches of one environment. Computed by the planner
  // when it needs it and this is null.
  std::shared_ptr<const std::vector<double>> wall_potential;
};

enum class PlannerStatus {
  Found,          // at least one plan was reported
  Timeout,        // the termination condition ended the search before any plan
  InvalidTarget,  // the target is inside or too close to an obstacle, or outside the field
  Unreachable,    // no surface lies within the needle's length of the target
};
std::string toString(PlannerStatus status);

// When to stop. The search is a deterministic function of the seed; a wall-clock
// budget cuts it at a machine-dependent point, an iteration budget does not.
class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  static Termination after(double seconds, long max_iterations = std::numeric_limits<long>::max());
  static Termination iterations(long max_iterations);

  bool reached(long iteration) const;
  double elapsedSeconds() const;
  // Lets another thread stop the search (e.g. Ctrl-C); may be null.
  void setCancelFlag(const std::atomic<bool>* cancel) { cancel_ = cancel; }

 private:
  Clock::time_point start_ = Clock::now();
  Clock::time_point deadline_ = Clock::time_point::max();
  long max_iterations_ = std::numeric_limits<long>::max();
  const std::atomic<bool>* cancel_ = nullptr;
};

struct FoundPlan {
  Plan plan;  // insertion pose on the surface -> target
  int surface_triangle = -1;
  int tree = -1;         // which tree of the backward forest (IV-D) found it, from 0;
                         // -1 for a direct connection (PlannerOptions::direct_connections)
  long iteration = 0;    // search iteration that found it
  double seconds = 0.0;  // since solve() started
};

struct PlannerStatistics {
  long iterations = 0;
  long nodes = 0;
  long trees = 0;
  long plans = 0;
  long collision_rejections = 0;
  long pruned = 0;
  // Plans not scored because the wall they start on cannot beat the best R
  // (potential goal sampling only), or is not one of the problem's goal triangles.
  long skipped_plans = 0;
  // Direct connections: straight plans from the target tried, and those reported
  // (they met the wall admissibly and were kept; counted in `plans` too).
  long direct_attempts = 0;
  long direct_plans = 0;
};

// Where goal samples on the airway wall are drawn. Uniform: by area, as in the
// paper. Potential: by area times the wall's potential, and wall whose potential
// cannot beat the best R found so far is no longer aimed at (issue 15).
enum class GoalSampling { Uniform, Potential };
GoalSampling parseGoalSampling(const std::string& name);  // "uniform" or "potential"
std::string toString(GoalSampling sampling);

struct PlannerOptions {
  std::uint64_t seed = 1;
  double goal_bias = 0.2;              // probability of sampling a surface point
  double new_tree_probability = 0.05;  // p of IV-D: start a new tree at the target
  double max_step_mm = 10.0;           // longest extension toward an ordinary sample
  double cost_weight = 1.0;            // AO-RRT: weight of the cost term in its metric
  GoalSampling goal_sampling = GoalSampling::Uniform;
  // Each goal sample on the wall is also tried as a straight plan from the target,
  // and so is a wall point near the best start (NeedlePlanner::aimNearBest). The
  // target's heading is free, and a funnel grows fastest along a straight plan
  // (docs/funnel.md section 1), so where a straight corridor to the wall exists it
  // is worth more than the trees' curved connections (BENCHMARKS.md, "Direct
  // connections"). Off: only the trees connect to the wall, as in the paper.
  bool direct_connections = true;
};

// How a plan is solved: one interface, the steerable-needle RRT and AO-RRT behind it.
// A planner is re-entrant over a shared const environment; one instance per thread.
class NeedlePlanner {
 public:
  using PlanCallback = std::function<void(const FoundPlan&)>;
  virtual ~NeedlePlanner() = default;
  // Grows the search until `termination`, reporting each plan found; plans keep
  // coming in one call (anytime). Throws nothing for an infeasible problem: the
  // status says why.
  virtual PlannerStatus solve(const Termination& termination, const PlanCallback& on_plan) = 0;
  virtual const PlannerStatistics& statistics() const = 0;
  virtual std::string name() const = 0;
  // The best R scored so far (mm). A planner with potential goal sampling stops
  // aiming at, and reporting plans from, wall that cannot beat it; others ignore it.
  virtual void raiseRobustnessFloor(double radius_mm) = 0;
  // The start (on the wall) of the most robust plan so far and its R (mm). With
  // direct connections, each goal sample is then followed by a straight plan to a
  // wall point within max(R, 1 mm) of that start: the best plans are mostly
  // straight, and R changes little between nearby starts, so the best start is
  // refined locally while the trees keep exploring. Others ignore it.
  virtual void aimNearBest(const Eigen::Vector3d& start, double radius_mm) = 0;
};

enum class PlannerKind { Rrt, AoRrt };
PlannerKind parsePlannerKind(const std::string& name);  // "rrt" or "aorrt"
std::string toString(PlannerKind kind);

// Throws std::invalid_argument for a problem without environment or bad options.
std::unique_ptr<NeedlePlanner> makePlanner(PlannerKind kind, const PlanningProblem& problem,
                                           const PlannerOptions& options);

}  // namespace bullseye
