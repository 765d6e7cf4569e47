#pragma once

// An experiment folder's experiment.json, written by every run and shard: what the
// merge of shards needs to summarise their runs without the case, and to tell
// whether shards belong to one experiment.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/experiment.hpp"

namespace bullseye::pipeline::experiment_detail {

nlohmann::json experimentManifest(const std::string& case_id, const std::vector<Target>& targets,
                                  double tolerance_mm, const ExperimentOptions& options,
                                  const nlohmann::json& setup);
void writeExperimentManifest(const std::filesystem::path& out, const nlohmann::json& manifest);

// A shard's experiment.json, checked for every key the merge reads, so that a bad
// one is an InputError naming the file and the key, never a JSON exception later.
nlohmann::json readShardManifest(const std::filesystem::path& dir);

// The options a checked manifest was run with, as far as the records and summaries
// depend on them (not threads, the environment or the shard); `file` names it in
// errors.
ExperimentOptions optionsFromManifest(const nlohmann::json& manifest,
                                      const std::filesystem::path& file);

}  // namespace bullseye::pipeline::experiment_detail
