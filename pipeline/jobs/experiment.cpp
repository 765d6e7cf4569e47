#include "jobs/experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "env/wall_potential.hpp"
#include "errors.hpp"
#include "formats/file_names.hpp"
#include "formats/plan_json.hpp"
#include "formats/staged_output.hpp"
#include "geometry/random.hpp"
#include "parallel_for.hpp"
#include "report/render_results.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<ExperimentVariant> parseExperimentVariants(const std::string& list) {
  std::vector<ExperimentVariant> variants;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    std::vector<std::string> parts;
    std::stringstream pieces(name);
    for (std::string part; std::getline(pieces, part, '-');)
      parts.push_back(part);
    // "ao-rrt" is the planner's other spelling; its dash is not a separator.
    if (parts.size() >= 2 && parts[0] == "ao" && parts[1] == "rrt") {
      parts[1] = "aorrt";
      parts.erase(parts.begin());
    }
    if (parts.size() < 2 || parts.size() > 3) {
      throw InputError("--variants: '" + name +
                       "' is not <planner>-<evaluator>[-<goal sampling>] (e.g. rrt-funnel or "
                       "rrt-funnel-potential)");
    }
    ExperimentVariant v;
    v.name = name;
    try {
      v.planner = parsePlannerKind(parts[0]);
      if (parts.size() == 3)
        v.goal_sampling = parseGoalSampling(parts[2]);
    } catch (const std::invalid_argument& e) {
      throw InputError("--variants: " + std::string(e.what()));
    }
    v.evaluator = parseEvaluatorKind(parts[1]);
    variants.push_back(v);
  }
  if (variants.empty())
    throw InputError("--variants: no variant given");
  return variants;
}

namespace {

struct Job {
  std::size_t variant = 0;
  std::size_t target = 0;
  int run = 0;
};

double bestAt(const json& history, double t) {
  double best = 0.0;
  for (const auto& point : history) {
    if (point[0].get<double>() <= t + 1e-12)
      best = point[1].get<double>();
  }
  return best;
}

double mean(const std::vector<double>& v) {
  if (v.empty())
    return 0.0;
  double s = 0.0;
  for (double x : v)
    s += x;
  return s / static_cast<double>(v.size());
}

double sd(const std::vector<double>& v) {
  if (v.size() < 2)
    return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v)
    s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double median(std::vector<double> v) {
  if (v.empty())
    return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fixed(double x, int digits = 2) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

void requireRunnableOptions(const ExperimentOptions& options) {
  if (options.runs < 1)
    throw InputError("--runs must be at least 1");
  if (!(options.budget_s > 0.0))
    throw InputError("--budget must be positive");
}

// The case's own targets, or random ones as in the paper.
CaseFile experimentCase(const CaseFile& case_file, const ExperimentOptions& options) {
  CaseFile c = case_file;
  if (options.random_targets > 0) {
    TargetSpec random;
    random.kind = TargetSpec::Kind::Random;
    random.key = "--targets";
    random.count = options.random_targets;
    random.seed = options.target_seed;
    random.min_clearance_mm = 1.0;  // as in the paper
    random.name_prefix = "random";
    c.targets = {random};
  }
  return c;
}

std::vector<Job> everyJob(const ExperimentOptions& options, std::size_t target_count) {
  std::vector<Job> jobs;
  for (std::size_t v = 0; v < options.variants.size(); ++v) {
    for (std::size_t t = 0; t < target_count; ++t) {
      for (int r = 0; r < options.runs; ++r)
        jobs.push_back({v, t, r});
    }
  }
  return jobs;
}

// Where each run keeps its record: runs/<variant>__<target>__<run>.json, with the
// target names made unique, safe file stems.
struct RunFiles {
  fs::path dir;
  std::vector<std::string> variant_names;
  std::vector<std::string> target_stems;

  fs::path of(const Job& j) const {
    return dir / (variant_names[j.variant] + "__" + target_stems[j.target] + "__" +
                  std::to_string(j.run) + ".json");
  }
};

RunFiles runFilesIn(const fs::path& out, const ExperimentOptions& options,
                    const std::vector<Target>& targets) {
  RunFiles files;
  files.dir = out / "runs";
  for (const ExperimentVariant& variant : options.variants)
    files.variant_names.push_back(variant.name);
  std::vector<std::string> target_names;
  for (const Target& target : targets)
    target_names.push_back(target.name);
  files.target_stems = uniqueFileStems(target_names);
  return files;
}

// A run interrupted while its record was written leaves bullseye's own hidden
// partial file (.NAME.partial-N) in runs/: gone before the runs start again.
void removePartialRecords(const fs::path& runs_dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runs_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".json.partial-") != std::string::npos)
      fs::remove(entry.path(), ec);
  }
}

