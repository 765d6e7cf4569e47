#include "jobs/experiment_merge.hpp"

#include <cstdint>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "formats/staged_output.hpp"
#include "jobs/experiment_grid.hpp"
#include "jobs/experiment_records.hpp"
#include "jobs/experiment_summary.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace experiment_detail {

namespace {

// 2: the setup and its key (records of version 1 carry no setup key).
constexpr int kManifestVersion = 2;

constexpr const char* kManifestName = "experiment.json";

RunFiles runFilesFromManifest(const fs::path& dir, const json& manifest) {
  std::vector<std::string> variant_names;
  for (const json& name : manifest["variants"])
    variant_names.push_back(name.get<std::string>());
  std::vector<std::string> target_names;
  for (const json& target : manifest["targets"])
    target_names.push_back(target["name"].get<std::string>());
  return runFiles(dir, std::move(variant_names), target_names);
}

// The first key in which `other` differs from `first`, shard index aside; "" when none.
std::string firstDifference(const json& first, const json& other) {
  for (const auto& [key, value] : first.items()) {
    if (key == "shard") {
      if (!other.contains(key) || other[key].value("count", 0) != value.value("count", 0))
        return "shard count";
    } else if (!other.contains(key) || other[key] != value) {
      return key;
    }
  }
  for (const auto& [key, value] : other.items())
    if (!first.contains(key))
      return key;
  return "";
}

}  // namespace

json experimentManifest(const std::string& case_id, const std::vector<Target>& targets,
                        double tolerance_mm, const ExperimentOptions& options, const json& setup) {
  json target_list = json::array();
  for (const Target& target : targets)
    target_list.push_back({{"name", target.name}, {"ras", toJson(target.ras)}});
  json variants = json::array();
  for (const ExperimentVariant& variant : options.variants)
    variants.push_back(variant.name);
  return {{"format", "bullseye-experiment"},
          {"version", kManifestVersion},
          {"case_id", case_id},
          {"setup", setup},
          {"setup_key", setupKey(setup)},
          {"targets", target_list},
          {"placement_tolerance_mm", tolerance_mm},
          {"random_targets", options.random_targets},
          {"target_seed", options.target_seed},
          {"runs", options.runs},
          {"budget_s", options.budget_s},
          {"max_iterations", options.max_iterations},
          {"variants", variants},
          {"seed", options.seed},
          {"time_points", options.time_points},
          {"shard", {{"index", options.shard.index}, {"count", options.shard.count}}}};
}

void writeExperimentManifest(const fs::path& out, const json& manifest) {
  writeFileAtomically(out / kManifestName, manifest.dump(2) + "\n");
}

json readShardManifest(const fs::path& dir) {
  const fs::path file = dir / kManifestName;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InputError(file.string() + ": missing (not the folder of a bullseye experiment)");
  json manifest = readJsonFile(file);
  const auto has = [&](const char* key, json::value_t type) {
    const auto it = manifest.find(key);
    return it != manifest.end() && (it->type() == type ||
                                    (type == json::value_t::number_integer &&
                                     it->type() == json::value_t::number_unsigned) ||
                                    (type == json::value_t::number_float && it->is_number()));
  };
  if (!manifest.is_object() || !has("format", json::value_t::string) ||
      manifest["format"] != "bullseye-experiment" || !has("version", json::value_t::number_integer))
    throw InputError(file.string() + ": format: not a bullseye experiment manifest");
  if (manifest["version"] != kManifestVersion) {
    throw InputError(file.string() + ": version: " + manifest["version"].dump() +
                     ", this bullseye merges version " + std::to_string(kManifestVersion) +
                     " (run the shard again with this bullseye)");
  }
  const auto require = [&](const char* key, bool ok) {
    if (!ok)
      throw InputError(file.string() + ": " + key + ": missing, of the wrong type or out of range");
  };
  const auto integerIn = [&](const char* key, long long lo, long long hi) {
    bool ok = false;
    if (const auto it = manifest.find(key); it != manifest.end()) {
      if (it->is_number_unsigned()) {
        const std::uint64_t v = it->get<std::uint64_t>();
        ok =
            v <= static_cast<std::uint64_t>(hi) && (lo <= 0 || v >= static_cast<std::uint64_t>(lo));
      } else if (it->is_number_integer()) {
        const long long v = it->get<long long>();
        ok = v >= lo && v <= hi;
      }
    }
    require(key, ok);
  };
  require("case_id", has("case_id", json::value_t::string));
  require("setup", has("setup", json::value_t::object));
  require("setup_key", has("setup_key", json::value_t::string) &&
                           manifest["setup_key"] == setupKey(manifest["setup"]));
  require("targets", has("targets", json::value_t::array));
  for (const json& target : manifest["targets"])
    require("targets", target.is_object() && target.contains("name") &&
                           target["name"].is_string() && target.contains("ras") &&
                           target["ras"].is_array());
  for (const char* key : {"placement_tolerance_mm", "budget_s"})
    require(key, has(key, json::value_t::number_float));
  integerIn("random_targets", 0, 10000);
  integerIn("runs", 1, 1000);
  integerIn("max_iterations", 0, 1000000000000LL);
  integerIn("time_points", 1, 100000);
  for (const char* key : {"target_seed", "seed"})  // 64-bit seeds: any unsigned integer
    require(key, manifest.contains(key) && manifest[key].is_number_unsigned());
  require("variants", has("variants", json::value_t::array) && !manifest["variants"].empty());
  for (const json& variant : manifest["variants"]) {
    require("variants", variant.is_string() && !variant.get<std::string>().empty() &&
                            variant.get<std::string>().find(',') == std::string::npos);
  }
  const json* shard = has("shard", json::value_t::object) ? &manifest["shard"] : nullptr;
  const auto shardField = [&](const char* key) {
    return shard != nullptr && shard->contains(key) && (*shard)[key].is_number_integer()
               ? (*shard)[key].get<long long>()
               : 0LL;
  };
  require("shard", shardField("index") >= 1 && shardField("index") <= shardField("count") &&
                       shardField("count") <= 10000);
  return manifest;
}

