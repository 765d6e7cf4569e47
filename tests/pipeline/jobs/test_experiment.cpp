#include "jobs/experiment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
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

// The default phantom, written into `dir`, as a case.
CaseFile phantomCaseIn(const testing::TempDir& dir) {
  writePhantom(generatePhantom({}), dir / "phantom", PhantomOptions{});
  return loadCaseFile(dir.path() / "phantom" / "case.yaml");
}

TEST(Experiment, SmallRunOnThePhantomIsConsistentAndResumes) {
  testing::TempDir dir("experiment");
  const CaseFile c = phantomCaseIn(dir);
  ExperimentOptions options;
  options.random_targets = 3;
  options.runs = 2;
  options.budget_s = 1.0;
  options.time_points = 5;
  options.variants = parseExperimentVariants(
      "rrt-funnel,rrt-sampling,aorrt-funnel,aorrt-sampling,rrt-funnel-potential,"
      "rrt-funnel-uniform-tree");
  const fs::path out = dir / "experiment";
  EXPECT_EQ(runExperiment(c, options, out), 6U * 3U * 2U);

  // One run file per variant x target x run, each a finished search.
  std::size_t files = 0;
  std::map<std::string, double> best_by_variant;
  std::map<std::string, std::pair<double, int>> over_ceiling;  // variant -> (sum, count)
  std::map<std::string, int> straight_best;                    // variant -> runs
  long direct_plans = 0;  // reported by the funnel variants with direct connections
  std::map<std::string, double> heading_sum;  // variant -> sum of R(2 degrees) over its runs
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
    const bool tree_only = run["variant"].get<std::string>() == "rrt-funnel-uniform-tree";
    EXPECT_EQ(run["direct_connections"], !tree_only) << entry.path();
    if (tree_only) {
      EXPECT_EQ(run["direct_plans"], 0) << entry.path();
    } else if (run["variant"].get<std::string>().find("funnel") != std::string::npos) {
      direct_plans += run["direct_plans"].get<long>();
    }
    if (run["best_plan_straight"].get<bool>())
      ++straight_best[run["variant"].get<std::string>()];
    // R(alpha) of the plan kept, for the rings' 2 and 5 degrees: never above R, never
    // growing with alpha; the sampling evaluation has none.
    const nlohmann::json& heading = run["heading_radius_mm"];
    const bool funnel = run["variant"].get<std::string>().find("funnel") != std::string::npos;
    if (funnel && run["plans_found"].get<long>() > 0) {
      ASSERT_EQ(heading.size(), 2U) << entry.path();
      EXPECT_EQ(heading[0][0], 2.0);
      EXPECT_EQ(heading[1][0], 5.0);
      EXPECT_LE(heading[0][1].get<double>(), r + 1e-9) << entry.path();
      EXPECT_LE(heading[1][1].get<double>(), heading[0][1].get<double>() + 1e-9) << entry.path();
      heading_sum[run["variant"].get<std::string>()] += heading[0][1].get<double>();
    } else {
      EXPECT_TRUE(heading.empty()) << entry.path();
    }
    // R* within the ceiling about its centre. The largest ceiling anywhere on the wall
    // is only computed when asked for.
    EXPECT_TRUE(run["largest_region_ceiling"].is_null()) << entry.path();
    if (run["start_region"].is_object()) {
      const nlohmann::json& region = run["start_region"];
      EXPECT_LE(region["radius_mm"].get<double>(), region["ceiling_mm"].get<double>() + 1e-9)
          << entry.path();
    }
    if (run["plans_found"].get<long>() > 0) {
      ASSERT_TRUE(run["best_start_potential_mm"].is_number()) << entry.path();
      ASSERT_TRUE(run["best_start_clearance_mm"].is_number()) << entry.path();
      // Null where no wall lies opposite p_1 within 100 mm (airwayWidthAtStartOrNull):
      // a start the sampling evaluation's timing may pick on the phantom.
      ASSERT_TRUE(run["best_start_lumen_mm"].is_number() || run["best_start_lumen_mm"].is_null())
          << entry.path();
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
  EXPECT_EQ(files, 36U);
  EXPECT_EQ(straight_best["rrt-funnel-uniform-tree"], 0) << "a tree's plan is never one line";
  EXPECT_GT(direct_plans, 0) << "the planner ignored direct_connections";
  // Every funnel variant finds a start with a positive R on the phantom somewhere. The
  // sampling evaluation scores few plans a second: on a loaded machine its 1 s runs
  // may all end at R = 0 (the paper's AO-RRT with it averages 0.6 mm in 90 s).
  ASSERT_EQ(best_by_variant.size(), 6U);
  for (const auto& [variant, r] : best_by_variant) {
    if (variant.find("sampling") == std::string::npos) {
      EXPECT_GT(r, 0.0) << variant;
    }
  }

  // runs.csv: every run on the common time grid, best R never decreasing in time.
  const auto runs = readCsv(out / "runs.csv");
  ASSERT_EQ(runs.size(), 1U + 36U * 5U);
  EXPECT_EQ(runs[0], (std::vector<std::string>{"variant", "target", "run", "time_s", "best_r_mm"}));
  std::set<std::string> variants;
  for (std::size_t i = 1; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].size(), 5U);
    variants.insert(runs[i][0]);
    if ((i - 1) % 5 != 0) {
      EXPECT_GE(std::stod(runs[i][4]), std::stod(runs[i - 1][4])) << i;
    }
  }
  EXPECT_EQ(variants,
            (std::set<std::string>{"rrt-funnel", "rrt-sampling", "aorrt-funnel", "aorrt-sampling",
                                   "rrt-funnel-potential", "rrt-funnel-uniform-tree"}));

  // summary.csv: one row per variant; its mean is the mean of the runs' final R.
  const auto summary = readCsv(out / "summary.csv");
  ASSERT_EQ(summary.size(), 7U);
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
    ASSERT_EQ(summary[i].size(), 21U);
    if (summary[i][0].find("funnel") != std::string::npos) {
      char means[64];
      std::snprintf(means, sizeof means, "2.0=%.4f ", heading_sum[summary[i][0]] / n);
      EXPECT_EQ(summary[i][14].rfind(means, 0), 0U) << summary[i][14] << " vs " << means;
    } else {
      EXPECT_EQ(summary[i][14], "n/a") << "no R(alpha) with the sampling evaluation";
    }
    EXPECT_NEAR(std::stod(summary[i][13]), straight_best[summary[i][0]] / 6.0, 1e-3)
        << "share of runs whose best plan is a direct connection";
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
    const std::string label =
        "goal sampling, ratio of the mean best R: rrt-funnel-potential / rrt-funnel ";
    const std::size_t at = text.find(label);
    ASSERT_NE(at, std::string::npos) << text;
    EXPECT_NEAR(std::stod(text.substr(at + label.size())),
                mean_r.at("rrt-funnel-potential") / mean_r.at("rrt-funnel"), 0.011);
    const std::string paper =
        "tree connections only), ratio of the mean best R: rrt-funnel / rrt-funnel-uniform-tree ";
    const std::size_t paper_at = text.find(paper);
    ASSERT_NE(paper_at, std::string::npos) << text;
    EXPECT_NEAR(std::stod(text.substr(paper_at + paper.size())),
                mean_r.at("rrt-funnel") / mean_r.at("rrt-funnel-uniform-tree"), 0.011);
  }
  // summary.md shows what summary.csv holds: each variant's row, its mean R to 2
  // decimals (the CSV's value is itself rounded, so the two may round a half apart).
  for (std::size_t i = 1; i < summary.size(); ++i) {
    const std::string row = "| " + summary[i][0] + " | 3 x 2 | ";
    const std::size_t at = text.find(row);
    ASSERT_NE(at, std::string::npos) << row << " missing from summary.md:\n" << text;
    EXPECT_NEAR(std::stod(text.substr(at + row.size())), std::stod(summary[i][3]), 0.0051) << row;
  }

  // Interrupted experiments continue: nothing left to do, and a lost run is redone.
  EXPECT_EQ(runExperiment(c, options, out), 0U);
  fs::remove(fs::directory_iterator(out / "runs")->path());
  EXPECT_EQ(runExperiment(c, options, out), 1U);
}

