#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "formats/staged_output.hpp"
#include "ingest/case_file.hpp"
#include "jobs/experiment.hpp"
#include "offscreen_context.hpp"
#include "report/convergence_chart.hpp"

namespace bullseye::cli {

namespace {

struct ExperimentCommandOptions {
  std::string case_file;
  std::string out;
  int targets = 0;
  int runs = 3;
  double budget_s = 10.0;
  std::string variants = "rrt-funnel,rrt-sampling,aorrt-funnel,aorrt-sampling";
  long long seed = 1;
  int threads = 0;
  CacheFlags cache;
};

void writeConvergencePlot(const std::filesystem::path& out, double budget_s) {
  std::vector<pipeline::ConvergenceSeries> series;
  for (const pipeline::VariantCurve& curve : pipeline::readExperimentCurves(out)) {
    pipeline::ConvergenceSeries mean{curve.variant, {}};
    for (std::size_t i = 0; i < curve.seconds.size(); ++i)
      mean.points.emplace_back(curve.seconds[i], curve.mean_r_mm[i]);
    series.push_back(std::move(mean));
  }
  pipeline::writeConvergenceChart(
      series,
      "Best R over time, mean over targets and runs (sd in summary.md), " +
          std::to_string(static_cast<int>(budget_s)) + " s budget",
      out / "convergence.png");
}

void runExperimentCommand(const ExperimentCommandOptions& o) {
  const pipeline::CaseFile case_file = pipeline::loadCaseFile(o.case_file);
  pipeline::ExperimentOptions options;
  options.random_targets = o.targets;
  options.runs = o.runs;
  options.budget_s = o.budget_s;
  options.variants = pipeline::parseExperimentVariants(o.variants);
  options.seed = static_cast<std::uint64_t>(o.seed);
  options.threads = o.threads;
  options.environment = o.cache.options();
  const std::filesystem::path out(o.out);
  // Written in place (finished runs are kept for a resume), so never into a folder
  // of someone else's: an earlier experiment of bullseye's, or a replaceable folder.
  std::error_code ec;
  const bool resume = std::filesystem::is_directory(out / "runs", ec) &&
                      pipeline::manifestCommand(out) == "experiment";
  if (!resume)
    pipeline::requireReplaceableOutput(out);
  std::filesystem::create_directories(out, ec);
  std::vector<std::string> written = pipeline::bullseyeEntries(out);
  pipeline::writeOutputManifest(out, "experiment", written);
  std::cerr << "Experiment on " << case_file.source.string() << " into " << out.string()
            << " (finished runs found there are kept) ...\n";
  const std::size_t ran = pipeline::runExperiment(
      case_file, options, out, [](std::size_t done, std::size_t total, const std::string& label) {
        std::cerr << "  [" << done << "/" << total << "] " << label << '\n';
      });
  try {
    writeConvergencePlot(out, options.budget_s);
  } catch (const render::RenderError& e) {
    std::cerr << "bullseye: warning: convergence.png not rendered: " << e.what() << '\n';
  }
  for (const char* name : {"runs", "runs.csv", "summary.csv", "summary.md", "convergence.png"})
    if (std::filesystem::exists(out / name, ec))
      written.emplace_back(name);
  pipeline::writeOutputManifest(out, "experiment", written);
  std::cout << "Ran " << ran << " runs. Summary: " << (out / "summary.md").string() << '\n';
}

}  // namespace

void addExperimentCommand(CLI::App& app) {
  auto o = std::make_shared<ExperimentCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "Reproduce the paper's evaluation: planners x evaluators over targets and runs (resumable)");
  cmd->add_option("case", o->case_file, "Case file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder (runs already there are kept)")->required();
  cmd->add_option("--targets", o->targets,
                  "Random targets >= 1 mm from obstacles (0: the case's targets)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--runs", o->runs, "Runs per target and variant")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--budget", o->budget_s, "Seconds per run")
      ->check(CLI::Range(0.01, 86400.0))
      ->capture_default_str();
  cmd->add_option("--variants", o->variants, "Comma-separated <planner>-<evaluator>")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", o->threads, "Runs at once (0 = all cores)")
      ->check(CLI::Range(0, 256));
  o->cache.add(*cmd);
  cmd->callback([o] { runExperimentCommand(*o); });
}

}  // namespace bullseye::cli
