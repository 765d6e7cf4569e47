#include "planning/sampling_evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <set>

#include "env/triangle_primitives.hpp"
#include "geometry/random.hpp"

namespace bullseye {

namespace {

// Stops a search when every goal is reached or none was reached for `patience`.
class PatienceTermination {
 public:
  PatienceTermination(double patience_s, double cap_s, long cap_iterations)
      : patience_(patience_s), limit_(Termination::after(cap_s, cap_iterations)) {}
  void progressed() { last_progress_ = std::chrono::steady_clock::now(); }
  bool expired() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_progress_)
               .count() > patience_;
  }
  const Termination& limit() const { return limit_; }

 private:
  double patience_;
  Termination limit_;
  std::chrono::steady_clock::time_point last_progress_ = std::chrono::steady_clock::now();
};

}  // namespace

SamplingEvaluator::SamplingEvaluator(std::shared_ptr<const Environment> environment,
                                     Eigen::Vector3d target, PlannerKind kind,
                                     PlannerOptions planner_options,
                                     SamplingEvaluationOptions options)
    : environment_(std::move(environment)),
      target_(std::move(target)),
      kind_(kind),
      planner_options_(planner_options),
      options_(options) {}

RobustnessEvaluator::Score SamplingEvaluator::score(const Plan& plan, double elapsed_s) {
  const Environment& env = *environment_;
  const Eigen::Vector3d p1 = plan.insertionPose().position;
  // As the funnel's first disc: p_1's clearance less the needle radius (and margin).
  const double reach = std::max(0.0, env.clearance->clearance(p1) - env.collisionDistance());
  std::vector<int> eligible = env.surface->trianglesWithin(p1, reach);
  last_eligible_ = eligible.size();
  last_reached_ = 0;
  Score score;
  if (eligible.empty())
    return score;

  PlanningProblem problem{environment_, target_, options_.insertion, eligible, nullptr};
  PlannerOptions options = planner_options_;
  options.goal_bias = options_.goal_bias;
  // The baseline re-plans to every eligible triangle alike, as the paper's does;
  // potential sampling would skip low wall and recompute the whole wall per plan.
  options.goal_sampling = GoalSampling::Uniform;
  // And with the trees' connections only: the paper's re-planning, whatever the search
  // that found the plan used.
  options.direct_connections = false;
  options.seed = Random::derive(planner_options_.seed, ++evaluations_);
  const auto planner = makePlanner(kind_, problem, options);

  std::set<int> reached;
  const std::set<int> goals(eligible.begin(), eligible.end());
  const double cap =
      std::max(0.0, std::min(options_.max_seconds, options_.search_budget_s - elapsed_s));
  PatienceTermination stop(std::max(options_.min_patience_s, options_.patience_factor * elapsed_s),
                           cap, options_.max_iterations);
  // Run in short slices so the patience rule is checked between them.
  for (long slice_end = 500;; slice_end += 500) {
    Termination slice = Termination::iterations(slice_end);
    planner->solve(slice, [&](const FoundPlan& found) {
      if (goals.count(found.surface_triangle) != 0 &&
          reached.insert(found.surface_triangle).second) {
        stop.progressed();
      }
    });
    if (reached.size() == goals.size() || stop.expired() || stop.limit().reached(slice_end))
      break;
  }
  last_reached_ = reached.size();

  // R: distance from p_1 to the closest eligible triangle no plan reached.
  double radius = reach;
  const TriangleMesh& mesh = env.surface->mesh();
  for (int t : eligible) {
    if (reached.count(t) != 0)
      continue;
    const auto i = static_cast<std::size_t>(t);
    const Eigen::Vector3d q =
        closestPointOnTriangle(p1, mesh.corner(i, 0), mesh.corner(i, 1), mesh.corner(i, 2));
    radius = std::min(radius, (q - p1).norm());
  }
  score.radius_mm = radius;
  return score;
}

}  // namespace bullseye
