#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/phantom.hpp"
#include "jobs/planning_job.hpp"
#include "outputs/case_outputs.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

// The one sequence plan and demo share, on the phantom planned with an iteration budget.
TEST(CaseOutputs, AreWrittenOnceWithTheFinalFoldersPaths) {
  testing::TempDir dir("case-outputs");
  writePhantom(generatePhantom({}), dir.path() / "phantom", PhantomOptions{});
  const CaseFile case_file = loadCaseFile(dir.path() / "phantom" / "case.yaml");
  const BuiltEnvironment built = buildEnvironment(case_file);
  PlanJobOptions planning;
  planning.budget_s = 600.0;
  planning.max_iterations = 800;
  planning.seed = 5;
  planning.threads = 2;
  const auto outcomes = planTargets(built, planning);
  const fs::path folder = dir.path() / "outputs";
  fs::create_directories(folder);
  CaseOutputOptions o;
  o.render = false;  // the views have their own tests; no GL context needed here
  o.staging_dir = fs::absolute(dir.path());
  o.final_dir = "/final/place";
  std::vector<std::string> steps;
  // The copy of the environment it takes lets go of the distance field and the
  // structure masks before the views and the report.
  const long clearance_holders = built.environment.clearance.use_count();
  const long structure_holders = built.structures.use_count();
  o.on_step = [&](const std::string& step) {
    steps.push_back(step);
    EXPECT_EQ(built.environment.clearance.use_count(), clearance_holders) << step;
    EXPECT_EQ(built.structures.use_count(), structure_holders) << step;
  };
  const CaseOutputSummary written =
      writeCaseOutputs(folder, case_file, built, planning, outcomes, o);
  EXPECT_EQ(steps, std::vector<std::string>{"report"});
  EXPECT_FALSE(written.rendered);
  EXPECT_GT(written.export_files, 0U);
  int planned = 0;
  for (const TargetOutcome& outcome : outcomes)
    planned += outcome.search.best_plan ? 1 : 0;
  EXPECT_EQ(written.unplanned, static_cast<int>(outcomes.size()) - planned);
  std::size_t plan_files = 0;
  for (const auto& entry : fs::directory_iterator(folder / "plans"))
    plan_files += entry.path().extension() == ".json" ? 1 : 0;
  EXPECT_EQ(plan_files, static_cast<std::size_t>(planned));
  EXPECT_TRUE(fs::is_regular_file(folder / "report.html"));
  EXPECT_FALSE(fs::exists(folder / "renders"));

  std::ifstream in(folder / "results.json");
  const nlohmann::json on_disk = nlohmann::json::parse(in);
  EXPECT_EQ(on_disk, written.results);
  const std::string text = on_disk.dump();
  EXPECT_EQ(text.find(o.staging_dir.string()), std::string::npos)
      << "a path still names the staging folder";
  EXPECT_NE(text.find("/final/place/phantom/case.yaml"), std::string::npos);
}

}  // namespace
}  // namespace bullseye::pipeline
