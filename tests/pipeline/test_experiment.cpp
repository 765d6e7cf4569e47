#include "jobs/experiment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "formats/plan_json.hpp"
#include "ingest/phantom.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> readCsv(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');)
      cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(Experiment, SmallRunOnThePhantomIsConsistentAndResumes) {
  testing::TempDir dir("experiment");
  writePhantom(generatePhantom({}), dir / "phantom", PhantomOptions{});
  const CaseFile c = loadCaseFile(dir.path() / "phantom" / "case.yaml");
  ExperimentOptions options;
  options.random_targets = 3;
  options.runs = 2;
  options.budget_s = 1.0;
  options.time_points = 5;
  options.variants = parseExperimentVariants(
      "rrt-funnel,rrt-sampling,aorrt-funnel,aorrt-sampling,rrt-funnel-potential");
  const fs::path out = dir / "experiment";
  EXPECT_EQ(runExperiment(c, options, out), 5U * 3U * 2U);

  // One run file per variant x target x run, each a finished search.
  std::size_t files = 0;
  std::map<std::string, double> best_by_variant;
  std::map<std::string, std::pair<double, int>> over_ceiling;  // variant -> (sum, count)
  for (const auto& entry : fs::directory_iterator(out / "runs")) {
    const nlohmann::json run = readJsonFile(entry.path());
    EXPECT_EQ(run["budget_s"].get<double>(), 1.0);
    const double r = run["best_radius_mm"].get<double>();
    const double ceiling = run["ceiling_mm"].get<double>();
    EXPECT_GT(ceiling, 0.0) << "every phantom target has reachable wall";
    auto& [ratio_sum, ratio_count] = over_ceiling[run["variant"].get<std::string>()];
    ratio_sum += r / ceiling;
    ++ratio_count;
    EXPECT_TRUE(std::isfinite(r) && r >= 0.0) << entry.path();
    best_by_variant[run["variant"].get<std::string>()] =
        std::max(best_by_variant[run["variant"].get<std::string>()], r);
    const bool guided = run["variant"].get<std::string>() == "rrt-funnel-potential";
    EXPECT_EQ(run["goal_sampling"], guided ? "potential" : "uniform") << entry.path();
    if (run["plans_found"].get<long>() > 0) {
      ASSERT_TRUE(run["best_start_potential_mm"].is_number()) << entry.path();
      ASSERT_TRUE(run["best_start_clearance_mm"].is_number()) << entry.path();
      ASSERT_TRUE(run["best_start_lumen_mm"].is_number()) << entry.path();
      // The sampling evaluation only looks at triangles within p_1's clearance.
      if (run["variant"].get<std::string>().find("sampling") != std::string::npos) {
        EXPECT_LE(run["best_radius_mm"].get<double>(),
                  run["best_start_clearance_mm"].get<double>() + 1e-9)
            << entry.path();
      }
    } else {
      EXPECT_TRUE(run["best_start_clearance_mm"].is_null()) << entry.path();
    }
    ++files;
  }
  EXPECT_EQ(files, 30U);
  // Every variant finds a start with a positive R on the phantom somewhere.
  ASSERT_EQ(best_by_variant.size(), 5U);
  for (const auto& [variant, r] : best_by_variant)
    EXPECT_GT(r, 0.0) << variant;

  // runs.csv: every run on the common time grid, best R never decreasing in time.
  const auto runs = readCsv(out / "runs.csv");
  ASSERT_EQ(runs.size(), 1U + 30U * 5U);
  EXPECT_EQ(runs[0], (std::vector<std::string>{"variant", "target", "run", "time_s", "best_r_mm"}));
  std::set<std::string> variants;
  for (std::size_t i = 1; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].size(), 5U);
    variants.insert(runs[i][0]);
    if ((i - 1) % 5 != 0) {
      EXPECT_GE(std::stod(runs[i][4]), std::stod(runs[i - 1][4])) << i;
    }
  }
  EXPECT_EQ(variants, (std::set<std::string>{"rrt-funnel", "rrt-sampling", "aorrt-funnel",
                                             "aorrt-sampling", "rrt-funnel-potential"}));

  // summary.csv: one row per variant; its mean is the mean of the runs' final R.
  const auto summary = readCsv(out / "summary.csv");
  ASSERT_EQ(summary.size(), 6U);
  for (std::size_t i = 1; i < summary.size(); ++i) {
    double sum = 0.0;
    int n = 0;
    int reaching = 0;  // the phantom case's placement tolerance: the default 2.7 mm
    for (std::size_t k = 1; k < runs.size(); ++k) {
      if (runs[k][0] == summary[i][0] && (k - 1) % 5 == 4) {
        sum += std::stod(runs[k][4]);
        reaching += std::stod(runs[k][4]) >= 2.7 ? 1 : 0;
        ++n;
      }
    }
    EXPECT_EQ(n, 6);
    EXPECT_NEAR(std::stod(summary[i][3]), sum / n, 1e-3) << summary[i][0];
    EXPECT_GE(std::stod(summary[i][6]), 0.0);
    EXPECT_LE(std::stod(summary[i][6]), 1.0);
    ASSERT_EQ(summary[i].size(), 13U);
    const auto& [ratio_sum, ratio_count] = over_ceiling.at(summary[i][0]);
    EXPECT_NEAR(std::stod(summary[i][12]), ratio_sum / ratio_count, 1e-3) << "mean R / ceiling";
    EXPECT_NEAR(std::stod(summary[i][11]), static_cast<double>(reaching) / n, 1e-3)
        << "share of runs whose R reaches the placement tolerance";
    EXPECT_GT(std::stod(summary[i][9]), 0.0) << "mean clearance at the best starts";
    EXPECT_GT(std::stod(summary[i][10]), 0.0) << "median airway width at the best starts";
  }
  std::ifstream md(out / "summary.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Funnel / sampling ratio"), std::string::npos);
  {
    std::map<std::string, double> mean_r;
    for (std::size_t i = 1; i < summary.size(); ++i)
      mean_r[summary[i][0]] = std::stod(summary[i][3]);
    const std::string label = "goal sampling, ratio of the mean best R: rrt-funnel ";
    const std::size_t at = text.find(label);
    ASSERT_NE(at, std::string::npos) << text;
    EXPECT_NEAR(std::stod(text.substr(at + label.size())),
                mean_r.at("rrt-funnel-potential") / mean_r.at("rrt-funnel"), 0.011);
  }
  // summary.md shows what summary.csv holds: each variant's row, its mean R to 2 decimals.
  for (std::size_t i = 1; i < summary.size(); ++i) {
    char row[96];
    std::snprintf(row, sizeof row, "| %s | 3 x 2 | %.2f |", summary[i][0].c_str(),
                  std::stod(summary[i][3]));
    EXPECT_NE(text.find(row), std::string::npos) << row << " missing from summary.md:\n" << text;
  }

  // Interrupted experiments continue: nothing left to do, and a lost run is redone.
  EXPECT_EQ(runExperiment(c, options, out), 0U);
  fs::remove(fs::directory_iterator(out / "runs")->path());
  EXPECT_EQ(runExperiment(c, options, out), 1U);
}

