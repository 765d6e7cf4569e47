#pragma once

#include <vector>

#include "env/environment.hpp"
#include "planning/region_members.hpp"
#include "robustness/plan_evaluation.hpp"
#include "robustness/start_region_ceiling.hpp"
#include "robustness/union_region.hpp"

namespace bullseye {

// U* and R* for the plans a search kept, and R*(alpha) for each heading error
// (issue 33). `plans` are the plans U* names, best first; every member index in the
// regions is an index into them.
struct StartRegion {
  struct Heading {
    double heading_error_deg = 0.0;
    UnionRegion region;
  };
  std::vector<Plan> plans;
  std::vector<double> plan_radius_mm;  // each plan's own R
  UnionRegion region;
  std::vector<Heading> heading;  // increasing heading error, no repeats
  // The most any start region about U*'s centre can promise for the centre plan's
  // target, whatever plans certify it: R* and every R*(alpha) are at most it.
  StartRegionCeiling ceiling;
  // The largest ceiling about any candidate's p_1 (findStartRegion only; infinite where
  // the bound does not apply): no centre among the kept plans' starts holds more.
  double candidate_ceiling_mm = 0.0;
  double seconds = 0.0;
  int candidates = 0;  // plans the search kept and U* was sought with
  // What keeping the candidates cost during the search (RegionMembers).
  double keep_seconds = 0.0;
  std::size_t kept_bytes = 0;
};

// The most robust centre among the p_1 of the best members (members.options().centres),
// then U* searched again with only the plans it names (so a rerun with `plans` gives
// the same U*, R* and names), then each U*(alpha) about the same centre from those
// plans' U(alpha). R*(alpha) never exceeds R*(alpha') for alpha' < alpha, and R* and
// R*(alpha) are never below the centre plan's own R and R(alpha).
// Throws std::invalid_argument when `members` is empty.
StartRegion findStartRegion(const RegionMembers& members, const Environment& environment,
                            const EvaluationOptions& options,
                            const std::vector<double>& heading_errors_deg);

// U*, R* and each R*(alpha) about `centre_plan`'s p_1 from these plans, as
// findStartRegion reports them; what verify recomputes from a results file.
StartRegion startRegionOf(const std::vector<Plan>& plans, int centre_plan,
                          const Environment& environment, const EvaluationOptions& options,
                          const std::vector<double>& heading_errors_deg);

}  // namespace bullseye