// The case's planner.aiming_reference holds in the experiment too: about the scope's
// axis every run's best plan starts within the cone of it (the record says the angle),
// about the wall's normal within the cone of the normal.
TEST(Experiment, EveryRunAimsAboutTheCasesReference) {
  testing::TempDir dir("experiment-aiming");
  CaseFile c = phantomCaseIn(dir);
  ExperimentOptions options;
  options.random_targets = 3;
  options.runs = 1;
  options.max_iterations = 200;
  options.budget_s = 600.0;
  options.time_points = 3;
  options.variants = parseExperimentVariants("rrt-funnel");
  for (const char* reference : {"wall_normal", "scope_axis"}) {
    SCOPED_TRACE(reference);
    c.planner["aiming_reference"] = reference;
    c.planner["aiming_max_angle_deg"] = "70";
    const fs::path out = dir / (std::string("experiment-") + reference);
    EXPECT_EQ(runExperiment(c, options, out), 3U);
    int planned = 0;
    for (const auto& entry : fs::directory_iterator(out / "runs")) {
      const nlohmann::json run = readJsonFile(entry.path());
      EXPECT_EQ(run["aiming_reference"], reference);
      if (run["best_start_aiming_angle_deg"].is_null())
        continue;
      ++planned;
      EXPECT_LE(run["best_start_aiming_angle_deg"].get<double>(), 70.0 + 1e-6) << entry.path();
    }
    EXPECT_GE(planned, 2);
  }
}

