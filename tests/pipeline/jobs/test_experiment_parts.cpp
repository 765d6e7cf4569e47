// The experiment's parts on their own, without a case or a search: the grid and its
// shards, one run's record, the summaries of known records, the manifest.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/plan_json.hpp"
#include "jobs/experiment.hpp"
#include "jobs/experiment_grid.hpp"
#include "jobs/experiment_merge.hpp"
#include "jobs/experiment_records.hpp"
#include "jobs/experiment_summary.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline::experiment_detail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

ExperimentOptions gridOptions(const std::string& variants, int runs) {
  ExperimentOptions options;
  options.variants = parseExperimentVariants(variants);
  options.runs = runs;
  return options;
}

std::tuple<std::size_t, std::size_t, int> cell(const Job& j) {
  return {j.variant, j.target, j.run};
}

TEST(ExperimentGrid, EveryJobIsEachCellOnceInVariantTargetRunOrder) {
  const ExperimentOptions options = gridOptions("rrt-funnel,rrt-sampling", 3);
  const std::vector<Job> jobs = everyJob(options, 2);
  ASSERT_EQ(jobs.size(), 2U * 2U * 3U);
  // The order is what ExperimentShard's "job j" counts in: a shard and the merge rely on it.
  EXPECT_EQ(cell(jobs[0]), std::make_tuple(0U, 0U, 0));
  EXPECT_EQ(cell(jobs[1]), std::make_tuple(0U, 0U, 1));
  EXPECT_EQ(cell(jobs[3]), std::make_tuple(0U, 1U, 0));
  EXPECT_EQ(cell(jobs[6]), std::make_tuple(1U, 0U, 0));
  EXPECT_EQ(cell(jobs[11]), std::make_tuple(1U, 1U, 2));
  std::set<std::tuple<std::size_t, std::size_t, int>> cells;
  for (const Job& j : jobs)
    cells.insert(cell(j));
  EXPECT_EQ(cells.size(), jobs.size());
  EXPECT_TRUE(everyJob(options, 0).empty());
}

TEST(ExperimentGrid, ShardsPartitionTheGrid) {
  const std::vector<Job> jobs = everyJob(gridOptions("rrt-funnel,rrt-sampling,aorrt-funnel", 4), 5);
  for (int count : {1, 2, 3, 7, 60, 61, 100}) {
    SCOPED_TRACE(count);
    std::map<std::tuple<std::size_t, std::size_t, int>, int> seen;
    std::size_t smallest = jobs.size();
    std::size_t largest = 0;
    for (int index = 1; index <= count; ++index) {
      const std::vector<Job> mine = shardJobs(jobs, {index, count});
      smallest = std::min(smallest, mine.size());
      largest = std::max(largest, mine.size());
      for (const Job& j : mine)
        ++seen[cell(j)];
    }
    EXPECT_EQ(seen.size(), jobs.size()) << "every job in some shard";
    for (const auto& [c, times] : seen)
      EXPECT_EQ(times, 1) << "a job in more than one shard";
    EXPECT_LE(largest - smallest, 1U) << "interleaved: shards differ by one job at most";
  }
  // Job j of the grid belongs to part j mod N + 1 (experiment.hpp).
  for (std::size_t j = 0; j < jobs.size(); ++j)
    EXPECT_EQ(shardOf(j, 4), static_cast<int>(j % 4) + 1);
  const std::vector<Job> second = shardJobs(jobs, {2, 4});
  ASSERT_FALSE(second.empty());
  EXPECT_EQ(cell(second[0]), cell(jobs[1]));
  EXPECT_EQ(cell(second[1]), cell(jobs[5]));
}

TEST(ExperimentGrid, RunSeedsAreCommonToVariantsAndDifferAcrossRunsAndTargets) {
  std::set<std::uint64_t> seeds;
  for (std::size_t t = 0; t < 3; ++t) {
    for (int r = 0; r < 4; ++r) {
      const std::uint64_t seed = runSeed(7, {0, t, r});
      for (std::size_t v = 1; v < 4; ++v)
        EXPECT_EQ(runSeed(7, {v, t, r}), seed) << "variants compared on the same draws";
      seeds.insert(seed);
    }
  }
  EXPECT_EQ(seeds.size(), 3U * 4U) << "each target and run its own stream";
  EXPECT_NE(runSeed(7, {0, 0, 0}), runSeed(8, {0, 0, 0})) << "the experiment's seed counts";
}

