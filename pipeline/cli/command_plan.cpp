#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/plan_flags.hpp"
#include "cli/versions.hpp"
#include "errors.hpp"
#include "formats/staged_output.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "jobs/planning_job.hpp"
#include "outputs/case_outputs.hpp"
#include "report/view_anatomy.hpp"

namespace bullseye::cli {

namespace {

struct PlanCommandOptions {
  std::string case_file;
  std::string out;
  PlanOptionFlags planning;
  CacheFlags cache;  // --planner, --evaluator, --budget, --iterations, --seed, --threads
  bool quiet = false;
  bool verbose = false;
  bool no_render = false;
  bool no_report = false;
  bool force = false;
};

// One line per target at most once a second, plus every improvement in verbose mode.
class ProgressPrinter {
 public:
  ProgressPrinter(const pipeline::BuiltEnvironment& env, double budget, bool verbose)
      : env_(env), budget_(budget), verbose_(verbose), last_(env.targets.size(), -1.0) {}
  void operator()(std::size_t target, double seconds, long plans, double best_r) {
    if (!verbose_ && seconds - last_[target] < 1.0)
      return;
    last_[target] = seconds;
    std::cerr << "  " << env_.targets[target].name << ": " << std::fixed << std::setprecision(1)
              << seconds << "/" << budget_ << " s, " << plans << " plans, best R "
              << std::setprecision(2) << best_r << " mm\n";
  }

