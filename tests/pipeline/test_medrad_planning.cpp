#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "jobs/planning_job.hpp"
#include "pipeline_test_support.hpp"
#include "robustness/guarantee_check.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

class MedRadPlanning : public ::testing::TestWithParam<int> {};

TEST_P(MedRadPlanning, PlansAndTheGuaranteeHolds) {
  const fs::path case_file = testing::medradCase(GetParam());
  if (case_file.empty())
    GTEST_SKIP() << "Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)";
  const CaseFile c = loadCaseFile(case_file);
  EnvironmentBuildOptions exact;
  exact.clearance = ClearanceKind::KdTree;
  const BuiltEnvironment env = buildEnvironment(c);
  const BuiltEnvironment oracle = buildEnvironment(c, exact);
  PlanJobOptions o;
  o.budget_s = 600.0;
  o.max_iterations = 3000;
  o.seed = 2;
  const auto outcomes = planTargets(env, o);
  for (const TargetOutcome& t : outcomes) {
    ASSERT_TRUE(t.search.best_plan) << t.target.name << ": " << toString(t.search.status);
    EXPECT_NO_THROW(t.search.best_plan->validate(env.environment.needle,
                                                 PlanTolerances{1e-6, 1e-6, 1e-6, 1e-6}));
    const GuaranteeReport report = checkGuarantee(
        *t.search.best_plan, t.search.best_evaluation->surface, *oracle.environment.surface,
        *oracle.environment.clearance, oracle.environment.needle, GuaranteeCheckOptions{});
    std::cout << "Patient" << GetParam() << " " << t.target.name
              << ": R = " << t.search.best_radius_mm << " mm, " << t.search.plans_found
              << " plans, witnesses " << report.witnessed << "/" << report.sampled << "\n";
    EXPECT_GT(report.sampled, 0u) << t.target.name << ": no point of U was checked";
    EXPECT_EQ(report.witnessed, report.sampled) << t.target.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Patients, MedRadPlanning, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