TEST(ExperimentGrid, ByIterationWhenAnIterationLimitIsSet) {
  ExperimentOptions options;
  EXPECT_FALSE(byIteration(options));
  options.max_iterations = 500;
  EXPECT_TRUE(byIteration(options));
}

// A whole record as runRecord writes one, with what recordProblem checks.
json recordOf(const std::string& variant, const std::string& target, std::uint64_t seed,
              const std::string& setup_key) {
  return {{"variant", variant},
          {"target", target},
          {"target_ras", json::array({1.0, 2.0, 3.0})},
          {"run", 0},
          {"seed", seed},
          {"setup_key", setup_key},
          {"budget_s", 1.0},
          {"max_iterations", 0},
          {"plans_found", 3},
          {"first_plan_seconds", 0.25},
          {"seconds", 1.0},
          {"best_radius_mm", 2.5},
          {"ceiling_mm", 5.0},
          {"best_plan_straight", false},
          {"heading_radius_mm", json::array({json::array({2.0, 1.5})})},
          {"history", json::array({json::array({0.25, 2.5, 40})})}};
}

TEST(ExperimentRecords, RecordProblemNamesWhyARecordCannotStandForItsRun) {
  testing::TempDir dir("experiment-records");
  const std::string key(64, 'a');
  const ExpectedRecord expected{"rrt-funnel", "t1", json::array({1.0, 2.0, 3.0}), 42, key};
  const fs::path file = dir / "record.json";
  EXPECT_EQ(recordProblem(file, expected), "missing");

  const json good = recordOf("rrt-funnel", "t1", 42, key);
  testing::writeFile(file, good.dump() + "\n");
  EXPECT_EQ(recordProblem(file, expected), "");

  const std::string text = good.dump();
  testing::writeFile(file, text.substr(0, text.size() / 2));
  EXPECT_EQ(recordProblem(file, expected).rfind("damaged (", 0), 0U) << "a truncated file";

  const auto problemWith = [&](const char* field, const json& value) {
    json other = good;
    other[field] = value;
    testing::writeFile(file, other.dump());
    return recordProblem(file, expected);
  };
  EXPECT_EQ(problemWith("seed", 43U), "of another variant, target, target position or seed");
  EXPECT_EQ(problemWith("variant", "rrt-sampling"),
            "of another variant, target, target position or seed");
  EXPECT_EQ(problemWith("target_ras", json::array({1.0, 2.0, 4.0})),
            "of another variant, target, target position or seed");
  EXPECT_EQ(problemWith("setup_key", std::string(64, 'b')).rfind("made with another setup", 0), 0U);
  EXPECT_EQ(problemWith("seed", -1), "damaged (seed: missing or not an unsigned integer)");
  EXPECT_EQ(problemWith("history", json::array({json::array({0.1, 2.0})})),
            "damaged (history: a point is not [seconds, R, iteration])");
  json earlier = good;
  earlier.erase("setup_key");
  testing::writeFile(file, earlier.dump());
  EXPECT_EQ(recordProblem(file, expected), "made by an earlier bullseye (no setup key)");
}

TEST(ExperimentRecords, PendingJobsAreThoseWithoutAStandingRecord) {
  testing::TempDir dir("experiment-pending");
  const ExperimentOptions options = gridOptions("rrt-funnel", 3);
  Target target;
  target.name = "t1";
  target.ras = Eigen::Vector3d(1.0, 2.0, 3.0);
  const std::vector<Target> targets = {target};
  const RunFiles files = runFilesIn(dir.path(), options, targets);
  EXPECT_EQ(files.of({0, 0, 2}), dir.path() / "runs" / "rrt-funnel__t1__2.json");
  fs::create_directories(files.dir);
  const std::string key(64, 'a');
  const std::vector<Job> jobs = everyJob(options, 1);
  // Run 0 finished; run 1 is another seed's; run 2 never ran.
  testing::writeFile(files.of(jobs[0]),
                     recordOf("rrt-funnel", "t1", runSeed(options.seed, jobs[0]), key).dump());
  testing::writeFile(files.of(jobs[1]),
                     recordOf("rrt-funnel", "t1", runSeed(options.seed, jobs[0]), key).dump());
  const PendingJobs pending = pendingJobs(jobs, files, options, targets, key);
  ASSERT_EQ(pending.jobs.size(), 2U);
  EXPECT_EQ(pending.jobs[0].run, 1);
  EXPECT_EQ(pending.jobs[1].run, 2);
  EXPECT_EQ(pending.of_another_setup, 1U) << "a missing record is not another setup's";
  EXPECT_EQ(pendingJobs(jobs, files, options, targets, std::string(64, 'b')).jobs.size(), 3U);
}