// Two random phantom targets, one rrt-funnel run of 300 iterations each.
ExperimentOptions twoTargetsOneRunEach() {
  ExperimentOptions options;
  options.random_targets = 2;
  options.runs = 1;
  options.max_iterations = 300;
  options.budget_s = 600.0;
  options.time_points = 3;
  options.variants = parseExperimentVariants("rrt-funnel");
  return options;
}

// Asked for, each record holds the most any start region anywhere on the wall can
// promise for its target: no less than the ceiling about U*'s centre, less the shift
// from a triangle's centroid to the centre (under 2 mm on the phantom's wall), so no
// less than R*. A record made without it is run again when it is asked for, and one
// made with it again without.
TEST(Experiment, TheLargestRegionCeilingWhenAskedIsAboveEveryRStar) {
  testing::TempDir dir("experiment-largest-ceiling");
  const CaseFile c = phantomCaseIn(dir);
  ExperimentOptions options = twoTargetsOneRunEach();
  const fs::path out = dir / "experiment";
  EXPECT_EQ(runExperiment(c, options, out), 2U);
  options.largest_region_ceiling = true;
  EXPECT_EQ(runExperiment(c, options, out), 2U) << "the records without it run again";
  EXPECT_EQ(runExperiment(c, options, out), 0U);
  int regions = 0;
  for (const auto& entry : fs::directory_iterator(out / "runs")) {
    const nlohmann::json run = readJsonFile(entry.path());
    const nlohmann::json& largest = run["largest_region_ceiling"];
    ASSERT_TRUE(largest.is_object()) << entry.path();
    EXPECT_GT(largest["centres"].get<int>(), 0) << entry.path();
    EXPECT_EQ(largest["centre_ras"].size(), 3U) << entry.path();
    EXPECT_EQ(largest["limited_by"], "faces_away") << entry.path();
    EXPECT_GE(largest["seconds"].get<double>(), 0.0) << entry.path();
    EXPECT_GT(largest["centre_lumen_mm"].get<double>(), 0.0) << entry.path();
    EXPECT_TRUE(largest["centre_potential_mm"].is_number()) << entry.path();
    if (!run["start_region"].is_object())
      continue;
    ++regions;
    const nlohmann::json& region = run["start_region"];
    EXPECT_LE(region["radius_mm"].get<double>(), region["ceiling_mm"].get<double>() + 1e-9);
    EXPECT_LE(region["ceiling_mm"].get<double>(), largest["radius_mm"].get<double>() + 2.0)
        << entry.path();
  }
  EXPECT_EQ(regions, 2);
  options.largest_region_ceiling = false;
  EXPECT_EQ(runExperiment(c, options, out), 2U);
  for (const auto& entry : fs::directory_iterator(out / "runs"))
    EXPECT_TRUE(readJsonFile(entry.path())["largest_region_ceiling"].is_null()) << entry.path();
}

