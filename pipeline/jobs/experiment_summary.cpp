#include "jobs/experiment_summary.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "formats/staged_output.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace experiment_detail {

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

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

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
  // A run without a start region (before issue 33) counts its one plan's R(alpha).
  const json region = record.value("start_region", json(nullptr));
  for (const json& pair : region.is_object() ? region.value("heading_radius_mm", json::array())
                                             : record.value("heading_radius_mm", json::array()))
    stats.union_heading_sums[pair[0].get<double>()] += pair[1].get<double>();
  if (region.is_object()) {
    const json own_area = region.value("best_plan_area_mm2", json(nullptr));
    if (own_area.is_number() && own_area.get<double>() > 0.0)
      stats.union_area_ratio.push_back(region["area_mm2"].get<double>() / own_area.get<double>());
    stats.union_seconds.push_back(region["seconds"].get<double>());
    stats.union_plans.push_back(region["plans"].get<double>());
  }
}

// A run's R*: 0 without a plan; its R where no region was kept (a run from before
// issue 33, or the sampling evaluator, which keeps none).
double unionRadius(const json& record) {
  const json region = record.value("start_region", json(nullptr));
  return region.is_object() ? region["radius_mm"].get<double>()
                            : record["best_radius_mm"].get<double>();
}

namespace {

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

// "10 s" or "5000 iterations": what each run was given.
std::string runBudget(const ExperimentOptions& options, int digits) {
  return byIteration(options) ? std::to_string(options.max_iterations) + " iterations"
                              : fixed(options.budget_s, digits) + " s";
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

// Reads every record of variant `v` (new and resumed), adding its curves to runs.csv.
VariantStats summarizeVariant(std::size_t v, std::size_t target_count,
                              const ExperimentOptions& options, double tolerance_mm,
                              const RunFiles& files, std::ostream& runs_csv) {
  VariantStats stats;
  for (std::size_t t = 0; t < target_count; ++t) {
    std::vector<double> finals;
    std::vector<double> union_finals;
    for (int r = 0; r < options.runs; ++r) {
      const json record = readJsonFile(files.of({v, t, r}));
      appendRunCurve(runs_csv, options.variants[v].name, r, record, options);
      const bool planned = record["plans_found"].get<long>() > 0;
      finals.push_back(record["best_radius_mm"].get<double>());
      union_finals.push_back(planned ? unionRadius(record) : 0.0);
      if (planned && finals.back() >= tolerance_mm)
        ++stats.reaching_tolerance;
      if (planned && union_finals.back() >= tolerance_mm)
        ++stats.union_reaching_tolerance;
      addRunStats(stats, record);
    }
    stats.per_target_mean.push_back(mean(finals));
    stats.per_target_sd.push_back(sd(finals));
    stats.union_per_target_mean.push_back(mean(union_finals));
  }
  return stats;
}

constexpr const char* kSummaryCsvHeader =
    "variant,targets,runs,mean_best_r_mm,sd_best_r_mm,mean_run_sd_mm,success_rate,"
    "median_first_plan_s,plans_per_second,mean_start_clearance_mm,median_start_lumen_mm,"
    "share_reaching_tolerance,mean_r_over_ceiling,share_best_plan_straight,"
    "mean_r_by_heading_error_mm,mean_union_r_mm,share_union_reaching_tolerance,"
    "mean_union_r_by_heading_error_mm,mean_union_area_over_best_u,median_union_seconds,"
    "mean_union_plans\n";

void appendSummaryCsvRow(std::ostream& csv, const std::string& name, std::size_t target_count,
                         int runs, const VariantStats& s) {
  csv << name << ',' << target_count << ',' << runs << ',' << fixed(mean(s.per_target_mean), 4)
      << ',' << fixed(sd(s.per_target_mean), 4) << ',' << fixed(mean(s.per_target_sd), 4) << ','
      << fixed(s.successRate(), 3) << ',' << fixed(median(s.first_plans), 4) << ','
      << fixed(mean(s.rates), 2) << ',' << fixed(mean(s.start_clearances), 4) << ','
      << fixed(median(s.start_lumens), 4) << ',' << fixed(s.toleranceShare(), 3) << ','
      << fixed(mean(s.over_ceiling), 4) << ',' << fixed(s.straightShare(), 3) << ','
      << (s.heading_sums.empty() ? std::string("n/a") : s.headingMeans(4, "=", " ")) << ','
      << fixed(mean(s.union_per_target_mean), 4) << ',' << fixed(s.unionToleranceShare(), 3) << ','
      << (s.union_heading_sums.empty() ? std::string("n/a") : s.headingMeans(4, "=", " ", true))
      << ','
      << (s.union_area_ratio.empty() ? std::string("n/a") : fixed(mean(s.union_area_ratio), 3))
      << ',' << (s.union_seconds.empty() ? std::string("n/a") : fixed(median(s.union_seconds), 3))
      << ',' << (s.union_plans.empty() ? std::string("n/a") : fixed(mean(s.union_plans), 1))
      << '\n';
}

std::string summaryTableHeader(const ExperimentOptions& options, double tolerance_mm) {
  std::ostringstream table;
  table << "| variant | targets x runs | mean best R at " << runBudget(options, 0)
        << " (mm) | sd over targets (mm) | mean sd over runs (mm) | success | median first plan "
           "(s) | plans/s | clearance at the best start (mm) | airway width there (median, mm) | "
           "R >= "
        << fixed(tolerance_mm, 1)
        << " mm | mean R / ceiling | best plan straight | mean R at heading errors (mm) | "
           "mean R* (mm) | R* >= "
        << fixed(tolerance_mm, 1) << " mm | mean R* at heading errors (mm) | U* / U (area) |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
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
        << (s.heading_sums.empty() ? std::string("—") : s.headingMeans(2, " deg: ", ", ")) << " | "
        << fixed(mean(s.union_per_target_mean)) << " | "
        << fixed(100.0 * s.unionToleranceShare(), 0) << "% | "
        << (s.union_heading_sums.empty() ? std::string("—")
                                         : s.headingMeans(2, " deg: ", ", ", true))
        << " | "
        << (s.union_area_ratio.empty() ? std::string("—") : fixed(mean(s.union_area_ratio)) + "x")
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

}  // namespace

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

}  // namespace experiment_detail

using experiment_detail::mean;
using experiment_detail::sd;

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
