#include "planning/planner.hpp"

#include <stdexcept>
#include <string>

#include "planning/needle_rrt.hpp"

namespace bullseye {

std::string toString(PlannerStatus status) {
  switch (status) {
    case PlannerStatus::Found:
      return "found";
    case PlannerStatus::Timeout:
      return "timeout";
    case PlannerStatus::InvalidTarget:
      return "invalid_target";
    case PlannerStatus::Unreachable:
      return "unreachable";
  }
  return "unknown";
}

Termination Termination::after(double seconds, long max_iterations) {
  if (!(seconds >= 0.0))
    throw std::invalid_argument("time budget must be >= 0 seconds (got " + std::to_string(seconds) +
                                ")");
  Termination t;
  t.deadline_ = t.start_ +
                std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  t.max_iterations_ = max_iterations;
  return t;
}

Termination Termination::iterations(long max_iterations) {
  Termination t;
  t.max_iterations_ = max_iterations;
  return t;
}

bool Termination::reached(long iteration) const {
  if (iteration >= max_iterations_)
    return true;
  if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed))
    return true;
  // Reading the clock every iteration costs little next to an extension.
  return deadline_ != Clock::time_point::max() && Clock::now() >= deadline_;
}

double Termination::elapsedSeconds() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

PlannerKind parsePlannerKind(const std::string& name) {
  if (name == "rrt")
    return PlannerKind::Rrt;
  if (name == "aorrt" || name == "ao-rrt")
    return PlannerKind::AoRrt;
  throw std::invalid_argument("unknown planner '" + name + "' (expected rrt or aorrt)");
}

GoalSampling parseGoalSampling(const std::string& name) {
  if (name == "uniform")
    return GoalSampling::Uniform;
  if (name == "potential")
    return GoalSampling::Potential;
  throw std::invalid_argument("unknown goal sampling '" + name +
                              "' (expected uniform or potential)");
}

std::string toString(GoalSampling sampling) {
  return sampling == GoalSampling::Uniform ? "uniform" : "potential";
}

std::string toString(PlannerKind kind) {
  return kind == PlannerKind::Rrt ? "rrt" : "aorrt";
}

std::unique_ptr<NeedlePlanner> makePlanner(PlannerKind kind, const PlanningProblem& problem,
                                           const PlannerOptions& options) {
  if (kind == PlannerKind::Rrt)
    return std::make_unique<NeedleRrt>(problem, options);
  return std::make_unique<NeedleAoRrt>(problem, options);
}

}  // namespace bullseye
