#include "experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>

#include "errors.hpp"
#include "file_names.hpp"
#include "geometry/random.hpp"
#include "parallel_for.hpp"
#include "plan_json.hpp"
#include "render_results.hpp"
#include "staged_output.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<ExperimentVariant> parseExperimentVariants(const std::string& list) {
  std::vector<ExperimentVariant> variants;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    const auto dash = name.find('-');
    if (dash == std::string::npos) {
      throw InputError("--variants: '" + name + "' is not <planner>-<evaluator> (e.g. rrt-funnel)");
    }
    ExperimentVariant v;
    v.name = name;
    try {
      v.planner = parsePlannerKind(name.substr(0, dash));
    } catch (const std::invalid_argument& e) {
      throw InputError("--variants: " + std::string(e.what()));
    }
    v.evaluator = parseEvaluatorKind(name.substr(dash + 1));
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

}  // namespace

std::size_t runExperiment(const CaseFile& case_file, const ExperimentOptions& options,
                          const fs::path& out, const ExperimentProgress& progress) {
  if (options.runs < 1)
    throw InputError("--runs must be at least 1");
  if (!(options.budget_s > 0.0))
    throw InputError("--budget must be positive");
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
  const BuiltEnvironment built = buildEnvironment(c);
  const std::shared_ptr<const Environment> env(&built.environment, [](const Environment*) {});
  fs::create_directories(out / "runs");

  std::vector<Job> jobs;
  for (std::size_t v = 0; v < options.variants.size(); ++v) {
    for (std::size_t t = 0; t < built.targets.size(); ++t) {
      for (int r = 0; r < options.runs; ++r)
        jobs.push_back({v, t, r});
    }
  }
  std::vector<std::string> target_names;
  for (const Target& target : built.targets)
    target_names.push_back(target.name);
  const std::vector<std::string> target_stems = uniqueFileStems(target_names);
  auto runFile = [&](const Job& j) {
    return out / "runs" /
           (options.variants[j.variant].name + "__" + target_stems[j.target] + "__" +
            std::to_string(j.run) + ".json");
  };
  auto finished = [&](const Job& j) {
    const fs::path file = runFile(j);
    if (!fs::exists(file))
      return false;
    try {
      const json r = readJsonFile(file);
      return r.value("budget_s", -1.0) == options.budget_s &&
             r.value("variant", "") == options.variants[j.variant].name;
    } catch (const InputError&) {
      return false;  // a damaged file is redone
    }
  };
  auto lumenOrNull = [&](const TargetSearchResult& result) {
    if (!result.best_plan)
      return json(nullptr);
    const double width = env->surface->lumenWidth(result.best_plan->insertionPose().position);
    return std::isfinite(width) ? json(width) : json(nullptr);
  };
  // A run interrupted while its record was written leaves bullseye's own hidden
  // partial file (.NAME.partial-N) in runs/: gone before the runs start again.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out / "runs", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".json.partial-") != std::string::npos)
      fs::remove(entry.path(), ec);
  }
  std::vector<Job> pending;
  for (const Job& j : jobs) {
    if (!finished(j))
      pending.push_back(j);
  }

  const PlanJobOptions case_options = planJobOptionsFromCase(case_file);
  std::atomic<std::size_t> done{0};
  std::mutex mutex;
  parallelFor(pending.size(), options.threads, [&](std::size_t k) {
    const Job& j = pending[k];
    const ExperimentVariant& variant = options.variants[j.variant];
    const Target& target = built.targets[j.target];
    // The case's planning options (goal bias, step, insertion angle, funnel...), with
    // the variant's planner and evaluator and the experiment's budget.
    PlanJobOptions o = case_options;
    o.planner = variant.planner;
    o.evaluator = variant.evaluator;
    o.budget_s = options.budget_s;
    PlannerOptions planner_options = o.planner_options;
    // The same stream for every variant of a target and run: common random numbers.
    planner_options.seed =
        Random::derive(Random::derive(options.seed, j.target), static_cast<std::uint64_t>(j.run));
    PlanningProblem problem{env, target.ras, o.evaluation.surface.max_insertion_angle_deg, {}};
    auto planner = makePlanner(variant.planner, problem, planner_options);
    auto evaluator = makeEvaluator(o, env, target.ras, planner_options);
    const TargetSearchResult result =
        runAnytimeSearch(*planner, *evaluator, Termination::after(options.budget_s));
    json history = json::array();
    for (const HistoryPoint& h : result.history)
      history.push_back({h.seconds, h.best_radius_mm});
    const json record = {
        {"variant", variant.name},
        {"target", target.name},
        {"target_ras", toJson(target.ras)},
        {"run", j.run},
        {"seed", planner_options.seed},
        {"budget_s", options.budget_s},
        {"status", toString(result.status)},
        {"plans_found", result.plans_found},
        {"first_plan_seconds",
         result.first_plan_seconds < 0.0 ? json(nullptr) : json(result.first_plan_seconds)},
        {"seconds", result.seconds},
        {"best_radius_mm", result.best_radius_mm},
        // Both evaluators are capped by the clearance at the start point (the
        // sampling one by its eligible disc, the funnel by its first disc), so
        // it is kept to explain the numbers.
        {"best_start_clearance_mm",
         result.best_plan
             ? json(env->clearance->clearance(result.best_plan->insertionPose().position))
             : json(nullptr)},
        // On a bronchus the valid surface cannot reach around it farther than its
        // lumen allows, which caps the funnel's R too.
        {"best_start_lumen_mm", lumenOrNull(result)},
        {"history", history}};
    writeFileAtomically(runFile(j), record.dump() + "\n");
    const std::size_t count = ++done;
    if (progress) {
      const std::lock_guard<std::mutex> lock(mutex);
      progress(count, pending.size(),
               variant.name + " " + target.name + " run " + std::to_string(j.run) + ": R " +
                   fixed(result.best_radius_mm) + " mm, " + std::to_string(result.plans_found) +
                   " plans");
    }
  });

  // Aggregate every run (new and resumed).
  std::ostringstream runs_csv;
  runs_csv << "variant,target,run,time_s,best_r_mm\n";
  std::ostringstream summary_csv;
  summary_csv
      << "variant,targets,runs,mean_best_r_mm,sd_best_r_mm,mean_run_sd_mm,success_rate,"
         "median_first_plan_s,plans_per_second,mean_start_clearance_mm,median_start_lumen_mm\n";
  std::map<std::string, double> mean_by_variant;
  std::ostringstream table;
  table << "| variant | targets x runs | mean best R at " << fixed(options.budget_s, 0)
        << " s (mm) | sd over targets (mm) | mean sd over runs (mm) | success | median first plan "
           "(s) | plans/s | clearance at the best start (mm) | airway width there (median, mm) |\n"
        << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t v = 0; v < options.variants.size(); ++v) {
    const std::string& name = options.variants[v].name;
    std::vector<double> per_target_mean;
    std::vector<double> per_target_sd;
    std::vector<double> first_plans;
    std::vector<double> rates;
    std::vector<double> start_clearances;
    std::vector<double> start_lumens;
    int successes = 0;
    int total = 0;
    for (std::size_t t = 0; t < built.targets.size(); ++t) {
      std::vector<double> finals;
      for (int r = 0; r < options.runs; ++r) {
        const json record = readJsonFile(runFile({v, t, r}));
        for (int k = 0; k < options.time_points; ++k) {
          const double time = options.budget_s * k / std::max(1, options.time_points - 1);
          // The last point is the run's result: a score may land just after the
          // budget (an evaluation finishing), and it still belongs to the run.
          const double best = k + 1 == options.time_points ? record["best_radius_mm"].get<double>()
                                                           : bestAt(record["history"], time);
          runs_csv << name << ',' << record["target"].get<std::string>() << ',' << r << ','
                   << fixed(time, 3) << ',' << fixed(best, 4) << '\n';
        }
        finals.push_back(record["best_radius_mm"].get<double>());
        ++total;
        if (record["plans_found"].get<long>() > 0)
          ++successes;
        if (!record["first_plan_seconds"].is_null())
          first_plans.push_back(record["first_plan_seconds"].get<double>());
        rates.push_back(record["plans_found"].get<double>() /
                        std::max(1e-9, record["seconds"].get<double>()));
        const json clearance = record.value("best_start_clearance_mm", json(nullptr));
        if (clearance.is_number())
          start_clearances.push_back(clearance.get<double>());
        const json lumen = record.value("best_start_lumen_mm", json(nullptr));
        if (lumen.is_number())
          start_lumens.push_back(lumen.get<double>());
      }
      per_target_mean.push_back(mean(finals));
      per_target_sd.push_back(sd(finals));
    }
    const double success = total > 0 ? static_cast<double>(successes) / total : 0.0;
    mean_by_variant[name] = mean(per_target_mean);
    summary_csv << name << ',' << built.targets.size() << ',' << options.runs << ','
                << fixed(mean(per_target_mean), 4) << ',' << fixed(sd(per_target_mean), 4) << ','
                << fixed(mean(per_target_sd), 4) << ',' << fixed(success, 3) << ','
                << fixed(median(first_plans), 4) << ',' << fixed(mean(rates), 2) << ','
                << fixed(mean(start_clearances), 4) << ',' << fixed(median(start_lumens), 4)
                << '\n';
    table << "| " << name << " | " << built.targets.size() << " x " << options.runs << " | "
          << fixed(mean(per_target_mean)) << " | " << fixed(sd(per_target_mean)) << " | "
          << fixed(mean(per_target_sd)) << " | " << fixed(100.0 * success, 0) << "% | "
          << fixed(median(first_plans), 3) << " | " << fixed(mean(rates), 1) << " | "
          << fixed(mean(start_clearances)) << " | " << fixed(median(start_lumens)) << " |\n";
  }
  std::ostringstream md;
  md << "# Experiment: " << c.case_id << "\n\nResearch use only. " << built.targets.size()
     << " targets"
     << (options.random_targets > 0
             ? " (random, >= 1 mm from obstacles, seed " + std::to_string(options.target_seed) + ")"
             : " (the case's)")
     << ", " << options.runs << " runs of " << fixed(options.budget_s, 1) << " s per variant, seed "
     << options.seed << ".\n\n"
     << table.str() << "\nFunnel / sampling ratio of the mean best R:";
  for (const char* planner : {"rrt", "aorrt"}) {
    const std::string f = std::string(planner) + "-funnel";
    const std::string s = std::string(planner) + "-sampling";
    if (mean_by_variant.count(f) != 0 && mean_by_variant.count(s) != 0) {
      md << ' ' << planner << ' '
         << (mean_by_variant[s] > 0.0 ? fixed(mean_by_variant[f] / mean_by_variant[s]) + "x"
                                      : std::string("n/a (sampling R = 0)"))
         << ';';
    }
  }
  md << "\n\nThe paper (Fig. 7, 50 targets, 10 runs of 90 s, 20 threads): rrt-funnel 7.4 mm, "
        "aorrt-funnel 4.6 mm, "
        "rrt-sampling 2.3 mm, aorrt-sampling 0.6 mm.\n";
  writeFileAtomically(out / "runs.csv", runs_csv.str());
  writeFileAtomically(out / "summary.csv", summary_csv.str());
  writeFileAtomically(out / "summary.md", md.str());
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
