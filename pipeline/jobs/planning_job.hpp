#pragma once

#include <optional>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/plan_options.hpp"
#include "formats/result_json.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"

namespace bullseye::pipeline {

// Throws InputError naming the case file and the key for a bad value.
PlanJobOptions planJobOptionsFromCase(const CaseFile& case_file);

// `options` with the aiming cone's axes taken from the case (InsertionLimits::
// scope_axes: each wall triangle's route, BuiltEnvironment::wall_routes) when
// options.aiming_reference is scope_axis; as they are otherwise. Throws InputError
// when the case has no airway tree to take them from. planTargets calls it; so must
// whatever else plans, scores or checks with options read from a case or a result.
PlanJobOptions withAimingAxes(PlanJobOptions options, const BuiltEnvironment& built);

// The evaluator of `options` for one target (the sampling evaluation re-plans
// with the same planner kind and stays inside options.budget_s).
std::unique_ptr<RobustnessEvaluator> makeEvaluator(
    const PlanJobOptions& options, const std::shared_ptr<const Environment>& environment,
    const Eigen::Vector3d& target, const PlannerOptions& planner);

// The wall's potential that potential goal sampling needs, computed once for all
// the searches of an environment; null for uniform sampling.
std::shared_ptr<const std::vector<double>> wallPotentialFor(const PlannerOptions& options,
                                                            const Environment& environment,
                                                            int threads);

// What the search keeps for U* (funnel evaluator only; none for the sampling one).
std::optional<SearchRegion> searchRegionFor(const PlanJobOptions& options,
                                            const Environment& environment);

// After a search: U(alpha) and R(alpha) of the best plan, then U*, R* and R*(alpha)
// of the plans it kept (whose memory is then released).
void finishSearch(TargetSearchResult& search, const Environment& environment,
                  const PlanJobOptions& options);

struct TargetOutcome {
  Target target;
  TargetSearchResult search;
};

// Per-target progress for a display: index into the targets, elapsed seconds,
// plans found, best R so far. Called from worker threads, serialised by the job.
using TargetProgress =
    std::function<void(std::size_t target, double seconds, long plans, double best_r)>;

// Plans every target in parallel (per-target seeds derived from options.seed and
// the target's index, so the result does not depend on the thread count).
std::vector<TargetOutcome> planTargets(const BuiltEnvironment& environment,
                                       const PlanJobOptions& options,
                                       const TargetProgress& progress = {});

// Writes FOLDER/plans/STEM.plan.json for every target with a plan, one file each
// (stems unique, file_names.hpp). Returns how many targets have none.
int writePlanFiles(const std::filesystem::path& folder, const BuiltEnvironment& environment,
                   const std::vector<TargetOutcome>& outcomes);

// The airway's width at the best plan's start (InsertionSurface::lumenWidth: across
// the lumen from p_1); null without a plan or when no wall lies opposite.
nlohmann::json airwayWidthAtStartOrNull(const Environment& environment,
                                        const TargetSearchResult& search);

// results.json ("bullseye-results/1", docs/results-format.md); `libraries` go into
// its software section (the command's, cli/versions.hpp).
nlohmann::json resultsJson(const CaseFile& case_file, const BuiltEnvironment& environment,
                           const PlanJobOptions& options,
                           const std::vector<TargetOutcome>& outcomes,
                           const LibraryVersions& libraries = {});

// Marks every target of `results` with whether its R reaches
// results["placement_tolerance_mm"] (a plan is needed), and counts targets, planned
// targets and those reaching it in results["summary"]. resultsJson calls it; call
// it again after changing results["targets"].
void summarizeTargets(nlohmann::json& results);

}  // namespace bullseye::pipeline