// A kept record must come from the same budget and variant, or resuming would mix
// runs that are not comparable.
bool finishedEarlier(const fs::path& record_file, const ExperimentOptions& options,
                     const std::string& variant) {
  if (!fs::exists(record_file))
    return false;
  try {
    const json r = readJsonFile(record_file);
    return r.value("budget_s", -1.0) == options.budget_s && r.value("variant", "") == variant;
  } catch (const InputError&) {
    return false;  // a damaged file is redone
  }
}

std::vector<Job> pendingJobs(const std::vector<Job>& jobs, const RunFiles& files,
                             const ExperimentOptions& options) {
  std::vector<Job> pending;
  for (const Job& j : jobs) {
    if (!finishedEarlier(files.of(j), options, options.variants[j.variant].name))
      pending.push_back(j);
  }
  return pending;
}

// The same stream for every variant of a target and run: common random numbers.
std::uint64_t runSeed(std::uint64_t experiment_seed, const Job& j) {
  return Random::derive(Random::derive(experiment_seed, j.target),
                        static_cast<std::uint64_t>(j.run));
}

// The case's planning options (goal bias, step, insertion angle, funnel...), with
// the variant's planner, evaluator and goal sampling.
PlanJobOptions variantOptions(const PlanJobOptions& case_options,
                              const ExperimentVariant& variant) {
  PlanJobOptions o = case_options;
  o.planner = variant.planner;
  o.evaluator = variant.evaluator;
  if (variant.goal_sampling)
    o.planner_options.goal_sampling = *variant.goal_sampling;
  return o;
}

TargetSearchResult searchOnce(const std::shared_ptr<const Environment>& env, const Target& target,
                              const PlanJobOptions& variant_options,
                              const std::shared_ptr<const std::vector<double>>& potential,
                              std::uint64_t seed, double budget_s) {
  PlanJobOptions o = variant_options;
  o.budget_s = budget_s;
  PlannerOptions planner_options = o.planner_options;
  planner_options.seed = seed;
  PlanningProblem problem{
      env, target.ras, o.evaluation.surface.max_insertion_angle_deg, {}, potential};
  auto planner = makePlanner(o.planner, problem, planner_options);
  auto evaluator = makeEvaluator(o, env, target.ras, planner_options);
  return runAnytimeSearch(*planner, *evaluator, Termination::after(budget_s));
}

json bestStartClearanceOrNull(const Environment& env, const TargetSearchResult& result) {
  if (!result.best_plan)
    return json(nullptr);
  return json(env.clearance->clearance(result.best_plan->insertionPose().position));
}