TEST(ExperimentRecords, OnlyBullseyesOwnPartialRecordsAreRemoved) {
  testing::TempDir dir("experiment-partial");
  for (const char* name : {".a.json.partial-3", "a.json", ".hidden", "b.json.partial-1"})
    testing::writeFile(dir / name, "{}");
  removePartialRecords(dir.path());
  EXPECT_FALSE(fs::exists(dir / ".a.json.partial-3"));
  for (const char* kept : {"a.json", ".hidden", "b.json.partial-1"})
    EXPECT_TRUE(fs::exists(dir / kept)) << kept;
}

TEST(ExperimentRecords, TheSetupKeyIsADigestOfTheWholeSetup) {
  const json setup = {{"anatomy_key", "x"}, {"safety_margin_mm", 1.0}};
  json other = setup;
  other["safety_margin_mm"] = 1.5;
  EXPECT_EQ(setupKey(setup).size(), 64U);
  EXPECT_EQ(setupKey(setup), setupKey(json::parse(setup.dump())));
  EXPECT_NE(setupKey(setup), setupKey(other));
}

TEST(ExperimentSummary, SmallStatistics) {
  EXPECT_EQ(mean({}), 0.0);
  EXPECT_DOUBLE_EQ(mean({1.0, 2.0, 6.0}), 3.0);
  EXPECT_EQ(sd({4.0}), 0.0);
  EXPECT_DOUBLE_EQ(sd({2.0, 4.0, 6.0}), 2.0) << "the sample sd, n - 1";
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(fixed(1.23456), "1.23");
  EXPECT_EQ(fixed(1.23456, 4), "1.2346");
  EXPECT_EQ(fixed(2.0, 0), "2");
}

// One record of a hand-made experiment: what the summaries read of it.
json summaryRecord(const std::string& variant, const std::string& target, double r, long plans,
                   double seconds, const json& first_plan, const json& clearance, bool straight,
                   const json& heading, const json& history) {
  json record = recordOf(variant, target, 1, std::string(64, 'a'));
  record["best_radius_mm"] = r;
  record["plans_found"] = plans;
  record["seconds"] = seconds;
  record["first_plan_seconds"] = first_plan;
  record["best_start_clearance_mm"] = clearance;
  record["best_start_lumen_mm"] = nullptr;
  record["best_plan_straight"] = straight;
  record["heading_radius_mm"] = heading;
  record["history"] = history;
  return record;
}

