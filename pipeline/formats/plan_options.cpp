#include "formats/plan_options.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include "errors.hpp"

namespace bullseye::pipeline {

EvaluatorKind parseEvaluatorKind(const std::string& name) {
  if (name == "funnel")
    return EvaluatorKind::Funnel;
  if (name == "sampling")
    return EvaluatorKind::Sampling;
  throw InputError("unknown evaluator '" + name + "' (expected funnel or sampling)");
}

std::string toString(EvaluatorKind kind) {
  return kind == EvaluatorKind::Funnel ? "funnel" : "sampling";
}

namespace {

using Kind = PlanOption::Kind;
using json = nlohmann::json;

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

PlanOption choice(std::string key, std::vector<std::string> choices, std::string meaning,
                  std::function<void(PlanJobOptions&, const std::string&)> set,
                  std::function<json(const PlanJobOptions&)> get) {
  PlanOption o;
  o.key = key;
  o.json_key = std::move(key);
  o.kind = Kind::Choice;
  o.choices = std::move(choices);
  o.meaning = std::move(meaning);
  o.set = [set = std::move(set)](PlanJobOptions& p, const std::string& c, double) { set(p, c); };
  o.get = std::move(get);
  return o;
}

PlanOption numeric(Kind kind, std::string key, double min, double max, bool min_exclusive,
                   std::string meaning, std::function<void(PlanJobOptions&, double)> set,
                   std::function<json(const PlanJobOptions&)> get) {
  PlanOption o;
  o.key = key;
  o.json_key = std::move(key);
  o.kind = kind;
  o.min = min;
  o.max = max;
  o.min_exclusive = min_exclusive;
  o.meaning = std::move(meaning);
  o.set = [set = std::move(set)](PlanJobOptions& p, const std::string&, double v) { set(p, v); };
  o.get = std::move(get);
  return o;
}

// 2^64 - 1 as a double rounds up to 2^64; seeds are parsed as integers, not through it.
constexpr double kMaxSeed = 18446744073709551615.0;

std::vector<PlanOption> declare() {
  std::vector<PlanOption> all;
  PlanOption algorithm = choice(
      "algorithm", {"rrt", "aorrt"},
      "the planner: rrt (needle RRT, backward from the target) or aorrt (asymptotically "
      "optimal RRT)",
      [](PlanJobOptions& o, const std::string& c) {
        o.planner = c == "rrt" ? PlannerKind::Rrt : PlannerKind::AoRrt;
      },
      [](const PlanJobOptions& o) { return json(toString(o.planner)); });
  algorithm.json_key = "planner";
  all.push_back(std::move(algorithm));
  all.push_back(choice(
      "evaluator", {"funnel", "sampling"},
      "how each plan's start robustness R is scored: funnel (the certified funnel) or "
      "sampling (re-planning from sampled starts, the paper's baseline)",
      [](PlanJobOptions& o, const std::string& c) { o.evaluator = parseEvaluatorKind(c); },
      [](const PlanJobOptions& o) { return json(toString(o.evaluator)); }));
  all.push_back(numeric(
      Kind::Number, "budget_s", 0.0, 86400.0, true, "planning time per target, seconds",
      [](PlanJobOptions& o, double v) { o.budget_s = v; },
      [](const PlanJobOptions& o) { return json(o.budget_s); }));
  all.push_back(numeric(
      Kind::Integer, "iterations", 0.0, 1e12, false,
      "iteration limit per target, 0 for none; with a limit the result is the same on "
      "every machine",
      [](PlanJobOptions& o, double v) { o.max_iterations = static_cast<long>(v); },
      [](const PlanJobOptions& o) { return json(o.max_iterations); }));
  all.push_back(numeric(
      Kind::Integer, "seed", 0.0, kMaxSeed, false,
      "random seed; each target's stream derives from it and the target's index",
      [](PlanJobOptions&, double) {},  // set from the integer text, below
      [](const PlanJobOptions& o) { return json(o.seed); }));
  all.push_back(numeric(
      Kind::Integer, "threads", 0.0, 256.0, false,
      "targets planned at once, 0 for every core; results do not depend on it",
      [](PlanJobOptions& o, double v) { o.threads = static_cast<int>(v); },
      [](const PlanJobOptions& o) { return json(o.threads); }));
  all.push_back(numeric(
      Kind::Number, "goal_bias", 0.0, 1.0, false,
      "chance that a sample is a point of the airway wall within reach",
      [](PlanJobOptions& o, double v) { o.planner_options.goal_bias = v; },
      [](const PlanJobOptions& o) { return json(o.planner_options.goal_bias); }));
  all.push_back(choice(
      "goal_sampling", {"uniform", "potential"},
      "where goal samples on the airway wall are drawn: uniform (by area, the paper's) or "
      "potential (by area times the wall's potential, skipping wall that cannot beat the "
      "best R so far)",
      [](PlanJobOptions& o, const std::string& c) {
        o.planner_options.goal_sampling = parseGoalSampling(c);
      },
      [](const PlanJobOptions& o) { return json(toString(o.planner_options.goal_sampling)); }));
  all.push_back(choice(
      "direct_connections", {"on", "off"},
      "on: each goal sample on the airway wall is also tried as a straight plan from the "
      "target, along which the funnel grows fastest, and so is a wall point near the best "
      "start so far; off: only the trees connect to the wall (the paper's)",
      [](PlanJobOptions& o, const std::string& c) {
        o.planner_options.direct_connections = c == "on";
      },
      [](const PlanJobOptions& o) {
        return json(o.planner_options.direct_connections ? "on" : "off");
      }));
  all.push_back(choice(
      "region", {"single", "union"},
      "what the search grows: single (the best plan's own start region, the paper's "
      "metric) or union (the region many kept plans certify together, U*: goal samples "
      "near its frontier); both report R and R*",
      [](PlanJobOptions& o, const std::string& c) { o.region.mode = parseRegionMode(c); },
      [](const PlanJobOptions& o) { return json(toString(o.region.mode)); }));
  all.push_back(numeric(
      Kind::Integer, "region_plans", 1.0, 256.0, false,
      "plans the search keeps for the union region U* (bounded memory)",
      [](PlanJobOptions& o, double v) { o.region.max_members = static_cast<int>(v); },
      [](const PlanJobOptions& o) { return json(o.region.max_members); }));
  all.push_back(numeric(
      Kind::Number, "new_tree_probability", 0.0, 1.0, false,
      "chance per iteration of starting a new tree at the target with a random heading",
      [](PlanJobOptions& o, double v) { o.planner_options.new_tree_probability = v; },
      [](const PlanJobOptions& o) { return json(o.planner_options.new_tree_probability); }));
  all.push_back(numeric(
      Kind::Number, "max_step_mm", 0.1, 100.0, false, "longest tree extension, mm",
      [](PlanJobOptions& o, double v) { o.planner_options.max_step_mm = v; },
      [](const PlanJobOptions& o) { return json(o.planner_options.max_step_mm); }));
  all.push_back(numeric(
      Kind::Number, "max_insertion_angle_deg", 1.0, 90.0, false,
      "largest angle between the needle and the airway wall's normal at the start, degrees",
      [](PlanJobOptions& o, double v) {
        o.evaluation.surface.insertion.max_insertion_angle_deg = v;
      },
      [](const PlanJobOptions& o) {
        return json(o.evaluation.surface.insertion.max_insertion_angle_deg);
      }));
  all.push_back(numeric(
      Kind::Number, "aiming_max_angle_deg", 1.0, 90.0, false,
      "the aiming device's cone: it sets needle headings within this angle of its axis "
      "(planner.aiming_reference), so every plan starts and every certified heading lies in "
      "it, degrees",
      [](PlanJobOptions& o, double v) { o.evaluation.surface.insertion.aiming_max_angle_deg = v; },
      [](const PlanJobOptions& o) {
        return json(o.evaluation.surface.insertion.aiming_max_angle_deg);
      }));
  all.push_back(choice(
      "aiming_reference", {"wall_normal", "scope_axis"},
      "the aiming cone's axis: wall_normal (the airway wall's normal at the start) or "
      "scope_axis (the direction the bronchoscope arrives in along the airway tree, the "
      "device at its tip); the needle still enters within max_insertion_angle_deg of the "
      "normal",
      [](PlanJobOptions& o, const std::string& c) {
        o.aiming_reference =
            c == "scope_axis" ? AimingReference::ScopeAxis : AimingReference::WallNormal;
      },
      [](const PlanJobOptions& o) {
        return json(o.aiming_reference == AimingReference::ScopeAxis ? "scope_axis"
                                                                     : "wall_normal");
      }));
  all.push_back(numeric(
      Kind::Number, "heading_tolerance_deg", 0.0, 20.0, false,
      "heading error the search plans for: it keeps the plan with the largest R(alpha), the "
      "radius of the start region from which every heading within alpha of the certified "
      "one is safe, degrees; 0 for position error alone (the paper's); funnel evaluator only",
      [](PlanJobOptions& o, double v) { o.evaluation.scored_heading_error_deg = v; },
      [](const PlanJobOptions& o) { return json(o.evaluation.scored_heading_error_deg); }));
  for (const auto& [key, index, which] :
       {std::tuple{"heading_ring_inner_deg", std::size_t{0}, "inner"},
        std::tuple{"heading_ring_outer_deg", std::size_t{1}, "outer"}}) {
    all.push_back(numeric(
        Kind::Number, key, 0.0, 20.0, false,
        std::string("heading error of the ") + which +
            " ring: U(alpha) and R(alpha) for it are reported with the plan kept, degrees; "
            "0 for none",
        [index = index](PlanJobOptions& o, double v) {
          o.evaluation.heading_errors_deg.resize(2, 0.0);
          o.evaluation.heading_errors_deg[index] = v;
        },
        [index = index](const PlanJobOptions& o) {
          const auto& rings = o.evaluation.heading_errors_deg;
          return json(index < rings.size() ? rings[index] : 0.0);
        }));
  }
  all.push_back(numeric(
      Kind::Number, "extension_mm", 0.0, 100.0, false,
      "straight extension of the funnel before the start pose (paper IV-C), mm",
      [](PlanJobOptions& o, double v) { o.evaluation.funnel.extension_mm = v; },
      [](const PlanJobOptions& o) { return json(o.evaluation.funnel.extension_mm); }));
  all.push_back(numeric(
      Kind::Number, "funnel_step_mm", 0.0, 5.0, false,
      "spacing of the funnel's discs along the plan, mm; 0 for half a voxel (never coarser)",
      [](PlanJobOptions& o, double v) { o.evaluation.funnel.step_mm = v; },
      [](const PlanJobOptions& o) { return json(o.evaluation.funnel.step_mm); }));
  return all;
}

// `where` ends where the key goes: "case.yaml: planner." or "--budget: planner.".
[[noreturn]] void bad(const std::string& where, const std::string& key, const std::string& problem,
                      const std::string& text) {
  throw InputError(where + key + ": " + problem + " (got '" + text + "')");
}

}  // namespace

std::string PlanOption::range() const {
  if (kind == Kind::Choice) {
    std::string s;
    for (std::size_t i = 0; i < choices.size(); ++i)
      s += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
    return s;
  }
  const std::string what = kind == Kind::Integer ? "an integer" : "a number";
  if (key == "seed")
    return "an integer >= 0 (64 bits)";
  return what + " in " + (min_exclusive ? "(" : "[") + number(min) + ", " + number(max) + "]";
}

const std::vector<PlanOption>& planOptions() {
  static const std::vector<PlanOption> all = declare();
  return all;
}

const std::vector<std::string>& planOptionKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& o : planOptions())
      k.push_back(o.key);
    return k;
  }();
  return keys;
}

