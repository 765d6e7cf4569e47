#include "planning/anytime_search.hpp"

#include <chrono>

namespace bullseye {

FunnelEvaluator::FunnelEvaluator(std::shared_ptr<const Environment> environment,
                                 EvaluationOptions options)
    : environment_(std::move(environment)), options_(std::move(options)) {
  options_.heading_errors_deg.clear();
  if (options_.scored_heading_error_deg > 0.0)
    options_.heading_errors_deg.push_back(options_.scored_heading_error_deg);
}

RobustnessEvaluator::Score FunnelEvaluator::score(const Plan& plan, double /*elapsed_s*/) {
  Score s;
  s.funnel = evaluatePlan(plan, *environment_, options_);
  s.radius_mm =
      s.funnel->funnel.plan_collides ? 0.0 : s.funnel->radiusFor(options_.scored_heading_error_deg);
  return s;
}

TargetSearchResult runAnytimeSearch(NeedlePlanner& planner, RobustnessEvaluator& evaluator,
                                    const Termination& termination,
                                    const SearchProgress& progress) {
  TargetSearchResult result;
  const auto start = std::chrono::steady_clock::now();
  result.status = planner.solve(termination, [&](const FoundPlan& found) {
    const auto scoring = std::chrono::steady_clock::now();
    RobustnessEvaluator::Score score = evaluator.score(found.plan, found.seconds);
    result.evaluation_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - scoring).count();
    ++result.plans_found;
    if (result.first_plan_seconds < 0.0)
      result.first_plan_seconds = found.seconds;
    if (!result.best_plan || score.radius_mm > result.best_radius_mm) {
      result.best_plan = found.plan;
      result.best_radius_mm = score.radius_mm;
      result.best_evaluation = std::move(score.funnel);
      planner.raiseRobustnessFloor(result.best_radius_mm);
      planner.aimNearBest(found.plan.insertionPose().position, result.best_radius_mm);
      // Stamped when the score is known: the sampling evaluation takes a while.
      result.history.push_back(
          {termination.elapsedSeconds(), found.iteration, result.best_radius_mm});
    }
    if (progress)
      progress(termination.elapsedSeconds(), result.plans_found, result.best_radius_mm);
  });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.statistics = planner.statistics();
  return result;
}

}  // namespace bullseye
