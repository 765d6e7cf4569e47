#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "formats/results_document.hpp"
#include "ingest/environment_builder.hpp"
#include "robustness/guarantee_check.hpp"

namespace bullseye::pipeline {

// What `bullseye verify` checks of a results document, with its settings.
struct ResultCheckOptions {
  int samples = 200;         // points of U (and of each U(alpha)) by area
  int rim_samples = 100;     // more on U's rim
  int circle_samples = 200;  // wall points inside the circle of R, R* and each R(alpha), R*(alpha)
  std::uint64_t seed = 1;
  bool monte_carlo = false;  // also estimate each region by Monte Carlo and compare
  HeadingMonteCarloOptions monte_carlo_options;
};

struct TargetCheck {
  std::string name;
  bool planned = false;     // false: nothing to check
  bool consistent = false;  // U, its partial triangles and R recomputed as the file has them
  bool witnessed = false;   // every sampled point of U has a witness
  std::size_t sampled = 0;  // points of U sampled
  bool circle = false;      // every sampled point of R's circle certified and witnessed
  bool headings = false;    // each U(alpha), R(alpha) recomputed, witnessed, its circle too
  // U*, R* and each R*(alpha) recomputed from the region's plans, and every sampled
  // point of each circle certified by the plan the file names there, with a witness
  // (true when the file has no start region).
  bool region = false;
  bool passed() const {
    return !planned || (consistent && witnessed && circle && headings && region);
  }
};

struct ResultCheck {
  std::vector<TargetCheck> targets;
  int failures() const;
};

// Each planned target's claim, checked: U and R (and every U(alpha), R(alpha)) are
// recomputed from its plan in `planned` (the environment as the planner built it),
// then witnesses are sought from sampled points of U and of the circle R promises
// against `exact` (an independent clearance, the exact k-d tree over the obstacle
// voxels). What it finds is written to `log`, a line per claim and one per failure.
// Throws InputError when `planned`'s insertion surface is not the one U indexes.
ResultCheck checkResults(const ResultsDocument& results, const BuiltEnvironment& planned,
                         const BuiltEnvironment& exact, const ResultCheckOptions& options,
                         std::ostream& log);

}  // namespace bullseye::pipeline
