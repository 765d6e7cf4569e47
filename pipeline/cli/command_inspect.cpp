#include <iostream>
#include <memory>
#include <string>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/inspect_report.hpp"

namespace bullseye::cli {

namespace {

struct InspectOptions {
  std::string case_file;
  bool json = false;
  std::string clearance = "distance-field";
  int threads = 0;
  CacheFlags cache;
};

void runInspect(const InspectOptions& o) {
  const pipeline::CaseFile case_file = pipeline::loadCaseFile(o.case_file);
  pipeline::EnvironmentBuildOptions options = o.cache.options();
  options.clearance = o.clearance == "kd-tree" ? pipeline::ClearanceKind::KdTree
                                               : pipeline::ClearanceKind::DistanceField;
  options.threads = o.threads;
  const pipeline::BuiltEnvironment env = pipeline::buildEnvironment(case_file, options);
  reportCacheProblems(env);
  if (o.json) {
    std::cout << pipeline::inspectJson(case_file, env).dump(2) << '\n';
  } else {
    std::cout << pipeline::inspectText(case_file, env);
  }
}

}  // namespace

void addInspectCommand(CLI::App& app) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Load a case: grids, label voxels, obstacles, insertion surface, targets, stage times");
  cmd->add_option("case", options->case_file, "Case file (YAML)")->required();
  cmd->add_flag("--json", options->json, "Print one JSON object (keys in docs/case-format.md)");
  cmd->add_option("--clearance", options->clearance, "distance-field or kd-tree")
      ->check(CLI::IsMember({"distance-field", "kd-tree"}))
      ->capture_default_str();
  cmd->add_option("--threads", options->threads,
                  "Threads for the distance transform (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  options->cache.add(*cmd);
  cmd->callback([options] { runInspect(*options); });
}

}  // namespace bullseye::cli