void setPlanOption(PlanJobOptions& options, const std::string& key, const std::string& text,
                   const std::string& where) {
  const PlanOption* option = nullptr;
  for (const auto& o : planOptions())
    if (o.key == key)
      option = &o;
  if (option == nullptr)
    bad(where, key, "not a planning option", text);
  if (option->kind == Kind::Choice) {
    for (const auto& c : option->choices) {
      if (c == text) {
        option->set(options, c, 0.0);
        return;
      }
    }
    bad(where, key, "must be " + option->range(), text);
  }
  if (option->kind == Kind::Integer) {
    const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    if (!digits)
      bad(where, key, "must be " + option->range(), text);
    unsigned long long value = 0;
    try {
      value = std::stoull(text);
    } catch (const std::exception&) {
      bad(where, key, "must be " + option->range(), text);
    }
    if (static_cast<double>(value) > option->max)
      bad(where, key, "must be " + option->range(), text);
    if (key == "seed")
      options.seed = static_cast<std::uint64_t>(value);
    else
      option->set(options, text, static_cast<double>(value));
    return;
  }
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    bad(where, key, "must be " + option->range(), text);
  }
  const bool above_min = option->min_exclusive ? value > option->min : value >= option->min;
  if (used != text.size() || !std::isfinite(value) || !above_min || !(value <= option->max))
    bad(where, key, "must be " + option->range(), text);
  option->set(options, text, value);
}

nlohmann::json planOptionsJson(const PlanJobOptions& options) {
  json out = json::object();
  for (const auto& o : planOptions())
    out[o.json_key] = o.get(options);
  return out;
}

PlanJobOptions planOptionsFromJson(const nlohmann::json& recorded, const std::string& where) {
  PlanJobOptions options;
  if (!recorded.is_object())
    throw InputError(where + ": options must be an object");
  for (const auto& o : planOptions()) {
    const auto it = recorded.find(o.json_key);
    if (it == recorded.end() || it->is_null())
      continue;
    const std::string text = it->is_string() ? it->get<std::string>() : it->dump();
    setPlanOption(options, o.key, text, where + ": options.");
  }
  return options;
}

}  // namespace bullseye::pipeline
