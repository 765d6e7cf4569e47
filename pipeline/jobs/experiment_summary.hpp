#pragma once

// What an experiment's records add up to: runs.csv (each run's best R on the common
// grid), summary.csv and summary.md (per variant over its targets and runs). A run
// and a merge write them alike from the same records.

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/experiment.hpp"
#include "jobs/experiment_records.hpp"

namespace bullseye::pipeline::experiment_detail {

// 0 for none: a column without any value (no plan, no lumen) reads 0.
double mean(const std::vector<double>& v);
// The sample standard deviation; 0 for fewer than two values.
double sd(const std::vector<double>& v);
// NaN for none (printed "nan"): without any plan there is no time to the first one.
double median(std::vector<double> v);
std::string fixed(double x, int digits = 2);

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
  // U* and R* (issue 33), from the runs that report one: R* per target (mean over its
  // runs, 0 for a run without a plan), runs whose R* reaches the tolerance, R*(alpha)
  // sums as heading_sums, U*'s area over the best plan's U's, and the time U* took.
  std::vector<double> union_per_target_mean;
  int union_reaching_tolerance = 0;
  std::map<double, double> union_heading_sums;
  std::vector<double> union_area_ratio;
  std::vector<double> union_seconds;
  std::vector<double> union_plans;

  // "2.0=1.2345 5.0=0.5678" (heading error = mean R(alpha), mm), empty without any.
  std::string headingMeans(int digits, const std::string& unit, const std::string& separator,
                           bool of_union = false) const {
    std::string text;
    for (const auto& [degrees, sum] : of_union ? union_heading_sums : heading_sums)
      text += (text.empty() ? "" : separator) + fixed(degrees, 1) + unit +
              fixed(sum / std::max(1, total), digits);
    return text;
  }

  double successRate() const { return total > 0 ? static_cast<double>(successes) / total : 0.0; }
  double toleranceShare() const {
    return total > 0 ? static_cast<double>(reaching_tolerance) / total : 0.0;
  }
  double unionToleranceShare() const {
    return total > 0 ? static_cast<double>(union_reaching_tolerance) / total : 0.0;
  }
  double straightShare() const {
    return total > 0 ? static_cast<double>(straight_best) / total : 0.0;
  }
};

// Adds one record (checked by recordProblem) to its variant's stats; the per-target
// means and sds and reaching_tolerance are the caller's, who knows the targets.
void addRunStats(VariantStats& stats, const nlohmann::json& record);

struct ExperimentSummaries {
  std::string runs_csv;
  std::string summary_csv;
  std::string summary_md;
};

// Reads every record of the grid in `files` (each checked by recordProblem first).
ExperimentSummaries summarizeRuns(const std::string& case_id, std::size_t target_count,
                                  const ExperimentOptions& options, double tolerance_mm,
                                  const RunFiles& files);
void writeSummaries(const std::filesystem::path& out, const ExperimentSummaries& summaries);

}  // namespace bullseye::pipeline::experiment_detail