TEST(ExperimentSummary, KnownRecordsGiveHandComputedSummaries) {
  testing::TempDir dir("experiment-summary");
  ExperimentOptions options = gridOptions("rrt-funnel,rrt-sampling", 2);
  options.max_iterations = 100;
  options.time_points = 3;  // iterations 0, 50, 100
  const RunFiles files = runFiles(dir.path(), {"rrt-funnel", "rrt-sampling"}, {"A", "B"});
  fs::create_directories(files.dir);
  const json none = json::array();
  const auto write = [&](const Job& j, json record) {
    record["run"] = j.run;
    testing::writeFile(files.of(j), record.dump());
  };
  // rrt-funnel: A's runs end at R 2 and 4, B's at 1 and 0 (no plan).
  // A's first run kept a start region: R* 3, R*(2 deg) 1.5, U* twice U's area.
  json with_region = summaryRecord("rrt-funnel", "A", 2.0, 10, 2.0, 0.5, 1.0, true, {{2.0, 1.0}},
                                   {{0.1, 1.0, 10}, {0.5, 2.0, 60}});
  with_region["start_region"] = {{"radius_mm", 3.0},
                                 {"area_mm2", 20.0},
                                 {"best_plan_area_mm2", 10.0},
                                 {"plans", 3},
                                 {"candidates", 8},
                                 {"seconds", 0.2},
                                 {"updates", 0},
                                 {"heading_radius_mm", {{2.0, 1.5}}}};
  write({0, 0, 0}, with_region);
  write({0, 0, 1}, summaryRecord("rrt-funnel", "A", 4.0, 20, 2.0, 1.5, 2.0, false, {{2.0, 3.0}},
                                 {{1.5, 4.0, 50}}));
  write({0, 1, 0},
        summaryRecord("rrt-funnel", "B", 1.0, 4, 1.0, 0.25, 3.0, false, none, {{0.25, 1.0, 5}}));
  write({0, 1, 1},
        summaryRecord("rrt-funnel", "B", 0.0, 0, 1.0, nullptr, nullptr, false, none, none));
  // rrt-sampling: every run R 0.5 from its first iteration, without a ceiling.
  for (std::size_t t = 0; t < 2; ++t) {
    for (int r = 0; r < 2; ++r) {
      json record = summaryRecord("rrt-sampling", t == 0 ? "A" : "B", 0.5, 1, 1.0, 1.0, nullptr,
                                  false, none, {{1.0, 0.5, 0}});
      record.erase("ceiling_mm");
      write({1, t, r}, record);
    }
  }
  const ExperimentSummaries s = summarizeRuns("case-x", 2, options, 2.0, files);

  std::istringstream csv(s.summary_csv);
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);)
    lines.push_back(line);
  ASSERT_EQ(lines.size(), 3U) << s.summary_csv;
  // Per-target means 3 and 0.5: mean 1.75, sd 2.5 / sqrt 2; their runs' sds sqrt 2 and
  // sqrt 0.5 average 1.0607. 3 of 4 runs found plans, first after 0.5, 1.5, 0.25 s
  // (median 0.5); plans per second 5, 10, 4, 0; start clearances 1, 2, 3; 2 of 4 reach
  // 2 mm; R / ceiling (5 mm) 0.4, 0.8, 0.2, 0; one best plan straight; R(2 deg) 1 and 3
  // over 4 runs. R*: 3 for A's first run, R itself for the runs without a region (4, 1,
  // and 0 without a plan): per-target means 3.5 and 0.5, 2 of 4 reach 2 mm; R*(2 deg)
  // 1.5 and R(2 deg) 3 over 4 runs; U* / U 2; the region took 0.2 s from 3 plans.
  EXPECT_EQ(lines[1],
            "rrt-funnel,2,2,1.7500,1.7678,1.0607,0.750,0.5000,4.75,2.0000,nan,0.500,0.3500,0.250,"
            "2.0=1.0000,2.0000,0.500,2.0=1.1250,2.000,0.200,3.0");
  EXPECT_EQ(lines[2],
            "rrt-sampling,2,2,0.5000,0.0000,0.0000,1.000,1.0000,1.00,0.0000,nan,0.000,0.0000,0.000,"
            "n/a,0.5000,0.000,n/a,n/a,n/a,n/a");

  // runs.csv: before any point of the history, R 0; the last point is the run's result.
  std::istringstream runs(s.runs_csv);
  std::string header, first, second, third;
  std::getline(runs, header);
  std::getline(runs, first);
  std::getline(runs, second);
  std::getline(runs, third);
  EXPECT_EQ(header, "variant,target,run,iteration,best_r_mm");
  EXPECT_EQ(first, "rrt-funnel,A,0,0,0.0000");
  EXPECT_EQ(second, "rrt-funnel,A,0,50,1.0000");
  EXPECT_EQ(third, "rrt-funnel,A,0,100,2.0000");
  EXPECT_EQ(std::count(s.runs_csv.begin(), s.runs_csv.end(), '\n'), 1 + 2 * 2 * 2 * 3);

  EXPECT_NE(s.summary_md.find("# Experiment: case-x"), std::string::npos) << s.summary_md;
  EXPECT_NE(s.summary_md.find("mean best R at 100 iterations"), std::string::npos);
  EXPECT_NE(s.summary_md.find("| rrt-funnel | 2 x 2 | 1.75 | 1.77 | 1.06 | 75% | 0.500 |"),
            std::string::npos)
      << s.summary_md;
  EXPECT_NE(s.summary_md.find("2.0 deg: 1.00 |"), std::string::npos) << s.summary_md;
  EXPECT_NE(s.summary_md.find("Funnel / sampling ratio of the mean best R: rrt-funnel / "
                              "rrt-sampling 3.50x;"),
            std::string::npos)
      << s.summary_md;

  // The curves read back from runs.csv: at 100 iterations the runs' R 2, 4, 1, 0.
  writeSummaries(dir.path(), s);
  EXPECT_TRUE(experimentGridIsIterations(dir.path()));
  const std::vector<VariantCurve> curves = readExperimentCurves(dir.path());
  ASSERT_EQ(curves.size(), 2U);
  EXPECT_EQ(curves[0].variant, "rrt-funnel");
  ASSERT_EQ(curves[0].seconds.size(), 3U);
  EXPECT_EQ(curves[0].seconds[2], 100.0);
  EXPECT_DOUBLE_EQ(curves[0].mean_r_mm[2], 1.75);
  EXPECT_NEAR(curves[0].sd_r_mm[2], std::sqrt(8.75 / 3.0), 1e-12);
}

