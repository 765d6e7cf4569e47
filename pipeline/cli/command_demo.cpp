#include <cctype>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/versions.hpp"
#include "errors.hpp"
#include "formats/staged_output.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/phantom.hpp"
#include "jobs/planning_job.hpp"
#include "outputs/case_outputs.hpp"
#include "report/view_anatomy.hpp"

namespace bullseye::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct DemoCommandOptions {
  std::string out = "bullseye-demo";
  double budget_s = 6.0;
  int threads = 2;
  std::uint64_t seed = 1;
  int image_size = 768;
  CacheFlags cache;
};

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int runDemo(const DemoCommandOptions& o) {
  const auto start = Clock::now();
  const fs::path destination = fs::absolute(o.out).lexically_normal();
  pipeline::StagedOutput output(destination, "demo");
  const fs::path staging = fs::absolute(output.dir());

  std::cerr << "bullseye demo (research use only): synthetic phantom, " << o.budget_s
            << " s planning per target, " << o.threads << " threads\n";
  pipeline::PhantomOptions phantom_options;
  phantom_options.seed = o.seed;
  phantom_options.write_dicom = false;
  phantom_options.write_nrrd = false;
  pipeline::writePhantom(pipeline::generatePhantom(phantom_options), staging / "phantom",
                         phantom_options);
  std::cerr << "  phantom written (" << std::fixed << std::setprecision(1) << secondsSince(start)
            << " s)\n";

  const pipeline::CaseFile case_file = pipeline::loadCaseFile(staging / "phantom" / "case.yaml");
  pipeline::PlanJobOptions options = pipeline::planJobOptionsFromCase(case_file);
  options.budget_s = o.budget_s;
  options.threads = o.threads;
  options.seed = o.seed;
  pipeline::CaseOutputOptions outputs;
  outputs.libraries = libraryVersions();
  outputs.environment = o.cache.options();
  outputs.image_size = o.image_size;
  outputs.staging_dir = staging;
  outputs.final_dir = destination;
  outputs.on_warning = [](const std::string& warning) {
    std::cerr << "  warning: " << warning << '\n';
  };
  pipeline::BuiltEnvironment env =
      pipeline::buildCaseEnvironment(case_file, o.cache.options(), outputs);
  reportCacheProblems(env);
  std::cerr << "  environment ready: " << env.surface.triangles << " airway triangles, "
            << env.targets.size() << " targets (" << secondsSince(start) << " s)\n";

  const auto outcomes = pipeline::planTargets(env, options);
  std::cerr << "  planned (" << secondsSince(start) << " s)\n";
  const pipeline::CaseOutputSummary written =
      pipeline::writeCaseOutputs(staging, case_file, std::move(env), options, outcomes, outputs);
  pipeline::writeFileAtomically(
      staging / "bullseye-demo.txt",
      "Written by `bullseye demo`; `bullseye demo --out` replaces this folder.\n"
      "For research use only. Not for clinical use. Coordinates: RAS, mm.\n");
  output.commit();

  std::cerr << "  " << (written.rendered ? "views rendered, " : "") << "report and "
            << written.export_files << " export files written (" << secondsSince(start) << " s)\n";
  for (const auto& outcome : outcomes) {
    std::cerr << "  " << outcome.target.name << ": ";
    if (outcome.search.best_plan)
      std::cerr << "R = " << std::setprecision(2) << outcome.search.best_radius_mm << " mm\n";
    else
      std::cerr << "no plan found\n";
  }
  std::cout << (destination / "report.html").string() << '\n';
  return written.unplanned > 0 ? kExitSomeTargetsUnplanned : kExitOk;
}

}  // namespace

void addDemoCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DemoCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Generate the phantom, plan its targets, write the HTML report and exports; prints the "
      "report's path");
  cmd->add_option("--out", o->out, "Output folder (replaced only if bullseye wrote it)")
      ->capture_default_str();
  cmd->add_option("--budget", o->budget_s, "Planning seconds per target")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Targets planned at once")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Phantom and planner seed")->capture_default_str();
  o->cache.add(*cmd);
  cmd->add_option("--image-size", o->image_size, "Width and height of each rendered view, pixels")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  cmd->callback([o, &exit_code] { exit_code = runDemo(*o); });
}

}  // namespace bullseye::cli
