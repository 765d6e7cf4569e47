#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planning/anytime_search.hpp"
#include "planning/sampling_evaluator.hpp"

namespace bullseye::pipeline {

enum class EvaluatorKind { Funnel, Sampling };
// The aiming cone's axis (planner.aiming_reference): the wall's normal, or the scope's
// arrival direction (InsertionLimits::scope_axes, set from the case's airway tree by
// withAimingAxes).
enum class AimingReference { WallNormal, ScopeAxis };
EvaluatorKind parseEvaluatorKind(const std::string& name);  // "funnel" or "sampling"
std::string toString(EvaluatorKind kind);

// How every target of a case is planned. Defaults come from the case file's
// `planner:` section (planJobOptionsFromCase), command-line flags override them.
struct PlanJobOptions {
  PlannerKind planner = PlannerKind::Rrt;
  EvaluatorKind evaluator = EvaluatorKind::Funnel;
  double budget_s = 10.0;   // per target, wall clock
  long max_iterations = 0;  // per target; 0 = no limit. With a limit and a generous
                            // budget the result is bit-reproducible on any machine.
  std::uint64_t seed = 1;
  int threads = 0;  // targets planned at once; 0 = hardware concurrency
  PlannerOptions planner_options;
  // R(alpha) is reported for heading errors of 2 and 5 degrees (the rings of the
  // bullseye view, planner.heading_ring_inner_deg and heading_ring_outer_deg).
  EvaluationOptions evaluation = [] {
    EvaluationOptions e;
    e.heading_errors_deg = {2.0, 5.0};
    return e;
  }();
  SamplingEvaluationOptions sampling;
  RegionOptions region;  // U* and R* of the plans the search keeps (funnel evaluator)
  AimingReference aiming_reference = AimingReference::WallNormal;
};

// One declaration per planning option: its key (`planner.KEY` in a case file, the
// same key in results.json `options`), what values it takes, what it means, and how
// it reads and writes PlanJobOptions. The case validator, planJobOptionsFromCase,
// the CLI flags that set these options, results.json and bullseye verify all use
// this table; docs/case-format.md lists it (a test keeps the two in step).
struct PlanOption {
  enum class Kind { Choice, Number, Integer };
  std::string key;
  std::string json_key;  // in results.json `options` (the key, but "planner" for algorithm)
  Kind kind = Kind::Number;
  std::vector<std::string> choices;  // Kind::Choice
  double min = 0.0;                  // Kind::Number and Kind::Integer, inclusive
  double max = 0.0;
  bool min_exclusive = false;
  std::string meaning;
  std::function<void(PlanJobOptions&, const std::string& choice, double number)> set;
  std::function<nlohmann::json(const PlanJobOptions&)> get;

  // The values it takes, as the docs and the error messages say them.
  std::string range() const;
};

const std::vector<PlanOption>& planOptions();
const std::vector<std::string>& planOptionKeys();

// Sets one option from its text (a case file's scalar, a flag's value). Throws
// bullseye::InputError "WHERE: KEY: PROBLEM (got 'TEXT')" for an unknown key, a value
// of the wrong kind or one out of range. Integers are read as integers (a seed keeps
// all 64 bits).
void setPlanOption(PlanJobOptions& options, const std::string& key, const std::string& text,
                   const std::string& where);

// Every option by its json_key, as results.json records them.
nlohmann::json planOptionsJson(const PlanJobOptions& options);
// The options a results.json recorded, over the defaults (unknown keys are ignored:
// a newer bullseye's); throws InputError naming `where` for a bad value.
PlanJobOptions planOptionsFromJson(const nlohmann::json& recorded, const std::string& where);

}  // namespace bullseye::pipeline