ExperimentOptions optionsFromManifest(const json& manifest, const fs::path& file) {
  ExperimentOptions options;
  options.random_targets = manifest["random_targets"].get<int>();
  options.target_seed = manifest["target_seed"].get<std::uint64_t>();
  options.runs = manifest["runs"].get<int>();
  options.budget_s = manifest["budget_s"].get<double>();
  options.max_iterations = manifest["max_iterations"].get<long>();
  std::string variants;
  for (const json& name : manifest["variants"])
    variants += (variants.empty() ? "" : ",") + name.get<std::string>();
  try {
    options.variants = parseExperimentVariants(variants);
  } catch (const InputError& e) {
    // "--variants: PROBLEM" names the flag; here the variants come from the file.
    const std::string what = e.what();
    const std::string flag = "--variants: ";
    throw InputError(file.string() +
                     ": variants: " + (what.rfind(flag, 0) == 0 ? what.substr(flag.size()) : what));
  }
  options.seed = manifest["seed"].get<std::uint64_t>();
  options.time_points = manifest["time_points"].get<int>();
  return options;
}

}  // namespace experiment_detail

using namespace experiment_detail;

std::size_t mergeExperiments(const std::vector<fs::path>& shards, const fs::path& out) {
  if (shards.empty())
    throw InputError("experiment merge: no shard folder given");
  std::vector<json> manifests;
  for (const fs::path& dir : shards)
    manifests.push_back(readShardManifest(dir));
  const json& first = manifests.front();
  const int count = first["shard"]["count"].get<int>();
  std::vector<int> owner(static_cast<std::size_t>(count) + 1, -1);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const fs::path file = shards[i] / kManifestName;
    const std::string differs = firstDifference(first, manifests[i]);
    if (!differs.empty()) {
      throw InputError(file.string() + ": " + differs + " differs from " +
                       (shards.front() / kManifestName).string() +
                       " (shards of one experiment only)");
    }
    const int index = manifests[i]["shard"]["index"].get<int>();
    int& slot = owner[static_cast<std::size_t>(index)];
    if (slot >= 0) {
      throw InputError(file.string() + ": shard " + std::to_string(index) + "/" +
                       std::to_string(count) + " is given twice (also " +
                       shards[static_cast<std::size_t>(slot)].string() + ")");
    }
    slot = static_cast<int>(i);
  }
  for (int k = 1; k <= count; ++k) {
    if (owner[static_cast<std::size_t>(k)] < 0)
      throw InputError("experiment merge: shard " + std::to_string(k) + "/" +
                       std::to_string(count) + " is missing");
  }
  ExperimentOptions options = optionsFromManifest(first, shards.front() / kManifestName);
  std::vector<std::string> target_names;
  std::vector<json> target_ras;
  for (const json& target : first["targets"]) {
    target_names.push_back(target["name"].get<std::string>());
    target_ras.push_back(target["ras"]);
  }
  const std::string setup_key = first["setup_key"].get<std::string>();
  const std::size_t target_count = first["targets"].size();
  const RunFiles merged = runFilesFromManifest(out, first);
  std::vector<RunFiles> sources;
  for (std::size_t i = 0; i < shards.size(); ++i)
    sources.push_back(runFilesFromManifest(shards[i], manifests[i]));
  const std::vector<Job> jobs = everyJob(options, target_count);
  std::vector<fs::path> records;  // every one checked before anything is written
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const int shard = shardOf(j, count);
    const RunFiles& from =
        sources[static_cast<std::size_t>(owner[static_cast<std::size_t>(shard)])];
    records.push_back(from.of(jobs[j]));
    const std::string problem = recordProblem(
        records.back(), expectedRecord(jobs[j], options, target_names, target_ras, setup_key));
    if (!problem.empty()) {
      throw InputError(records.back().string() + ": " + problem + ", not a finished run of shard " +
                       std::to_string(shard) + "/" + std::to_string(count) +
                       " (run that shard again: it resumes)");
    }
  }
  fs::create_directories(merged.dir);
  for (std::size_t j = 0; j < jobs.size(); ++j)
    writeFileAtomically(merged.of(jobs[j]), readJsonFile(records[j]).dump() + "\n");
  json manifest = first;
  manifest["shard"] = {{"index", 1}, {"count", 1}};
  writeExperimentManifest(out, manifest);
  writeSummaries(out, summarizeRuns(first["case_id"].get<std::string>(), target_count, options,
                                    first["placement_tolerance_mm"].get<double>(), merged));
  return jobs.size();
}

}  // namespace bullseye::pipeline