json runRecord(const Job& j, const ExperimentVariant& variant, const Target& target,
               const PlanJobOptions& variant_options, std::uint64_t seed, double budget_s,
               const TargetSearchResult& result, const Environment& env, double ceiling_mm) {
  json history = json::array();
  for (const HistoryPoint& h : result.history)
    history.push_back({h.seconds, h.best_radius_mm});
  return {{"variant", variant.name},
          {"goal_sampling", toString(variant_options.planner_options.goal_sampling)},
          {"target", target.name},
          {"target_ras", toJson(target.ras)},
          {"run", j.run},
          {"seed", seed},
          {"budget_s", budget_s},
          {"status", toString(result.status)},
          {"plans_found", result.plans_found},
          {"skipped_plans", result.statistics.skipped_plans},
          {"iterations", result.statistics.iterations},
          {"first_plan_seconds",
           result.first_plan_seconds < 0.0 ? json(nullptr) : json(result.first_plan_seconds)},
          {"seconds", result.seconds},
          {"best_radius_mm", result.best_radius_mm},
          // Both evaluators are capped by the clearance at the start point (the
          // sampling one by its eligible disc, the funnel by its first disc), so
          // it is kept to explain the numbers.
          {"best_start_clearance_mm", bestStartClearanceOrNull(env, result)},
          // On a bronchus the valid surface cannot reach around it farther than its
          // lumen allows, which caps the funnel's R too.
          {"best_start_lumen_mm", airwayWidthAtStartOrNull(env, result)},
          // What the anatomy offers this target at most (env/wall_potential.hpp).
          {"ceiling_mm", ceiling_mm},
          // What the potential promised at the best start, to measure how far the
          // funnel's R may exceed it (BackwardForest::kPotentialOvershoot).
          {"best_start_potential_mm",
           result.best_plan ? json(pointPotential(env, result.best_plan->insertionPose().position))
                            : json(nullptr)},
          {"history", history}};
}

// Each run writes its record as soon as it ends, so an interrupted experiment
// keeps every run it finished.
void runPendingJobs(const std::vector<Job>& pending, const BuiltEnvironment& built,
                    const PlanJobOptions& case_options, const ExperimentOptions& options,
                    const RunFiles& files, const ExperimentProgress& progress) {
  if (pending.empty())
    return;
  const std::shared_ptr<const Environment> env(&built.environment, [](const Environment*) {});
  std::vector<PlanJobOptions> variant_options;
  bool potential_needed = false;
  for (const ExperimentVariant& variant : options.variants) {
    variant_options.push_back(variantOptions(case_options, variant));
    potential_needed = potential_needed || variant_options.back().planner_options.goal_sampling ==
                                               GoalSampling::Potential;
  }
  // Shared by every run: the wall's potential and each target's ceiling.
  const std::shared_ptr<const std::vector<double>> potential =
      potential_needed ? std::make_shared<const std::vector<double>>(wallPotential(*env)) : nullptr;
  std::vector<double> ceilings(built.targets.size(), 0.0);
  parallelFor(ceilings.size(), options.threads, [&](std::size_t t) {
    ceilings[t] = targetCeiling(*env, built.targets[t].ras).ceiling_mm;
  });
  std::atomic<std::size_t> done{0};
  std::mutex mutex;
  parallelFor(pending.size(), options.threads, [&](std::size_t k) {
    const Job& j = pending[k];
    const ExperimentVariant& variant = options.variants[j.variant];
    const PlanJobOptions& o = variant_options[j.variant];
    const Target& target = built.targets[j.target];
    const std::uint64_t seed = runSeed(options.seed, j);
    const TargetSearchResult result = searchOnce(env, target, o, potential, seed, options.budget_s);
    const json record =
        runRecord(j, variant, target, o, seed, options.budget_s, result, *env, ceilings[j.target]);
    writeFileAtomically(files.of(j), record.dump() + "\n");
    const std::size_t count = ++done;
    if (progress) {
      const std::lock_guard<std::mutex> lock(mutex);
      progress(count, pending.size(),
               variant.name + " " + target.name + " run " + std::to_string(j.run) + ": R " +
                   fixed(result.best_radius_mm) + " mm, " + std::to_string(result.plans_found) +
                   " plans");
    }
  });
}

// One run's best R on the common time grid, as runs.csv rows.
void appendRunCurve(std::ostream& runs_csv, const std::string& variant, int run, const json& record,
                    const ExperimentOptions& options) {
  for (int k = 0; k < options.time_points; ++k) {
    const double time = options.budget_s * k / std::max(1, options.time_points - 1);
    // The last point is the run's result: a score may land just after the
    // budget (an evaluation finishing), and it still belongs to the run.
    const double best = k + 1 == options.time_points ? record["best_radius_mm"].get<double>()
                                                     : bestAt(record["history"], time);
    runs_csv << variant << ',' << record["target"].get<std::string>() << ',' << run << ','
             << fixed(time, 3) << ',' << fixed(best, 4) << '\n';
  }
}

