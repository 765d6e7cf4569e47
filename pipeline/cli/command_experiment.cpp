#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "errors.hpp"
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
  std::string variants =
      "rrt-funnel-uniform-tree,rrt-sampling-uniform-tree,aorrt-funnel-uniform-tree,aorrt-sampling-"
      "uniform-tree";
  long long seed = 1;
  int threads = 0;
  long long iterations = 0;
  std::string shard = "1/1";
  bool largest_region_ceiling = false;
  bool aim_at_largest_ceiling = false;
  CacheFlags cache;
};

struct MergeCommandOptions {
  std::vector<std::string> shards;
  std::string out;
};

// DIR/convergence.png from DIR/runs.csv, whose grid is in seconds or iterations.
void writeConvergencePlot(const std::filesystem::path& out) {
  std::vector<pipeline::ConvergenceSeries> series;
  double end = 0.0;
  for (const pipeline::VariantCurve& curve : pipeline::readExperimentCurves(out)) {
    pipeline::ConvergenceSeries mean{curve.variant, {}};
    for (std::size_t i = 0; i < curve.seconds.size(); ++i) {
      mean.points.emplace_back(curve.seconds[i], curve.mean_r_mm[i]);
      end = std::max(end, curve.seconds[i]);
    }
    series.push_back(std::move(mean));
  }
  const bool iterations = pipeline::experimentGridIsIterations(out);
  const std::string budget = iterations
                                 ? std::to_string(static_cast<long long>(end)) + " iterations"
                                 : std::to_string(static_cast<long long>(end + 0.5)) + " s budget";
  pipeline::writeConvergenceChart(
      series,
      (iterations ? "Best R over iterations" : "Best R over time") +
          std::string(", mean over targets and runs (sd in summary.md), ") + budget,
      iterations ? "iterations" : "time (s)", out / "convergence.png");
}

// Experiments are written in place (finished runs are kept for a resume), so never
// into a folder of someone else's: only an earlier experiment of bullseye's, or a
// replaceable folder. Returns what bullseye wrote there before.
std::vector<std::string> claimExperimentFolder(const std::filesystem::path& out) {
  std::error_code ec;
  const bool resume = std::filesystem::is_directory(out / "runs", ec) &&
                      pipeline::manifestCommand(out) == "experiment";
  if (!resume)
    pipeline::requireReplaceableOutput(out);
  std::filesystem::create_directories(out, ec);
  std::vector<std::string> written = pipeline::bullseyeEntries(out);
  pipeline::writeOutputManifest(out, "experiment", written);
  return written;
}

void writeConvergencePlotOrWarn(const std::filesystem::path& out) {
  try {
    writeConvergencePlot(out);
  } catch (const render::RenderError& e) {
    std::cerr << "bullseye: warning: convergence.png not rendered: " << e.what() << '\n';
  }
}

// convergence.png (a shard has none) and the output manifest.
void finishExperimentFolder(const std::filesystem::path& out, std::vector<std::string> written) {
  std::error_code ec;
  if (std::filesystem::exists(out / "runs.csv", ec))
    writeConvergencePlotOrWarn(out);
  for (const char* name :
       {"experiment.json", "runs", "runs.csv", "summary.csv", "summary.md", "convergence.png"})
    if (std::filesystem::exists(out / name, ec))
      written.emplace_back(name);
  pipeline::writeOutputManifest(out, "experiment", written);
}

void runExperimentCommand(const ExperimentCommandOptions& o) {
  if (o.case_file.empty())
    throw InputError("experiment: a case file is required (or: experiment merge)");
  const pipeline::CaseFile case_file = pipeline::loadCaseFile(o.case_file);
  pipeline::ExperimentOptions options;
  options.random_targets = o.targets;
  options.runs = o.runs;
  options.budget_s = o.budget_s;
  options.max_iterations = static_cast<long>(o.iterations);
  options.variants = pipeline::parseExperimentVariants(o.variants);
  options.seed = static_cast<std::uint64_t>(o.seed);
  options.threads = o.threads;
  options.shard = pipeline::parseExperimentShard(o.shard);
  options.environment = o.cache.options();
  options.largest_region_ceiling = o.largest_region_ceiling || o.aim_at_largest_ceiling;
  options.aim_at_largest_ceiling = o.aim_at_largest_ceiling;
  const std::filesystem::path out(o.out);
  std::vector<std::string> written = claimExperimentFolder(out);
  std::cerr << "Experiment on " << case_file.source.string() << " into " << out.string()
            << (options.shard.count > 1 ? " (shard " + o.shard + ")" : std::string())
            << " (finished runs found there are kept) ...\n";
  const std::size_t ran = pipeline::runExperiment(
      case_file, options, out,
      [](std::size_t done, std::size_t total, const std::string& label) {
        std::cerr << "  [" << done << "/" << total << "] " << label << '\n';
      },
      [](const std::string& message) { std::cerr << "note: " << message << '\n'; });
  finishExperimentFolder(out, std::move(written));
  if (options.shard.count > 1) {
    std::cout << "Ran " << ran << " runs of shard " << o.shard
              << ". Combine the shards with: bullseye experiment merge SHARD_DIR... --out DIR\n";
  } else {
    std::cout << "Ran " << ran << " runs. Summary: " << (out / "summary.md").string() << '\n';
  }
}