 private:
  const pipeline::BuiltEnvironment& env_;
  double budget_;
  bool verbose_;
  std::vector<double> last_;
};

int runPlan(const PlanCommandOptions& o) {
  const pipeline::CaseFile case_file = pipeline::loadCaseFile(o.case_file);
  pipeline::PlanJobOptions options = pipeline::planJobOptionsFromCase(case_file);
  o.planning.apply(options);

  const std::filesystem::path out_dir =
      !o.out.empty() ? std::filesystem::path(o.out) : case_file.output;
  if (out_dir.empty())
    throw InputError(case_file.source.string() + ": no output folder (give --out or `output:`)");
  pipeline::StagedOutput output(out_dir, "plan", o.force);
  const std::filesystem::path log_file = output.dir() / "bullseye.log";
  auto log = spdlog::basic_logger_mt("plan", log_file.string());
  log->set_level(spdlog::level::info);
  // spdlog reports a failed write on stderr and goes on; the run must fail instead.
  auto log_error = std::make_shared<std::string>();
  log->set_error_handler([log_error](const std::string& message) {
    if (log_error->empty())
      *log_error =
          message.substr(message.rfind(": ") == std::string::npos ? 0 : message.rfind(": ") + 2);
  });
  log->info("case {} ({})", case_file.case_id, case_file.source.string());

  if (!o.quiet)
    std::cerr << "Loading " << case_file.source.string() << " ...\n";
  pipeline::CaseOutputOptions outputs;
  outputs.libraries = libraryVersions();
  outputs.environment = o.cache.options();
  outputs.render = !o.no_render;
  outputs.report = !o.no_report;
  outputs.on_step = [&](const std::string& step) {
    if (!o.quiet && step == "rendering")
      std::cerr << "Rendering ...\n";
  };
  outputs.on_warning = [&](const std::string& warning) {
    log->warn("{}", warning);
    std::cerr << "bullseye: warning: " << warning << '\n';
  };
  pipeline::BuiltEnvironment env =
      pipeline::buildCaseEnvironment(case_file, o.cache.options(), outputs);
  reportCacheProblems(env);
  log->info("environment ready in {:.2f} s (cache {}): {} surface triangles, {} targets",
            env.total_seconds, pipeline::toString(env.cache.outcome), env.surface.triangles,
            env.targets.size());
  for (const pipeline::StageRecord& stage : env.stages)
    log->info("  stage {}: {:.2f} s, peak {:.0f} MiB", stage.name, stage.seconds,
              stage.peak_rss_mb);
  if (!o.quiet) {
    std::cerr << "Environment ready in " << std::fixed << std::setprecision(1) << env.total_seconds
              << " s: " << env.surface.triangles << " surface triangles, " << env.targets.size()
              << " targets. Planning (" << toString(options.planner) << " + "
              << pipeline::toString(options.evaluator) << ", " << options.budget_s
              << " s per target) ...\n";
  }
  ProgressPrinter printer(env, options.budget_s, o.verbose);
  const auto outcomes = pipeline::planTargets(
      env, options,
      o.quiet ? pipeline::TargetProgress{} : pipeline::TargetProgress(std::ref(printer)));

  for (const auto& outcome : outcomes) {
    log->info("target {}: {} plans, best R {:.3f} mm, status {}", outcome.target.name,
              outcome.search.plans_found, outcome.search.best_radius_mm,
              toString(outcome.search.status));
  }
  const pipeline::CaseOutputSummary written = pipeline::writeCaseOutputs(
      output.dir(), case_file, std::move(env), options, outcomes, outputs);
  log->flush();
  spdlog::drop(log->name());
  if (!log_error->empty())
    throw OutputError("cannot write " + log_file.string() + ": " + *log_error);
  output.commit();
  if (!output.movedAside().empty()) {
    std::cerr << "Moved the folder that was at " << output.destination().string() << " to "
              << output.movedAside().string() << " (--force; nothing was deleted)\n";
  }

  std::cout << "Results: " << (output.destination() / "results.json").string() << '\n';
  if (!o.no_report)
    std::cout << "Report:  " << (output.destination() / "report.html").string() << '\n';
  for (const auto& outcome : outcomes) {
    std::cout << "  " << outcome.target.name << ": ";
    if (outcome.search.best_plan) {
      std::cout << "R = " << std::fixed << std::setprecision(2) << outcome.search.best_radius_mm
                << " mm";
      // R* of the plans kept, and the most any start region about its centre can hold.
      if (const auto& region = outcome.search.start_region) {
        std::cout << ", R* = " << region->region.radius.radius_mm << " mm";
        if (std::isfinite(region->ceiling.radius_mm))
          std::cout << " (at most " << region->ceiling.radius_mm << " mm there)";
      }
      std::cout << " (" << outcome.search.plans_found << " plans)\n";
    } else {
      std::cout << "no plan found (" << toString(outcome.search.status)
                << (outcome.target.unplannable_reason.empty()
                        ? ""
                        : ": " + outcome.target.unplannable_reason)
                << ")\n";
    }
  }
  return written.unplanned > 0 ? kExitSomeTargetsUnplanned : kExitOk;
}

}  // namespace

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlanCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan every target of a case and score each plan's start robustness R");
  cmd->add_option("case", o->case_file, "Case file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder (default: the case's `output`)");
  o->planning.add(*cmd, "--planner", "algorithm", "default: case, else rrt");
  o->planning.add(*cmd, "--evaluator", "evaluator", "default: case, else funnel");
  o->planning.add(*cmd, "--budget", "budget_s", "default: case, else 10");
  o->planning.add(*cmd, "--iterations", "iterations", "default: case, else 0");
  o->planning.add(*cmd, "--seed", "seed", "default: case, else 1");
  o->planning.add(*cmd, "--threads", "threads", "default: case, else 0");
  o->planning.add(*cmd, "--goal-sampling", "goal_sampling", "default: case, else uniform");
  o->planning.add(*cmd, "--direct-connections", "direct_connections", "default: case, else on");
  o->planning.add(*cmd, "--heading-tolerance", "heading_tolerance_deg",
                  "default: case, else 0 (degrees)");
  o->planning.add(*cmd, "--region", "region", "default: case, else single");
  o->planning.add(*cmd, "--aiming-reference", "aiming_reference",
                  "default: case, else wall_normal");
  o->planning.add(*cmd, "--aiming-angle", "aiming_max_angle_deg",
                  "default: case, else 90 (degrees)");
  o->cache.add(*cmd);
  cmd->add_flag("--quiet", o->quiet, "No progress output");
  cmd->add_flag("--force", o->force,
                "If --out holds files bullseye did not write, move them aside (to "
                "OUT.moved-TIME) instead of refusing");
  cmd->add_flag("--verbose", o->verbose, "Report every improvement");
  cmd->add_flag("--no-render", o->no_render, "Do not render images");
  cmd->add_flag("--no-report", o->no_report, "Do not write the HTML report");
  cmd->callback([o, &exit_code] { exit_code = runPlan(*o); });
}

}  // namespace bullseye::cli