// What summary.csv and summary.md report of one variant, over all its targets and runs.
struct VariantStats {
  std::vector<double> per_target_mean;  // of the best R at the budget over the target's runs
  std::vector<double> per_target_sd;
  std::vector<double> first_plans;
  std::vector<double> rates;
  std::vector<double> start_clearances;
  std::vector<double> start_lumens;
  int successes = 0;
  int total = 0;
  int reaching_tolerance = 0;        // runs whose best R at the budget reaches the tolerance
  std::vector<double> over_ceiling;  // best R / the target's ceiling, per run with a ceiling

  double successRate() const { return total > 0 ? static_cast<double>(successes) / total : 0.0; }
  double toleranceShare() const {
    return total > 0 ? static_cast<double>(reaching_tolerance) / total : 0.0;
  }
};

void addRunStats(VariantStats& stats, const json& record) {
  ++stats.total;
  if (record["plans_found"].get<long>() > 0)
    ++stats.successes;
  if (!record["first_plan_seconds"].is_null())
    stats.first_plans.push_back(record["first_plan_seconds"].get<double>());
  stats.rates.push_back(record["plans_found"].get<double>() /
                        std::max(1e-9, record["seconds"].get<double>()));
  const json clearance = record.value("best_start_clearance_mm", json(nullptr));
  if (clearance.is_number())
    stats.start_clearances.push_back(clearance.get<double>());
  const double ceiling = record.value("ceiling_mm", 0.0);
  if (ceiling > 0.0)
    stats.over_ceiling.push_back(record["best_radius_mm"].get<double>() / ceiling);
  const json lumen = record.value("best_start_lumen_mm", json(nullptr));
  if (lumen.is_number())
    stats.start_lumens.push_back(lumen.get<double>());
}

// Reads every record of variant `v` (new and resumed), adding its curves to runs.csv.
VariantStats summarizeVariant(std::size_t v, std::size_t target_count,
                              const ExperimentOptions& options, double tolerance_mm,
                              const RunFiles& files, std::ostream& runs_csv) {
  VariantStats stats;
  for (std::size_t t = 0; t < target_count; ++t) {
    std::vector<double> finals;
    for (int r = 0; r < options.runs; ++r) {
      const json record = readJsonFile(files.of({v, t, r}));
      appendRunCurve(runs_csv, options.variants[v].name, r, record, options);
      finals.push_back(record["best_radius_mm"].get<double>());
      if (record["plans_found"].get<long>() > 0 && finals.back() >= tolerance_mm)
        ++stats.reaching_tolerance;
      addRunStats(stats, record);
    }
    stats.per_target_mean.push_back(mean(finals));
    stats.per_target_sd.push_back(sd(finals));
  }
  return stats;
}

constexpr const char* kSummaryCsvHeader =
    "variant,targets,runs,mean_best_r_mm,sd_best_r_mm,mean_run_sd_mm,success_rate,"
    "median_first_plan_s,plans_per_second,mean_start_clearance_mm,median_start_lumen_mm,"
    "share_reaching_tolerance,mean_r_over_ceiling\n";

void appendSummaryCsvRow(std::ostream& csv, const std::string& name, std::size_t target_count,
                         int runs, const VariantStats& s) {
  csv << name << ',' << target_count << ',' << runs << ',' << fixed(mean(s.per_target_mean), 4)
      << ',' << fixed(sd(s.per_target_mean), 4) << ',' << fixed(mean(s.per_target_sd), 4) << ','
      << fixed(s.successRate(), 3) << ',' << fixed(median(s.first_plans), 4) << ','
      << fixed(mean(s.rates), 2) << ',' << fixed(mean(s.start_clearances), 4) << ','
      << fixed(median(s.start_lumens), 4) << ',' << fixed(s.toleranceShare(), 3) << ','
      << fixed(mean(s.over_ceiling), 4) << '\n';
}