void runMergeCommand(const MergeCommandOptions& o) {
  const std::filesystem::path out(o.out);
  std::vector<std::filesystem::path> shards;
  std::error_code ec;
  for (const std::string& shard : o.shards) {
    shards.emplace_back(shard);
    if (std::filesystem::equivalent(shards.back(), out, ec))
      throw InputError("--out: " + o.out + " is one of the shards; merge into a new folder");
  }
  // Written whole or not at all: a merge that fails leaves no folder behind.
  pipeline::StagedOutput staged(out, "experiment");
  const std::size_t merged = pipeline::mergeExperiments(shards, staged.dir());
  writeConvergencePlotOrWarn(staged.dir());
  staged.commit();
  std::cout << "Merged " << merged << " runs from " << shards.size()
            << " shards. Summary: " << (out / "summary.md").string() << '\n';
}

}  // namespace

void addExperimentCommand(CLI::App& app) {
  auto o = std::make_shared<ExperimentCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "Reproduce the paper's evaluation: planners x evaluators over targets and runs (resumable)");
  cmd->add_option("case", o->case_file, "Case file (YAML)")->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder (runs already there are kept)");
  cmd->add_option("--targets", o->targets,
                  "Random targets >= 1 mm from obstacles (0: the case's targets)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--runs", o->runs, "Runs per target and variant")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--budget", o->budget_s, "Seconds per run")
      ->check(CLI::Range(0.01, 86400.0))
      ->capture_default_str();
  cmd->add_option("--variants", o->variants,
                  "Comma-separated <planner>-<evaluator>[-<goal sampling>][-<connections>], "
                  "e.g. rrt-funnel-potential or rrt-funnel-uniform-tree (goal sampling uniform "
                  "or potential, connections direct or tree; unset: the case's). The default "
                  "is the paper's search, trees only")
      ->capture_default_str();
  cmd->add_option("--iterations", o->iterations,
                  "Iterations per run instead of --budget: every funnel run, and runs.csv, is "
                  "then the same on every machine (the sampling evaluation keeps its wall-clock "
                  "patience)")
      ->check(CLI::Range(1LL, 1000000000000LL));
  cmd->add_option("--shard", o->shard,
                  "Run only the K-th of N disjoint parts of the (variant, target, run) grid, K/N")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", o->threads, "Runs at once (0 = all cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--largest-region-ceiling", o->largest_region_ceiling,
                "Also record, per target, the most any start region anywhere on the wall can "
                "promise (every wall triangle as a centre; seconds per target)");
  cmd->add_flag("--aim-at-largest-ceiling", o->aim_at_largest_ceiling,
                "Plan each target only from the wall within its largest ceiling's radius of that "
                "ceiling's centre (a probe of what it promises; implies --largest-region-ceiling)");
  o->cache.add(*cmd);
  auto m = std::make_shared<MergeCommandOptions>();
  CLI::App* merge = cmd->add_subcommand(
      "merge", "Combine the shards of one experiment (--shard K/N) into one experiment folder");
  merge->add_option("shards", m->shards, "The shards' output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->add_option("--out", m->out, "Output folder of the merged experiment")->required();
  merge->callback([m] { runMergeCommand(*m); });
  auto chart_dir = std::make_shared<std::string>();
  CLI::App* chart = cmd->add_subcommand(
      "chart", "Draw DIR/convergence.png from DIR/runs.csv (e.g. a cohort's, workflow/)");
  chart->add_option("dir", *chart_dir, "Folder holding runs.csv")
      ->required()
      ->check(CLI::ExistingDirectory);
  chart->callback([chart_dir] {
    // Like experiment and merge: no OpenGL is a warning, the numbers stand without it.
    writeConvergencePlotOrWarn(*chart_dir);
    const std::filesystem::path png = std::filesystem::path(*chart_dir) / "convergence.png";
    std::error_code ec;
    if (std::filesystem::exists(png, ec))
      std::cout << "Wrote " << png.string() << '\n';
  });
  cmd->callback([o, merge, chart] {
    if (merge->parsed() || chart->parsed())
      return;
    if (o->out.empty())
      throw CLI::RequiredError("--out");
    runExperimentCommand(*o);
  });
}

}  // namespace bullseye::cli