// Aimed at the largest ceiling, every run plans only from the wall within that
// ceiling's radius of its centre (goal triangles reaching into that ball, so a start
// lies at most a triangle past it): paths that meet the wall elsewhere are counted, not
// reported. On the phantom that wall is across the mediastinum from the targets, and
// no plan reached it in 300 iterations, nor in 3000 (on Med-RAD: BENCHMARKS.md, "Aimed
// at the largest ceiling"). The aim is part of the setup: the records made without it
// run again.
TEST(Experiment, AimedAtTheLargestCeilingOnlyPlansFromAboutItsCentreCount) {
  testing::TempDir dir("experiment-aim-largest-ceiling");
  const CaseFile c = phantomCaseIn(dir);
  ExperimentOptions options = twoTargetsOneRunEach();
  options.largest_region_ceiling = true;
  const fs::path out = dir / "experiment";
  const auto ras = [](const nlohmann::json& a) {
    return Eigen::Vector3d(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
  };
  // How far past the ceiling's circle (and a triangle) a run's best start lies.
  const auto past_the_circle = [&](const nlohmann::json& run) {
    const nlohmann::json& largest = run["largest_region_ceiling"];
    return (ras(run["best_start_ras"]) - ras(largest["centre_ras"])).norm() -
           largest["radius_mm"].get<double>() - 2.0;
  };
  EXPECT_EQ(runExperiment(c, options, out), 2U);
  int outside_unaimed = 0;
  for (const auto& entry : fs::directory_iterator(out / "runs")) {
    const nlohmann::json run = readJsonFile(entry.path());
    EXPECT_EQ(run["largest_region_ceiling"]["aimed_triangles"], 0) << entry.path();
    EXPECT_EQ(run["skipped_plans"], 0) << entry.path();
    ASSERT_TRUE(run["best_start_ras"].is_array()) << entry.path();
    if (past_the_circle(run) > 0.0)
      ++outside_unaimed;
  }
  EXPECT_GT(outside_unaimed, 0) << "unaimed, a best start lies elsewhere: the test can tell";
  options.aim_at_largest_ceiling = true;
  EXPECT_EQ(runExperiment(c, options, out), 2U) << "the records without the aim run again";
  EXPECT_EQ(runExperiment(c, options, out), 0U);
  long off_the_aim = 0;
  for (const auto& entry : fs::directory_iterator(out / "runs")) {
    const nlohmann::json run = readJsonFile(entry.path());
    ASSERT_GT(run["largest_region_ceiling"]["aimed_triangles"].get<int>(), 0) << entry.path();
    off_the_aim += run["skipped_plans"].get<long>();
    if (run["best_start_ras"].is_array())
      EXPECT_LE(past_the_circle(run), 0.0) << entry.path();
    else
      EXPECT_EQ(run["best_radius_mm"], 0.0) << entry.path();
  }
  EXPECT_GT(off_the_aim, 0) << "paths toward the aimed wall met the wall elsewhere";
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
  EXPECT_FALSE(variants[0].direct_connections.has_value()) << "unset: the case's";
}

TEST(Experiment, AVariantMayNameItsConnections) {
  const auto variants = parseExperimentVariants(
      "rrt-funnel-uniform-tree,rrt-funnel-direct,aorrt-funnel-potential-direct");
  ASSERT_EQ(variants.size(), 3U);
  EXPECT_EQ(variants[0].goal_sampling, GoalSampling::Uniform);
  EXPECT_EQ(variants[0].direct_connections, false);
  EXPECT_FALSE(variants[1].goal_sampling.has_value());
  EXPECT_EQ(variants[1].direct_connections, true);
  EXPECT_EQ(variants[2].planner, PlannerKind::AoRrt);
  EXPECT_EQ(variants[2].goal_sampling, GoalSampling::Potential);
  EXPECT_EQ(variants[2].direct_connections, true);
  const auto ao = parseExperimentVariants("ao-rrt-funnel-tree,ao-rrt-funnel-potential-direct");
  EXPECT_EQ(ao[0].planner, PlannerKind::AoRrt);
  EXPECT_EQ(ao[0].direct_connections, false);
  EXPECT_EQ(ao[1].goal_sampling, GoalSampling::Potential);
  EXPECT_EQ(ao[1].direct_connections, true);
  // Connections come last, once.
  for (const char* bad : {"rrt-funnel-tree-uniform", "rrt-funnel-tree-direct",
                          "rrt-funnel-direct-tree", "rrt-funnel-direct-uniform",
                          "rrt-funnel-uniform-potential", "rrt-funnel-uniform-direct-tree"})
    testing::expectInputError([&] { parseExperimentVariants(bad); }, {"--variants", bad});
  testing::expectInputError(
      [] { parseExperimentVariants("rrt-funnel-drect"); },
      {"--variants", "rrt-funnel-drect", "'drect'", "uniform or potential", "direct or tree"});
  testing::expectInputError([] { parseExperimentVariants("rrt-funnel-bogus-direct"); },
                            {"--variants", "'bogus'"});
}

// Issue 17: the K-th of N parts of the grid, each in its own folder, merged, are the
// unsharded experiment; with an iteration limit runs.csv is the same byte for byte.
TEST(Experiment, ShardsMergedAreTheUnshardedExperimentByteForByte) {
  testing::TempDir dir("experiment-shards");
  const CaseFile c = phantomCaseIn(dir);
  ExperimentOptions options;
  options.random_targets = 2;
  options.runs = 2;
  options.max_iterations = 1500;
  options.time_points = 4;
  options.variants = parseExperimentVariants("rrt-funnel,aorrt-funnel-potential");
  const fs::path whole = dir / "whole";
  EXPECT_EQ(runExperiment(c, options, whole), 8U);

  std::vector<fs::path> shards;
  std::size_t ran = 0;
  for (int k = 1; k <= 3; ++k) {
    ExperimentOptions part = options;
    part.shard = {k, 3};
    shards.push_back(dir / ("shard-" + std::to_string(k)));
    ran += runExperiment(c, part, shards.back());
    EXPECT_TRUE(fs::exists(shards.back() / "experiment.json"));
    EXPECT_FALSE(fs::exists(shards.back() / "runs.csv")) << "a shard summarises nothing";
  }
  EXPECT_EQ(ran, 8U) << "the shards are disjoint and cover the grid";

  const fs::path merged = dir / "merged";
  EXPECT_EQ(mergeExperiments({shards[2], shards[0], shards[1]}, merged), 8U);
  const std::string runs_csv = testing::readBytes(whole / "runs.csv");
  EXPECT_EQ(runs_csv.substr(0, runs_csv.find('\n')), "variant,target,run,iteration,best_r_mm");
  EXPECT_NE(runs_csv.find(",1500,"), std::string::npos) << "the grid ends at the limit";
  EXPECT_EQ(testing::readBytes(merged / "runs.csv"), runs_csv);
  EXPECT_EQ(testing::readBytes(merged / "experiment.json"),
            testing::readBytes(whole / "experiment.json"));
  // summary.csv differs only where time is measured (first plan, plans per second).
  const auto a = readCsv(whole / "summary.csv");
  const auto b = readCsv(merged / "summary.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t col : {0U, 1U, 2U, 3U, 4U, 5U, 6U, 9U, 10U, 11U, 12U})
      EXPECT_EQ(a[i][col], b[i][col]) << "row " << i << " column " << col;
  EXPECT_NE(testing::readBytes(merged / "summary.md").find("runs of 1500 iterations"),
            std::string::npos);
  // The merged folder is an ordinary experiment: running it again has nothing to do.
  EXPECT_EQ(runExperiment(c, options, merged), 0U);

  testing::expectInputError(
      [&] {
        mergeExperiments({shards[0], shards[1]}, dir / "m1");
      },
      {"shard 3/3 is missing"});
  testing::expectInputError(
      [&] {
        mergeExperiments({shards[0], shards[1], shards[2], shards[1]}, dir / "m2");
      },
      {"shard-2", "shard 2/3 is given twice"});
  ExperimentOptions other = options;
  other.runs = 1;
  other.shard = {3, 3};
  runExperiment(c, other, dir / "other");
  testing::expectInputError(
      [&] {
        mergeExperiments({shards[0], shards[1], dir / "other"}, dir / "m3");
      },
      {"other", "experiment.json: runs differs from", "shards of one experiment only"});
  testing::expectInputError([&] { mergeExperiments({dir / "phantom"}, dir / "m4"); },
                            {"phantom", "experiment.json: missing"});
  fs::remove(fs::directory_iterator(shards[1] / "runs")->path());
  testing::expectInputError([&] { mergeExperiments(shards, dir / "m5"); },
                            {"shard-2", "not a finished run of shard 2/3", "resumes"});
}

TEST(Experiment, ResumeAndMergeKeepOnlyRecordsOfTheSameSetup) {
  testing::TempDir dir("experiment-setup");
  const CaseFile c = phantomCaseIn(dir);
  ExperimentOptions options;
  options.random_targets = 1;
  options.runs = 2;
  options.max_iterations = 300;
  options.time_points = 3;
  options.variants = parseExperimentVariants("rrt-funnel");
  const fs::path out = dir / "experiment";
  ASSERT_EQ(runExperiment(c, options, out), 2U);
  const nlohmann::json manifest = readJsonFile(out / "experiment.json");
  ASSERT_TRUE(manifest.contains("setup_key"));
  EXPECT_TRUE(manifest["setup"]["planning"].contains("goal_bias")) << manifest["setup"].dump();
  EXPECT_FALSE(manifest["setup"]["planning"].contains("budget_s")) << "the experiment's own";
  EXPECT_EQ(manifest["setup"]["anatomy_key"].get<std::string>().size(), 64U);
  for (const auto& entry : fs::directory_iterator(out / "runs"))
    EXPECT_EQ(readJsonFile(entry.path())["setup_key"], manifest["setup_key"]);

  // Another planning option, seed or needle: every run is another experiment's, redone.
  std::vector<std::string> notes;
  const ExperimentNote note = [&](const std::string& m) { notes.push_back(m); };
  CaseFile other_planning = c;
  other_planning.planner["goal_bias"] = "0.35";
  EXPECT_EQ(runExperiment(other_planning, options, out, {}, note), 2U);
  ASSERT_EQ(notes.size(), 1U);
  EXPECT_NE(notes[0].find("2 runs in"), std::string::npos) << notes[0];
  EXPECT_NE(readJsonFile(out / "experiment.json")["setup_key"], manifest["setup_key"]);
  ExperimentOptions other_seed = options;
  other_seed.seed = 2;
  EXPECT_EQ(runExperiment(other_planning, other_seed, out), 2U);
  CaseFile other_needle = other_planning;
  other_needle.needle.min_radius_mm += 10.0;
  EXPECT_EQ(runExperiment(other_needle, other_seed, out), 2U);
  EXPECT_EQ(runExperiment(other_needle, other_seed, out), 0U) << "now the same setup";

  // A damaged record is redone by a run and named by merge, never a JSON exception.
  const fs::path record =
      *std::find_if(fs::directory_iterator(out / "runs"), fs::directory_iterator{},
                    [](const fs::directory_entry& e) { return e.path().extension() == ".json"; });
  nlohmann::json damaged = readJsonFile(record);
  damaged["history"] = {{0.1, "wide"}};
  testing::writeFile(record, damaged.dump());
  testing::expectInputError([&] { mergeExperiments({out}, dir / "merged"); },
                            {record.string(), "damaged (history: a point is not", "resumes"});
  EXPECT_FALSE(fs::exists(dir / "merged"));
  EXPECT_EQ(runExperiment(other_needle, other_seed, out), 1U);
  for (const char* bad : {"[1, 2]", "{\"format\": "}) {
    testing::writeFile(record, bad);
    testing::expectInputError([&] { mergeExperiments({out}, dir / "merged"); },
                              {record.string(), "damaged"});
  }
  EXPECT_EQ(runExperiment(other_needle, other_seed, out), 1U);
  // Every field the summaries read, damaged or removed one at a time, is named.
  const nlohmann::json good = readJsonFile(record);
  for (const char* field :
       {"variant", "target", "best_radius_mm", "seconds", "budget_s", "plans_found",
        "max_iterations", "seed", "first_plan_seconds", "ceiling_mm", "history", "setup_key",
        "best_plan_straight", "heading_radius_mm"}) {
    SCOPED_TRACE(field);
    nlohmann::json broken = good;
    broken[field] = nlohmann::json::array({"x"});
    testing::writeFile(record, broken.dump());
    testing::expectInputError([&] { mergeExperiments({out}, dir / "merged"); },
                              {record.string(), std::string("damaged (") + field + ":"});
    // Optional: records of earlier versions lack them.
    const std::set<std::string> optional = {"ceiling_mm", "setup_key", "best_plan_straight",
                                            "heading_radius_mm"};
    if (optional.count(field) == 0) {
      broken.erase(field);
      testing::writeFile(record, broken.dump());
      testing::expectInputError([&] { mergeExperiments({out}, dir / "merged"); },
                                {record.string(), std::string("damaged (") + field + ":"});
    }
  }
  // A whole record of another setup, seed or target position: refused by merge.
  for (const auto& [field, value, problem] :
       {std::make_tuple("setup_key", nlohmann::json(std::string(64, '0')),
                        "made with another setup"),
        std::make_tuple("seed", nlohmann::json(12345U), "of another variant, target"),
        std::make_tuple("target_ras", nlohmann::json::array({1.0, 2.0, 3.0}), "of another")}) {
    nlohmann::json other = good;
    other[field] = value;
    testing::writeFile(record, other.dump());
    testing::expectInputError([&] { mergeExperiments({out}, dir / "merged"); },
                              {record.string(), problem});
  }
  // A record of an earlier bullseye (no setup key) is redone with a note.
  nlohmann::json earlier = good;
  earlier.erase("setup_key");
  testing::writeFile(record, earlier.dump());
  notes.clear();
  EXPECT_EQ(runExperiment(other_needle, other_seed, out, {}, note), 1U);
  ASSERT_EQ(notes.size(), 1U);
  EXPECT_NE(notes[0].find("by an earlier bullseye"), std::string::npos) << notes[0];
  EXPECT_EQ(mergeExperiments({out}, dir / "merged"), 2U);

  // A manifest's variants are named as the file's, not as the flag's.
  nlohmann::json bad_manifest = readJsonFile(out / "experiment.json");
  bad_manifest["variants"] = {"rrt-magic"};
  testing::writeFile(out / "experiment.json", bad_manifest.dump());
  testing::expectInputError([&] { mergeExperiments({out}, dir / "merged-2"); },
                            {"experiment.json: variants:", "magic"});
  bad_manifest["variants"] = {"rrt-funnel,rrt-sampling"};
  testing::writeFile(out / "experiment.json", bad_manifest.dump());
  testing::expectInputError([&] { mergeExperiments({out}, dir / "merged-2"); },
                            {"experiment.json: variants:"});
  // An edited setup no longer matches its key.
  bad_manifest = readJsonFile(dir / "merged" / "experiment.json");
  bad_manifest["setup"]["safety_margin_mm"] =
      bad_manifest["setup"]["safety_margin_mm"].get<double>() + 0.5;
  testing::writeFile(out / "experiment.json", bad_manifest.dump());
  testing::expectInputError([&] { mergeExperiments({out}, dir / "merged-2"); },
                            {"experiment.json: setup_key:"});
  bad_manifest["version"] = 1;
  testing::writeFile(out / "experiment.json", bad_manifest.dump());
  testing::expectInputError([&] { mergeExperiments({out}, dir / "merged-2"); },
                            {"experiment.json: version: 1", "run the shard again"});
}

TEST(Experiment, ABadShardIsAnInputError) {
  EXPECT_EQ(parseExperimentShard("2/4").index, 2);
  EXPECT_EQ(parseExperimentShard("2/4").count, 4);
  for (const char* bad : {"0/2", "3/2", "2", "a/b", "1/0", "1/20000", "-1/2", "1/2/3"})
    testing::expectInputError([&] { parseExperimentShard(bad); }, {"--shard", bad});
}

}  // namespace
}  // namespace bullseye::pipeline