TEST(Experiment, BadVariantIsAnInputError) {
  testing::expectInputError([] { parseExperimentVariants("rrt-funnel,rrt-magic"); }, {"magic"});
  testing::expectInputError([] { parseExperimentVariants("bogus"); }, {"--variants", "bogus"});
  testing::expectInputError([] { parseExperimentVariants("rrt-funnel-best"); },
                            {"--variants", "best", "uniform or potential"});
  testing::expectInputError([] { parseExperimentVariants("rrt-funnel-potential-x"); },
                            {"--variants", "rrt-funnel-potential-x"});
}

TEST(Experiment, AVariantMayNameItsGoalSampling) {
  const auto variants =
      parseExperimentVariants("rrt-funnel,ao-rrt-funnel-potential,aorrt-sampling-uniform");
  ASSERT_EQ(variants.size(), 3U);
  EXPECT_FALSE(variants[0].goal_sampling.has_value()) << "unset: the case's";
  EXPECT_EQ(variants[1].planner, PlannerKind::AoRrt);
  EXPECT_EQ(variants[1].evaluator, EvaluatorKind::Funnel);
  EXPECT_EQ(variants[1].goal_sampling, GoalSampling::Potential);
  EXPECT_EQ(variants[1].name, "ao-rrt-funnel-potential");
  EXPECT_EQ(variants[2].evaluator, EvaluatorKind::Sampling);
  EXPECT_EQ(variants[2].goal_sampling, GoalSampling::Uniform);
}

}  // namespace
}  // namespace bullseye::pipeline
