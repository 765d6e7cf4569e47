#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "planning/planner.hpp"
#include "planning/region_members.hpp"
#include "planning/start_region.hpp"
#include "robustness/plan_evaluation.hpp"

namespace bullseye {

// Scores a plan's start robustness R (mm). The funnel metric is the paper's method;
// the sampling-based evaluation of section V is its baseline.
class RobustnessEvaluator {
 public:
  virtual ~RobustnessEvaluator() = default;
  struct Score {
    double radius_mm = 0.0;
    std::optional<PlanEvaluation> funnel;  // set by the funnel evaluator
  };
  // `elapsed_s` is the search time at which the plan was found (the sampling
  // evaluation's patience depends on it).
  virtual Score score(const Plan& plan, double elapsed_s) = 0;
  virtual std::string name() const = 0;
};

class FunnelEvaluator : public RobustnessEvaluator {
 public:
  // Each plan is scored by R(alpha*), alpha* = options.scored_heading_error_deg; the
  // other heading errors of `options` are left to addHeadingRobustness on the plan kept.
  FunnelEvaluator(std::shared_ptr<const Environment> environment, EvaluationOptions options);
  Score score(const Plan& plan, double elapsed_s) override;
  std::string name() const override { return "funnel"; }

 private:
  std::shared_ptr<const Environment> environment_;
  EvaluationOptions options_;
};

struct HistoryPoint {
  double seconds = 0.0;
  long iteration = 0;
  double best_radius_mm = 0.0;
};

struct TargetSearchResult {
  PlannerStatus status = PlannerStatus::Timeout;
  std::optional<Plan> best_plan;
  std::optional<PlanEvaluation> best_evaluation;  // funnel evaluator only
  double best_radius_mm = 0.0;
  long plans_found = 0;
  double first_plan_seconds = -1.0;  // -1 when none
  double seconds = 0.0;
  double evaluation_seconds = 0.0;    // of `seconds`, spent scoring plans
  std::vector<HistoryPoint> history;  // every improvement of the best R
  PlannerStatistics statistics;
  // The plans kept for U* (funnel evaluator, with a SearchRegion), and U* itself once
  // findStartRegion has united them (the caller does, with its heading errors).
  std::shared_ptr<RegionMembers> region_members;
  std::optional<StartRegion> start_region;
  long region_updates = 0;  // U* searched during the search (union mode)
};

// What the search keeps for U*. In union mode it needs the wall and the options of
// the funnel evaluation's wall search.
struct SearchRegion {
  RegionOptions options;
  const InsertionSurface* surface = nullptr;
  ValidSurfaceOptions surface_options;
};

// Progress of a running search, for a progress display.
using SearchProgress = std::function<void(double seconds, long plans, double best_radius_mm)>;

// The anytime loop of IV-D: run the planner until `termination`, score every plan
// it reports, keep the most robust one (ties: the earlier), and record each
// improvement. The first plan with R = 0 still counts as found. With `region`, the
// funnel evaluations are offered to the region's members as well; in union mode,
// after every update_every plans that joined, U* is searched about the best start
// and the planner aims at the wall near the piece that limits R*.
// Throws std::invalid_argument for a union-mode region without a surface.
TargetSearchResult runAnytimeSearch(NeedlePlanner& planner, RobustnessEvaluator& evaluator,
                                    const Termination& termination,
                                    const SearchProgress& progress = {},
                                    const SearchRegion* region = nullptr);

}  // namespace bullseye