std::string summaryTableHeader(double budget_s, double tolerance_mm) {
  std::ostringstream table;
  table << "| variant | targets x runs | mean best R at " << fixed(budget_s, 0)
        << " s (mm) | sd over targets (mm) | mean sd over runs (mm) | success | median first plan "
           "(s) | plans/s | clearance at the best start (mm) | airway width there (median, mm) | "
           "R >= "
        << fixed(tolerance_mm, 1) << " mm | mean R / ceiling |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  return table.str();
}

void appendSummaryTableRow(std::ostream& table, const std::string& name, std::size_t target_count,
                           int runs, const VariantStats& s) {
  table << "| " << name << " | " << target_count << " x " << runs << " | "
        << fixed(mean(s.per_target_mean)) << " | " << fixed(sd(s.per_target_mean)) << " | "
        << fixed(mean(s.per_target_sd)) << " | " << fixed(100.0 * s.successRate(), 0) << "% | "
        << fixed(median(s.first_plans), 3) << " | " << fixed(mean(s.rates), 1) << " | "
        << fixed(mean(s.start_clearances)) << " | " << fixed(median(s.start_lumens)) << " | "
        << fixed(100.0 * s.toleranceShare(), 0) << "% | " << fixed(mean(s.over_ceiling)) << " |\n";
}

// " rrt 3.20x; aorrt n/a (sampling R = 0);" for the planners run with both evaluators.
std::string funnelSamplingRatios(const std::map<std::string, double>& mean_by_variant) {
  std::ostringstream ratios;
  for (const char* planner : {"rrt", "aorrt"}) {
    const auto funnel = mean_by_variant.find(std::string(planner) + "-funnel");
    const auto sampling = mean_by_variant.find(std::string(planner) + "-sampling");
    if (funnel != mean_by_variant.end() && sampling != mean_by_variant.end()) {
      ratios << ' ' << planner << ' '
             << (sampling->second > 0.0 ? fixed(funnel->second / sampling->second) + "x"
                                        : std::string("n/a (sampling R = 0)"))
             << ';';
    }
  }
  return ratios.str();
}

// " rrt-funnel 1.12x;" for each variant run with potential goal sampling beside
// the same variant without (uniform, or the case's default).
std::string potentialUniformRatios(const std::map<std::string, double>& mean_by_variant) {
  std::ostringstream ratios;
  constexpr const char* kSuffix = "-potential";
  for (const auto& [name, mean_r] : mean_by_variant) {
    const std::size_t at = name.size() >= std::strlen(kSuffix) ? name.size() - std::strlen(kSuffix)
                                                               : std::string::npos;
    if (at == std::string::npos || name.compare(at, std::string::npos, kSuffix) != 0)
      continue;
    const std::string base = name.substr(0, at);
    for (const std::string& other : {base + "-uniform", base}) {
      const auto found = mean_by_variant.find(other);
      if (found != mean_by_variant.end()) {
        ratios << ' ' << base << ' '
               << (found->second > 0.0 ? fixed(mean_r / found->second) + "x"
                                       : std::string("n/a (uniform R = 0)"))
               << ';';
        break;
      }
    }
  }
  return ratios.str();
}

std::string summaryMarkdown(const std::string& case_id, std::size_t target_count,
                            const ExperimentOptions& options, const std::string& table,
                            const std::map<std::string, double>& mean_by_variant) {
  std::ostringstream md;
  md << "# Experiment: " << case_id << "\n\nResearch use only. " << target_count << " targets"
     << (options.random_targets > 0
             ? " (random, >= 1 mm from obstacles, seed " + std::to_string(options.target_seed) + ")"
             : " (the case's)")
     << ", " << options.runs << " runs of " << fixed(options.budget_s, 1) << " s per variant, seed "
     << options.seed << ".\n\n"
     << table
     << "\nFunnel / sampling ratio of the mean best R:" << funnelSamplingRatios(mean_by_variant)
     << "\n\nPotential / uniform goal sampling, ratio of the mean best R:"
     << potentialUniformRatios(mean_by_variant)
     << "\n\nThe paper (Fig. 7, 50 targets, 10 runs of 90 s, 20 threads): rrt-funnel 7.4 mm, "
        "aorrt-funnel 4.6 mm, "
        "rrt-sampling 2.3 mm, aorrt-sampling 0.6 mm.\n";
  return md.str();
}

