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
#include "ingest/environment_cache.hpp"
#include "parallel_for.hpp"
#include "sha256.hpp"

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
    const auto malformed = [&] {
      return InputError("--variants: '" + name +
                        "' is not <planner>-<evaluator>[-<goal sampling>][-<connections>] (e.g. "
                        "rrt-funnel, rrt-funnel-potential or rrt-funnel-uniform-tree)");
    };
    if (parts.size() < 2 || parts.size() > 4)
      throw malformed();
    ExperimentVariant v;
    v.name = name;
    try {
      v.planner = parsePlannerKind(parts[0]);
      for (std::size_t k = 2; k < parts.size(); ++k) {
        // Connections: "direct" adds the straight plans from the target, "tree" is the
        // paper's (only the trees connect to the wall).
        if ((parts[k] == "direct" || parts[k] == "tree") && !v.direct_connections)
          v.direct_connections = parts[k] == "direct";
        else if (k == 2 && (parts[k] == "uniform" || parts[k] == "potential"))
          v.goal_sampling = parseGoalSampling(parts[k]);
        else if (k == 2)
          throw InputError("--variants: '" + name + "': '" + parts[k] +
                           "' is neither a goal sampling (uniform or potential) nor "
                           "connections (direct or tree)");
        else
          throw malformed();
      }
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

ExperimentShard parseExperimentShard(const std::string& text) {
  const auto bad = [&]() -> ExperimentShard {
    throw InputError("--shard: '" + text + "' is not K/N with 1 <= K <= N <= 10000 (e.g. 2/4)");
  };
  const auto slash = text.find('/');
  const std::string k = text.substr(0, slash);
  const std::string n = slash == std::string::npos ? "" : text.substr(slash + 1);
  const auto digits = [](const std::string& d) {
    return !d.empty() && d.size() <= 5 && d.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(k) || !digits(n))
    return bad();
  ExperimentShard shard{std::stoi(k), std::stoi(n)};
  if (shard.index < 1 || shard.index > shard.count || shard.count > 10000)
    return bad();
  return shard;
}

namespace {

struct Job {
  std::size_t variant = 0;
  std::size_t target = 0;
  int run = 0;
};

// History points are [seconds, best R, iteration]; the best R at time `t`, or at
// iteration `t` when `by_iteration`.
double bestAt(const json& history, double t, bool by_iteration) {
  double best = 0.0;
  for (const auto& point : history) {
    const double at = by_iteration ? point[2].get<double>() : point[0].get<double>();
    if (at <= t + 1e-12)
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
  if (options.max_iterations < 0)
    throw InputError("--iterations must be at least 1");
  if (options.shard.index < 1 || options.shard.index > options.shard.count)
    throw InputError("--shard: " + std::to_string(options.shard.index) + "/" +
                     std::to_string(options.shard.count) + " is not K/N with 1 <= K <= N");
}

bool byIteration(const ExperimentOptions& options) {
  return options.max_iterations > 0;
}

// "10 s" or "5000 iterations": what each run was given.
std::string runBudget(const ExperimentOptions& options, int digits) {
  return byIteration(options) ? std::to_string(options.max_iterations) + " iterations"
                              : fixed(options.budget_s, digits) + " s";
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

// Interleaved, so every shard gets a like share of each variant's (slow or fast) runs.
int shardOf(std::size_t job, int shard_count) {
  return static_cast<int>(job % static_cast<std::size_t>(shard_count)) + 1;
}

std::vector<Job> shardJobs(const std::vector<Job>& jobs, const ExperimentShard& shard) {
  std::vector<Job> mine;
  for (std::size_t j = 0; j < jobs.size(); ++j)
    if (shardOf(j, shard.count) == shard.index)
      mine.push_back(jobs[j]);
  return mine;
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

RunFiles runFiles(const fs::path& out, std::vector<std::string> variant_names,
                  const std::vector<std::string>& target_names) {
  return {out / "runs", std::move(variant_names), uniqueFileStems(target_names)};
}

RunFiles runFilesIn(const fs::path& out, const ExperimentOptions& options,
                    const std::vector<Target>& targets) {
  std::vector<std::string> variant_names;
  for (const ExperimentVariant& variant : options.variants)
    variant_names.push_back(variant.name);
  std::vector<std::string> target_names;
  for (const Target& target : targets)
    target_names.push_back(target.name);
  return runFiles(out, std::move(variant_names), target_names);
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

// What one run's record must be to stand for job j of this experiment.
struct ExpectedRecord {
  std::string variant;
  std::string target;
  json target_ras;
  std::uint64_t seed = 0;
  std::string setup_key;
};

// Why the record in `file` cannot stand for its run, "" when it can: missing,
// damaged (every field the summaries read is checked, so a bad record is named
// here and never fails later), or made by another setup, seed or target.
std::string recordProblem(const fs::path& file, const ExpectedRecord& expected) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return "missing";
  json r;
  try {
    r = readJsonFile(file);
  } catch (const InputError& e) {
    return std::string("damaged (") + e.what() + ")";
  }
  if (!r.is_object())
    return "damaged (not a JSON object)";
  const auto damaged = [](const std::string& key, const char* what) {
    return "damaged (" + key + ": " + what + ")";
  };
  if (!r.contains("setup_key"))
    return "made by an earlier bullseye (no setup key)";
  for (const char* key : {"variant", "target", "setup_key"})
    if (!r.contains(key) || !r[key].is_string())
      return damaged(key, "missing or not a string");
  for (const char* key : {"best_radius_mm", "seconds", "budget_s"})
    if (!r.contains(key) || !r[key].is_number())
      return damaged(key, "missing or not a number");
  for (const char* key : {"plans_found", "max_iterations"})
    if (!r.contains(key) || !r[key].is_number_integer())
      return damaged(key, "missing or not an integer");
  if (!r.contains("seed") || !r["seed"].is_number_unsigned())
    return damaged("seed", "missing or not an unsigned integer");
  if (!r.contains("first_plan_seconds") ||
      !(r["first_plan_seconds"].is_number() || r["first_plan_seconds"].is_null()))
    return damaged("first_plan_seconds", "missing or neither a number nor null");
  if (r.contains("ceiling_mm") && !r["ceiling_mm"].is_number())
    return damaged("ceiling_mm", "not a number");
  if (r.contains("best_plan_straight") && !r["best_plan_straight"].is_boolean())
    return damaged("best_plan_straight", "not true or false");
  if (r.contains("heading_radius_mm")) {
    const json& heading = r["heading_radius_mm"];
    bool pairs = heading.is_array();
    for (const json& pair : pairs ? heading : json::array())
      pairs = pairs && pair.is_array() && pair.size() == 2 && pair[0].is_number() &&
              pair[1].is_number();
    if (!pairs)
      return damaged("heading_radius_mm", "not a list of [degrees, mm] pairs");
  }
  if (!r.contains("history") || !r["history"].is_array())
    return damaged("history", "missing or not an array");
  for (const json& point : r["history"]) {
    if (!point.is_array() || point.size() != 3 ||
        !std::all_of(point.begin(), point.end(), [](const json& x) { return x.is_number(); }))
      return damaged("history", "a point is not [seconds, R, iteration]");
  }
  if (r["setup_key"] != expected.setup_key)
    return "made with another setup (anatomy, bullseye build, needle, margin, planning "
           "options, budget or iterations)";
  if (r["variant"] != expected.variant || r["target"] != expected.target ||
      r.value("target_ras", json(nullptr)) != expected.target_ras ||
      r["seed"].get<std::uint64_t>() != expected.seed)
    return "of another variant, target, target position or seed";
  return "";
}

// The same stream for every variant of a target and run: common random numbers.
std::uint64_t runSeed(std::uint64_t experiment_seed, const Job& j) {
  return Random::derive(Random::derive(experiment_seed, j.target),
                        static_cast<std::uint64_t>(j.run));
}

// Job j's expected record, from the names and positions of the experiment's targets.
ExpectedRecord expectedRecord(const Job& j, const ExperimentOptions& options,
                              const std::vector<std::string>& target_names,
                              const std::vector<json>& target_ras, const std::string& setup_key) {
  return {options.variants[j.variant].name, target_names[j.target], target_ras[j.target],
          runSeed(options.seed, j), setup_key};
}

struct PendingJobs {
  std::vector<Job> jobs;
  std::size_t of_another_setup = 0;  // records there that were made otherwise
};

PendingJobs pendingJobs(const std::vector<Job>& jobs, const RunFiles& files,
                        const ExperimentOptions& options, const std::vector<Target>& targets,
                        const std::string& setup_key) {
  std::vector<std::string> names;
  std::vector<json> positions;
  for (const Target& target : targets) {
    names.push_back(target.name);
    positions.push_back(toJson(target.ras));
  }
  PendingJobs pending;
  for (const Job& j : jobs) {
    const std::string problem =
        recordProblem(files.of(j), expectedRecord(j, options, names, positions, setup_key));
    if (problem.empty())
      continue;
    pending.jobs.push_back(j);
    if (problem.rfind("made ", 0) == 0 || problem.rfind("of another", 0) == 0)
      ++pending.of_another_setup;
  }
  return pending;
}

// What a run's result depends on besides its variant, target and seed: the anatomy
// (every input byte and bullseye's build, as the environment cache keys it), the
// needle, the safety margin, the case's planning options and the run's budget.
// Records and manifests carry its digest, so that a resume or a merge never mixes
// runs that are not comparable.
json experimentSetup(const CaseFile& case_file, const std::string& anatomy_key,
                     const ExperimentOptions& options) {
  json planning = planOptionsJson(planJobOptionsFromCase(case_file));
  for (const char* per_run : {"budget_s", "iterations", "seed", "threads"})
    planning.erase(per_run);  // the experiment's own, or irrelevant to the result
  return {{"anatomy_key", anatomy_key},
          {"needle",
           {{"r_min_mm", case_file.needle.min_radius_mm},
            {"max_length_mm", case_file.needle.max_length_mm},
            {"diameter_mm", case_file.needle.diameter_mm}}},
          {"safety_margin_mm", case_file.obstacles.safety_margin_mm},
          {"planning", planning},
          {"budget_s", options.budget_s},
          {"max_iterations", options.max_iterations}};
}

std::string setupKey(const json& setup) {
  Sha256 hash;
  hash.update(setup.dump());
  return hash.hexDigest();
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
  if (variant.direct_connections)
    o.planner_options.direct_connections = *variant.direct_connections;
  return o;
}

TargetSearchResult searchOnce(const std::shared_ptr<const Environment>& env, const Target& target,
                              const PlanJobOptions& variant_options,
                              const std::shared_ptr<const std::vector<double>>& potential,
                              std::uint64_t seed, const ExperimentOptions& options) {
  PlanJobOptions o = variant_options;
  o.budget_s = options.budget_s;
  PlannerOptions planner_options = o.planner_options;
  planner_options.seed = seed;
  PlanningProblem problem{
      env, target.ras, o.evaluation.surface.nominalHeadingLimitDeg(), {}, potential};
  auto planner = makePlanner(o.planner, problem, planner_options);
  auto evaluator = makeEvaluator(o, env, target.ras, planner_options);
  return runAnytimeSearch(*planner, *evaluator,
                          byIteration(options) ? Termination::iterations(options.max_iterations)
                                               : Termination::after(options.budget_s));
}

bool isOneStraightSection(const Plan& plan) {
  return plan.sections().size() == 1 && plan.sections().front().isStraight();
}

json bestStartClearanceOrNull(const Environment& env, const TargetSearchResult& result) {
  if (!result.best_plan)
    return json(nullptr);
  return json(env.clearance->clearance(result.best_plan->insertionPose().position));
}

json runRecord(const Job& j, const ExperimentVariant& variant, const Target& target,
               const PlanJobOptions& variant_options, std::uint64_t seed,
               const ExperimentOptions& options, const std::string& setup_key,
               const TargetSearchResult& result, const Environment& env, double ceiling_mm) {
  json history = json::array();
  for (const HistoryPoint& h : result.history)
    history.push_back({h.seconds, h.best_radius_mm, h.iteration});
  // R(alpha) of the plan kept, for the rings' heading errors (funnel evaluator).
  json heading = json::array();
  if (result.best_evaluation) {
    for (const HeadingRobustness& h : result.best_evaluation->heading)
      heading.push_back({h.heading_error_deg, h.radius.radius_mm});
  }
  return {{"variant", variant.name},
          {"goal_sampling", toString(variant_options.planner_options.goal_sampling)},
          {"direct_connections", variant_options.planner_options.direct_connections},
          {"target", target.name},
          {"target_ras", toJson(target.ras)},
          {"run", j.run},
          {"seed", seed},
          {"setup_key", setup_key},
          {"budget_s", options.budget_s},
          {"max_iterations", options.max_iterations},
          {"status", toString(result.status)},
          {"plans_found", result.plans_found},
          {"skipped_plans", result.statistics.skipped_plans},
          {"direct_plans", result.statistics.direct_plans},
          // A direct connection: one straight section from the wall to the target.
          {"best_plan_straight", result.best_plan && isOneStraightSection(*result.best_plan)},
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
          {"heading_radius_mm", heading},
          {"history", history}};
}

// Each run writes its record as soon as it ends, so an interrupted experiment
// keeps every run it finished.
void runPendingJobs(const std::vector<Job>& pending, const BuiltEnvironment& built,
                    const PlanJobOptions& case_options, const ExperimentOptions& options,
                    const std::string& setup_key, const RunFiles& files,
                    const ExperimentProgress& progress) {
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
      potential_needed
          ? std::make_shared<const std::vector<double>>(wallPotential(*env, options.threads))
          : nullptr;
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
    TargetSearchResult result = searchOnce(env, target, o, potential, seed, options);
    if (result.best_evaluation)
      addHeadingRobustness(*result.best_evaluation, *env, o.evaluation.heading_errors_deg,
                           o.evaluation);
    const json record = runRecord(j, variant, target, o, seed, options, setup_key, result, *env,
                                  ceilings[j.target]);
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
  const bool by_iteration = byIteration(options);
  for (int k = 0; k < options.time_points; ++k) {
    const int last = std::max(1, options.time_points - 1);
    const double time = options.budget_s * k / last;
    const long iteration = options.max_iterations * k / last;
    // The last point is the run's result: a score may land just after the
    // budget (an evaluation finishing), and it still belongs to the run.
    const double best =
        k + 1 == options.time_points
            ? record["best_radius_mm"].get<double>()
            : bestAt(record["history"], by_iteration ? static_cast<double>(iteration) : time,
                     by_iteration);
    runs_csv << variant << ',' << record["target"].get<std::string>() << ',' << run << ','
             << (by_iteration ? std::to_string(iteration) : fixed(time, 3)) << ',' << fixed(best, 4)
             << '\n';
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
  int straight_best = 0;             // runs whose best plan is one straight section
  // Per heading error (degrees), the sum of R(alpha) over the runs; a run without a
  // plan adds 0, so the mean is over every run, as the best R's.
  std::map<double, double> heading_sums;

  // "2.0=1.2345 5.0=0.5678" (heading error = mean R(alpha), mm), empty without any.
  std::string headingMeans(int digits, const std::string& unit,
                           const std::string& separator) const {
    std::string text;
    for (const auto& [degrees, sum] : heading_sums)
      text += (text.empty() ? "" : separator) + fixed(degrees, 1) + unit +
              fixed(sum / std::max(1, total), digits);
    return text;
  }

  double successRate() const { return total > 0 ? static_cast<double>(successes) / total : 0.0; }
  double toleranceShare() const {
    return total > 0 ? static_cast<double>(reaching_tolerance) / total : 0.0;
  }
  double straightShare() const {
    return total > 0 ? static_cast<double>(straight_best) / total : 0.0;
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
  if (record.value("best_plan_straight", false))
    ++stats.straight_best;
  for (const json& pair : record.value("heading_radius_mm", json::array()))
    stats.heading_sums[pair[0].get<double>()] += pair[1].get<double>();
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
    "share_reaching_tolerance,mean_r_over_ceiling,share_best_plan_straight,"
    "mean_r_by_heading_error_mm\n";

void appendSummaryCsvRow(std::ostream& csv, const std::string& name, std::size_t target_count,
                         int runs, const VariantStats& s) {
  csv << name << ',' << target_count << ',' << runs << ',' << fixed(mean(s.per_target_mean), 4)
      << ',' << fixed(sd(s.per_target_mean), 4) << ',' << fixed(mean(s.per_target_sd), 4) << ','
      << fixed(s.successRate(), 3) << ',' << fixed(median(s.first_plans), 4) << ','
      << fixed(mean(s.rates), 2) << ',' << fixed(mean(s.start_clearances), 4) << ','
      << fixed(median(s.start_lumens), 4) << ',' << fixed(s.toleranceShare(), 3) << ','
      << fixed(mean(s.over_ceiling), 4) << ',' << fixed(s.straightShare(), 3) << ','
      << (s.heading_sums.empty() ? std::string("n/a") : s.headingMeans(4, "=", " ")) << '\n';
}

std::string summaryTableHeader(const ExperimentOptions& options, double tolerance_mm) {
  std::ostringstream table;
  table << "| variant | targets x runs | mean best R at " << runBudget(options, 0)
        << " (mm) | sd over targets (mm) | mean sd over runs (mm) | success | median first plan "
           "(s) | plans/s | clearance at the best start (mm) | airway width there (median, mm) | "
           "R >= "
        << fixed(tolerance_mm, 1)
        << " mm | mean R / ceiling | best plan straight | mean R at heading errors (mm) |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  return table.str();
}

void appendSummaryTableRow(std::ostream& table, const std::string& name, std::size_t target_count,
                           int runs, const VariantStats& s) {
  table << "| " << name << " | " << target_count << " x " << runs << " | "
        << fixed(mean(s.per_target_mean)) << " | " << fixed(sd(s.per_target_mean)) << " | "
        << fixed(mean(s.per_target_sd)) << " | " << fixed(100.0 * s.successRate(), 0) << "% | "
        << fixed(median(s.first_plans), 3) << " | " << fixed(mean(s.rates), 1) << " | "
        << fixed(mean(s.start_clearances)) << " | " << fixed(median(s.start_lumens)) << " | "
        << fixed(100.0 * s.toleranceShare(), 0) << "% | " << fixed(mean(s.over_ceiling)) << " | "
        << fixed(100.0 * s.straightShare(), 0) << "% | "
        << (s.heading_sums.empty() ? std::string("—") : s.headingMeans(2, " deg: ", ", "))
        << " |\n";
}

// " A / B 1.23x;", or n/a when B's mean R is 0.
std::string ratioTerm(const std::string& a, const std::string& b,
                      const std::map<std::string, double>& mean_by_variant) {
  const double below = mean_by_variant.at(b);
  return " " + a + " / " + b + " " +
         (below > 0.0 ? fixed(mean_by_variant.at(a) / below) + "x"
                      : std::string("n/a (" + b + " R = 0)")) +
         ";";
}

// Each funnel variant against the sampling variant of the same planner, goal
// sampling and connections.
std::string funnelSamplingRatios(const std::vector<ExperimentVariant>& variants,
                                 const std::map<std::string, double>& mean_by_variant) {
  std::string ratios;
  for (const ExperimentVariant& f : variants) {
    if (f.evaluator != EvaluatorKind::Funnel)
      continue;
    for (const ExperimentVariant& s : variants) {
      if (s.evaluator == EvaluatorKind::Sampling && s.planner == f.planner &&
          s.goal_sampling == f.goal_sampling && s.direct_connections == f.direct_connections) {
        ratios += ratioTerm(f.name, s.name, mean_by_variant);
        break;
      }
    }
  }
  return ratios;
}

// Each variant with potential goal sampling against the same variant with uniform
// sampling, or else with none named (the case's default).
std::string potentialUniformRatios(const std::vector<ExperimentVariant>& variants,
                                   const std::map<std::string, double>& mean_by_variant) {
  std::string ratios;
  for (const ExperimentVariant& p : variants) {
    if (p.goal_sampling != GoalSampling::Potential)
      continue;
    const ExperimentVariant* base = nullptr;
    for (const ExperimentVariant& u : variants) {
      if (u.planner != p.planner || u.evaluator != p.evaluator ||
          u.direct_connections != p.direct_connections || u.goal_sampling == p.goal_sampling)
        continue;
      if (u.goal_sampling == GoalSampling::Uniform || (!base && !u.goal_sampling))
        base = &u;
    }
    if (base)
      ratios += ratioTerm(p.name, base->name, mean_by_variant);
  }
  return ratios;
}

// Each variant against the paper's search with its planner and evaluator: a variant
// that names uniform goal sampling and tree connections (e.g. rrt-funnel-uniform-tree).
std::string paperSearchRatios(const std::vector<ExperimentVariant>& variants,
                              const std::map<std::string, double>& mean_by_variant) {
  std::string ratios;
  for (const ExperimentVariant& v : variants) {
    for (const ExperimentVariant& paper : variants) {
      if (&paper != &v && paper.planner == v.planner && paper.evaluator == v.evaluator &&
          paper.goal_sampling == GoalSampling::Uniform && paper.direct_connections == false) {
        ratios += ratioTerm(v.name, paper.name, mean_by_variant);
        break;
      }
    }
  }
  return ratios;
}

std::string summaryMarkdown(const std::string& case_id, std::size_t target_count,
                            const ExperimentOptions& options, const std::string& table,
                            const std::map<std::string, double>& mean_by_variant) {
  std::ostringstream md;
  md << "# Experiment: " << case_id << "\n\nResearch use only. " << target_count << " targets"
     << (options.random_targets > 0
             ? " (random, >= 1 mm from obstacles, seed " + std::to_string(options.target_seed) + ")"
             : " (the case's)")
     << ", " << options.runs << " runs of " << runBudget(options, 1) << " per variant, seed "
     << options.seed << ".\n\n"
     << table;
  // Each ratio where both of its variants ran.
  if (const std::string ratios = funnelSamplingRatios(options.variants, mean_by_variant);
      !ratios.empty())
    md << "\nFunnel / sampling ratio of the mean best R:" << ratios << '\n';
  if (const std::string ratios = potentialUniformRatios(options.variants, mean_by_variant);
      !ratios.empty())
    md << "\nPotential / uniform goal sampling, ratio of the mean best R:" << ratios << '\n';
  if (const std::string ratios = paperSearchRatios(options.variants, mean_by_variant);
      !ratios.empty())
    md << "\nAgainst the paper's search (uniform goal sampling, tree connections only), ratio of "
          "the mean best R:"
       << ratios << '\n';
  md << "\nThe paper (Fig. 7, 50 targets, 10 runs of 90 s, 20 threads): rrt-funnel 7.4 mm, "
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
  runs_csv << "variant,target,run," << (byIteration(options) ? "iteration" : "time_s")
           << ",best_r_mm\n";
  std::ostringstream summary_csv;
  summary_csv << kSummaryCsvHeader;
  std::ostringstream table;
  table << summaryTableHeader(options, tolerance_mm);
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

// 2: the setup and its key (records of version 1 carry no setup key).
constexpr int kManifestVersion = 2;

// What an experiment folder holds runs of: enough to summarise them without the
// case (merge), and to tell whether two shards belong to one experiment.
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

constexpr const char* kManifestName = "experiment.json";

void writeExperimentManifest(const fs::path& out, const json& manifest) {
  writeFileAtomically(out / kManifestName, manifest.dump(2) + "\n");
}

// A shard's experiment.json, checked for every key merge reads.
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

std::size_t runExperiment(const CaseFile& case_file, const ExperimentOptions& options,
                          const fs::path& out, const ExperimentProgress& progress,
                          const ExperimentNote& note) {
  requireRunnableOptions(options);
  const CaseFile c = experimentCase(case_file, options);
  const BuiltEnvironment built = buildEnvironment(c, options.environment);
  const json setup = experimentSetup(
      case_file,
      built.anatomy_key.empty() ? anatomyCacheKey(c, options.environment) : built.anatomy_key,
      options);
  const std::string setup_key = setupKey(setup);
  fs::create_directories(out / "runs");
  const RunFiles files = runFilesIn(out, options, built.targets);
  removePartialRecords(files.dir);
  writeExperimentManifest(out, experimentManifest(c.case_id, built.targets,
                                                  c.report.placement_tolerance_mm, options, setup));
  const PendingJobs pending =
      pendingJobs(shardJobs(everyJob(options, built.targets.size()), options.shard), files, options,
                  built.targets, setup_key);
  if (pending.of_another_setup > 0 && note) {
    note(std::to_string(pending.of_another_setup) + " runs in " + files.dir.string() +
         " were made with another setup, seed or target, or by an earlier bullseye, and are "
         "run again");
  }
  // The planning settings come from the case as given: only its targets are replaced.
  runPendingJobs(pending.jobs, built, planJobOptionsFromCase(case_file), options, setup_key, files,
                 progress);
  if (options.shard.count == 1) {
    writeSummaries(out, summarizeRuns(c.case_id, built.targets.size(), options,
                                      c.report.placement_tolerance_mm, files));
  }
  return pending.jobs.size();
}

bool experimentGridIsIterations(const fs::path& out) {
  std::ifstream in(out / "runs.csv");
  std::string header;
  if (!in || !std::getline(in, header))
    throw InputError((out / "runs.csv").string() + ": cannot open");
  return header == "variant,target,run,iteration,best_r_mm";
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
  for (long number = 2; std::getline(in, line); ++number) {
    std::stringstream row(line);
    std::string variant, target, run, time, r;
    std::getline(row, variant, ',');
    std::getline(row, target, ',');
    std::getline(row, run, ',');
    std::getline(row, time, ',');
    std::getline(row, r, ',');
    double at = 0.0;
    double value = 0.0;
    try {
      at = std::stod(time);
      value = std::stod(r);
    } catch (const std::exception&) {
      throw InputError((out / "runs.csv").string() + ": line " + std::to_string(number) +
                       ": expected variant,target,run,time,R with numbers");
    }
    if (data.count(variant) == 0)
      order.push_back(variant);
    data[variant][at].push_back(value);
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
