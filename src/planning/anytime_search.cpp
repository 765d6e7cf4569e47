#include "planning/anytime_search.hpp"

#include <chrono>
#include <stdexcept>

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

namespace {

// U* about the best start from the plans kept so far; the planner then aims at the
// wall about the nearest invalid piece (where R* is limited), within half R* (at
// least 1 mm) of it. An open edge or a fully valid component leaves the aim alone.
void aimAtRegionFrontier(NeedlePlanner& planner, const RegionMembers& members,
                         const SearchRegion& region) {
  const RegionMembers::Member& best = *members.members().front();
  const UnionRegion about =
      unionRegionAbout(members.regionMembers(), *region.surface,
                       best.evaluation.surface.insertion_point, 0, region.surface_options);
  const RobustnessRadius& r = about.radius;
  if (r.limited_by != RadiusLimit::RejectedTriangle || r.limiting_triangle < 0)
    return;
  const Eigen::Vector3d frontier =
      region.surface->mesh().centroid(static_cast<std::size_t>(r.limiting_triangle));
  planner.aimNearBest(frontier, std::max(1.0, 0.5 * r.radius_mm));
}

}  // namespace

TargetSearchResult runAnytimeSearch(NeedlePlanner& planner, RobustnessEvaluator& evaluator,
                                    const Termination& termination, const SearchProgress& progress,
                                    const SearchRegion* region) {
  TargetSearchResult result;
  const bool union_mode = region != nullptr && region->options.mode == RegionMode::Union;
  if (union_mode && region->surface == nullptr)
    throw std::invalid_argument("a union-mode search region needs the insertion surface");
  if (region != nullptr)
    result.region_members = std::make_shared<RegionMembers>(region->options);
  long joined_since_update = 0;
  const auto start = std::chrono::steady_clock::now();
  result.status = planner.solve(termination, [&](const FoundPlan& found) {
    const auto scoring = std::chrono::steady_clock::now();
    RobustnessEvaluator::Score score = evaluator.score(found.plan, found.seconds);
    result.evaluation_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - scoring).count();
    ++result.plans_found;
    if (result.first_plan_seconds < 0.0)
      result.first_plan_seconds = found.seconds;
    const bool joined = result.region_members && score.funnel &&
                        result.region_members->offer(found.plan, *score.funnel, score.radius_mm);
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
    if (union_mode && joined && ++joined_since_update >= region->options.update_every) {
      joined_since_update = 0;
      aimAtRegionFrontier(planner, *result.region_members, *region);
      ++result.region_updates;
    }
    if (progress)
      progress(termination.elapsedSeconds(), result.plans_found, result.best_radius_mm);
  });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.statistics = planner.statistics();
  return result;
}

}  // namespace bullseye