struct ExperimentSummaries {
  std::string runs_csv;
  std::string summary_csv;
  std::string summary_md;
};

ExperimentSummaries summarizeRuns(const std::string& case_id, std::size_t target_count,
                                  const ExperimentOptions& options, double tolerance_mm,
                                  const RunFiles& files) {
  std::ostringstream runs_csv;
  runs_csv << "variant,target,run,time_s,best_r_mm\n";
  std::ostringstream summary_csv;
  summary_csv << kSummaryCsvHeader;
  std::ostringstream table;
  table << summaryTableHeader(options.budget_s, tolerance_mm);
  std::map<std::string, double> mean_by_variant;
  for (std::size_t v = 0; v < options.variants.size(); ++v) {
    const std::string& name = options.variants[v].name;
    const VariantStats stats =
        summarizeVariant(v, target_count, options, tolerance_mm, files, runs_csv);
    mean_by_variant[name] = mean(stats.per_target_mean);
    appendSummaryCsvRow(summary_csv, name, target_count, options.runs, stats);
    appendSummaryTableRow(table, name, target_count, options.runs, stats);
  }
  return {runs_csv.str(), summary_csv.str(),
          summaryMarkdown(case_id, target_count, options, table.str(), mean_by_variant)};
}

void writeSummaries(const fs::path& out, const ExperimentSummaries& summaries) {
  writeFileAtomically(out / "runs.csv", summaries.runs_csv);
  writeFileAtomically(out / "summary.csv", summaries.summary_csv);
  writeFileAtomically(out / "summary.md", summaries.summary_md);
}

}  // namespace

std::size_t runExperiment(const CaseFile& case_file, const ExperimentOptions& options,
                          const fs::path& out, const ExperimentProgress& progress) {
  requireRunnableOptions(options);
  const CaseFile c = experimentCase(case_file, options);
  const BuiltEnvironment built = buildEnvironment(c, options.environment);
  fs::create_directories(out / "runs");
  const RunFiles files = runFilesIn(out, options, built.targets);
  removePartialRecords(files.dir);
  const std::vector<Job> pending =
      pendingJobs(everyJob(options, built.targets.size()), files, options);
  // The planning settings come from the case as given: only its targets are replaced.
  runPendingJobs(pending, built, planJobOptionsFromCase(case_file), options, files, progress);
  writeSummaries(out, summarizeRuns(c.case_id, built.targets.size(), options,
                                    c.report.placement_tolerance_mm, files));
  return pending.size();
}

std::vector<VariantCurve> readExperimentCurves(const fs::path& out) {
  std::ifstream in(out / "runs.csv");
  if (!in)
    throw InputError((out / "runs.csv").string() + ": cannot open");
  std::string line;
  std::getline(in, line);
  // variant -> time -> values
  std::map<std::string, std::map<double, std::vector<double>>> data;
  std::vector<std::string> order;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string variant, target, run, time, r;
    std::getline(row, variant, ',');
    std::getline(row, target, ',');
    std::getline(row, run, ',');
    std::getline(row, time, ',');
    std::getline(row, r, ',');
    if (data.count(variant) == 0)
      order.push_back(variant);
    data[variant][std::stod(time)].push_back(std::stod(r));
  }
  std::vector<VariantCurve> curves;
  for (const std::string& variant : order) {
    VariantCurve c;
    c.variant = variant;
    for (const auto& [time, values] : data[variant]) {
      c.seconds.push_back(time);
      c.mean_r_mm.push_back(mean(values));
      c.sd_r_mm.push_back(sd(values));
    }
    curves.push_back(std::move(c));
  }
  return curves;
}

}  // namespace bullseye::pipeline