TEST(ExperimentSummary, ARunWithoutAPlanIsNoSuccess) {
  VariantStats stats;
  EXPECT_EQ(stats.successRate(), 0.0);
  addRunStats(stats,
              summaryRecord("v", "A", 0.0, 0, 0.0, nullptr, nullptr, false, json::array(), {}));
  EXPECT_EQ(stats.total, 1);
  EXPECT_EQ(stats.successRate(), 0.0);
  EXPECT_EQ(stats.rates, std::vector<double>{0.0}) << "no time is no division by 0";
  EXPECT_EQ(stats.headingMeans(2, "=", " "), "");
}

TEST(ExperimentMerge, AManifestGivesBackTheOptionsItWasWrittenWith) {
  testing::TempDir dir("experiment-manifest");
  ExperimentOptions options = gridOptions("rrt-funnel-potential,aorrt-sampling-uniform-tree", 4);
  options.random_targets = 2;
  options.target_seed = 9;
  options.budget_s = 2.5;
  options.max_iterations = 700;
  options.seed = 18446744073709551615ULL;  // any 64-bit seed
  options.time_points = 7;
  options.shard = {2, 3};
  Target target;
  target.name = "t1";
  const json setup = {{"anatomy_key", "x"}};
  writeExperimentManifest(dir.path(), experimentManifest("case-x", {target}, 3.0, options, setup));
  const json manifest = readShardManifest(dir.path());
  EXPECT_EQ(manifest["shard"], json({{"index", 2}, {"count", 3}}));
  const ExperimentOptions back = optionsFromManifest(manifest, dir / "experiment.json");
  EXPECT_EQ(back.random_targets, 2);
  EXPECT_EQ(back.target_seed, 9U);
  EXPECT_EQ(back.runs, 4);
  EXPECT_EQ(back.budget_s, 2.5);
  EXPECT_EQ(back.max_iterations, 700);
  EXPECT_EQ(back.seed, options.seed);
  EXPECT_EQ(back.time_points, 7);
  ASSERT_EQ(back.variants.size(), 2U);
  EXPECT_EQ(back.variants[0].name, "rrt-funnel-potential");
  EXPECT_EQ(back.variants[1].direct_connections, false);

  json edited = manifest;
  edited["runs"] = 0;
  testing::writeFile(dir / "experiment.json", edited.dump());
  testing::expectInputError(
      [&] { readShardManifest(dir.path()); },
      {"experiment.json", "runs: missing, of the wrong type or out of range"});
  testing::expectInputError([&] { readShardManifest(dir / "elsewhere"); },
                            {"experiment.json: missing"});
}

}  // namespace
}  // namespace bullseye::pipeline::experiment_detail
