#pragma once

// One run's record, runs/<variant>__<target>__<run>.json: where it lives, what it
// holds, and whether a record found there may stand for its run (resume, merge).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/experiment.hpp"
#include "jobs/experiment_grid.hpp"
#include "robustness/start_region_ceiling.hpp"

namespace bullseye::pipeline::experiment_detail {

// Where each run keeps its record: runs/<variant>__<target>__<run>.json, with the
// target names made unique, safe file stems.
struct RunFiles {
  std::filesystem::path dir;
  std::vector<std::string> variant_names;
  std::vector<std::string> target_stems;

  std::filesystem::path of(const Job& j) const {
    return dir / (variant_names[j.variant] + "__" + target_stems[j.target] + "__" +
                  std::to_string(j.run) + ".json");
  }
};

// The records of an experiment in `out`, from its variants' and targets' names
// (from the options and targets of a run, or from a shard's manifest).
RunFiles runFiles(const std::filesystem::path& out, std::vector<std::string> variant_names,
                  const std::vector<std::string>& target_names);
RunFiles runFilesIn(const std::filesystem::path& out, const ExperimentOptions& options,
                    const std::vector<Target>& targets);

// A run interrupted while its record was written leaves bullseye's own hidden
// partial file (.NAME.partial-N) in runs/: gone before the runs start again.
void removePartialRecords(const std::filesystem::path& runs_dir);

// What one run's record must be to stand for job j of this experiment.
struct ExpectedRecord {
  std::string variant;
  std::string target;
  nlohmann::json target_ras;
  std::uint64_t seed = 0;
  std::string setup_key;
};

// Why the record in `file` cannot stand for its run, "" when it can: missing,
// damaged (every field the summaries read is checked, so a bad record is named
// here and never fails later), or made by another setup, seed or target.
std::string recordProblem(const std::filesystem::path& file, const ExpectedRecord& expected);

// Job j's expected record, from the names and positions of the experiment's targets.
ExpectedRecord expectedRecord(const Job& j, const ExperimentOptions& options,
                              const std::vector<std::string>& target_names,
                              const std::vector<nlohmann::json>& target_ras,
                              const std::string& setup_key);

struct PendingJobs {
  std::vector<Job> jobs;
  std::size_t of_another_setup = 0;  // records there that were made otherwise
};

// The jobs of `jobs` whose record in `files` cannot stand for them: a resume runs
// only those.
PendingJobs pendingJobs(const std::vector<Job>& jobs, const RunFiles& files,
                        const ExperimentOptions& options, const std::vector<Target>& targets,
                        const std::string& setup_key);

// What a run's result depends on besides its variant, target and seed: the anatomy
// (every input byte and bullseye's build, as the environment cache keys it), the
// needle, the safety margin, the case's planning options and the run's budget.
// Records and manifests carry its digest, so that a resume or a merge never mixes
// runs that are not comparable.
nlohmann::json experimentSetup(const CaseFile& case_file, const std::string& anatomy_key,
                               const ExperimentOptions& options);
std::string setupKey(const nlohmann::json& setup);

// What bounds a target's R and R* whatever the search finds: computed once per
// target and written into each of its runs' records.
struct TargetBounds {
  double ceiling_mm = 0.0;  // R's, from the wall's clearance (env/wall_potential.hpp)
  // Any start region's anywhere on the wall (largestStartRegionCeiling), when asked.
  std::optional<LargestStartRegionCeiling> largest_region_ceiling;
  // ExperimentOptions::aim_at_largest_ceiling: the wall within that ceiling's radius of
  // its centre, the runs' only goals; empty where it has no centre.
  std::vector<int> aimed_triangles;
};

// Job j's record, from its search's result: what recordProblem checks and the
// summaries read, and what explains the numbers (start clearance, lumen, ceilings).
nlohmann::json runRecord(const Job& j, const ExperimentVariant& variant, const Target& target,
                         const PlanJobOptions& variant_options, std::uint64_t seed,
                         const ExperimentOptions& options, const std::string& setup_key,
                         const TargetSearchResult& result, const Environment& env,
                         const TargetBounds& bounds);

}  // namespace bullseye::pipeline::experiment_detail
