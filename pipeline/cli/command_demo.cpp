#include <cctype>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "case_file.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "environment_builder.hpp"
#include "errors.hpp"
#include "phantom.hpp"
#include "plan_json.hpp"
#include "planning_job.hpp"
#include "render_results.hpp"
#include "report.hpp"
#include "staged_output.hpp"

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
};

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Paths inside the staging folder become paths inside the final folder.
void relocatePaths(nlohmann::json& j, const std::string& from, const std::string& to) {
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
      s.replace(at, from.size(), to);
    j = s;
  } else if (j.is_structured()) {
    for (auto& item : j)
      relocatePaths(item, from, to);
  }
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
  const pipeline::BuiltEnvironment env = pipeline::buildEnvironment(case_file);
  std::cerr << "  environment ready: " << env.surface.triangles << " airway triangles, "
            << env.targets.size() << " targets (" << secondsSince(start) << " s)\n";

  const auto outcomes = pipeline::planTargets(env, options);
  std::cerr << "  planned (" << secondsSince(start) << " s)\n";
  const int unplanned = pipeline::writePlanFiles(staging, env, outcomes);
  nlohmann::json results = pipeline::resultsJson(case_file, env, options, outcomes);
  relocatePaths(results, staging.string(), destination.string());
  pipeline::writeFileAtomically(staging / "results.json", results.dump(1) + "\n");

  // The views (PNG + renders/index.json); without an OpenGL context the report
  // says "image not rendered" for each.
  pipeline::RenderOptions render_options;
  render_options.width = o.image_size;
  render_options.height = o.image_size;
  render_options.inputs.case_file = staging / "phantom" / "case.yaml";
  render_options.inputs.surface = env.environment.surface;
  try {
    pipeline::renderResults(results, render_options, staging / "renders");
    std::cerr << "  rendered (" << secondsSince(start) << " s)\n";
  } catch (const render::RenderError& e) {
    std::cerr << "  rendering skipped (" << e.what() << "): the report has no images\n";
  }

  pipeline::ReportFolderOptions report_options;
  report_options.renders = staging / "renders";
  report_options.airway = &env.environment.surface->mesh();
  const pipeline::ReportFolderResult written =
      pipeline::writeReportFolder(staging, results, report_options);
  pipeline::writeFileAtomically(
      staging / "bullseye-demo.txt",
      "Written by `bullseye demo`; `bullseye demo --out` replaces this folder.\n"
      "For research use only. Not for clinical use. Coordinates: RAS, mm.\n");
  output.commit();

  std::cerr << "  report and " << written.exports.size() << " export files written ("
            << secondsSince(start) << " s)\n";
  for (const auto& outcome : outcomes) {
    std::cerr << "  " << outcome.target.name << ": ";
    if (outcome.search.best_plan)
      std::cerr << "R = " << std::setprecision(2) << outcome.search.best_radius_mm << " mm\n";
    else
      std::cerr << "no plan found\n";
  }
  std::cout << (destination / "report.html").string() << '\n';
  return unplanned > 0 ? kExitSomeTargetsUnplanned : kExitOk;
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
  cmd->add_option("--image-size", o->image_size, "Width and height of each rendered view, pixels")
      ->check(CLI::Range(64, 4096))
      ->capture_default_str();
  cmd->callback([o, &exit_code] { exit_code = runDemo(*o); });
}

}  // namespace bullseye::cli
