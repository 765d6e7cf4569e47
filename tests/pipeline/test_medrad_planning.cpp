#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "case_file.hpp"
#include "environment_builder.hpp"
#include "planning_job.hpp"
#include "robustness/guarantee_check.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

// Med-RAD: plan each patient's targets briefly and check the guarantee.
fs::path medradDir() {
  if (const char* env = std::getenv("BULLSEYE_MEDRAD_DIR"); env && *env)
    return env;
  return (fs::path(BULLSEYE_SOURCE_DIR) / ".." / "shared" / "data" / "medrad-lungs")
      .lexically_normal();
}

class MedRadPlanning : public ::testing::TestWithParam<int> {};

TEST_P(MedRadPlanning, PlansAndTheGuaranteeHolds) {
  const fs::path dir = medradDir() / ("Patient" + std::to_string(GetParam()));
  if (!fs::exists(dir / "bronchialTree.nii.gz")) {
    GTEST_SKIP() << "Med-RAD data not found at " << dir << " (set BULLSEYE_MEDRAD_DIR)";
  }
  ::setenv("BULLSEYE_MEDRAD_DIR", medradDir().c_str(), 1);
  const CaseFile c = loadCaseFile(fs::path(BULLSEYE_SOURCE_DIR) / "cases" /
                                  ("medrad-patient" + std::to_string(GetParam()) + ".yaml"));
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
    EXPECT_EQ(report.witnessed, report.sampled) << t.target.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Patients, MedRadPlanning, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
