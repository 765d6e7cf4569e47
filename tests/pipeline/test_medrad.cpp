// Med-RAD Patients 1-3 (real anatomy, not in the repository): skipped when absent.
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "case_file.hpp"
#include "environment_builder.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

class MedRad : public ::testing::TestWithParam<int> {};

TEST_P(MedRad, LoadsWithSurfaceAndFreeNoduleTarget) {
  const fs::path case_file = testing::medradCase(GetParam());
  if (case_file.empty())
    GTEST_SKIP() << "Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)";
  const CaseFile c = loadCaseFile(case_file);
  const BuiltEnvironment env = buildEnvironment(c);
  EXPECT_GT(env.surface.triangles, 10000u);
  EXPECT_GT(env.surface.outward_fraction, 0.95);
  ASSERT_GE(env.targets.size(), 2u);  // the nodule component(s) and target.txt
  for (const Target& t : env.targets) {
    EXPECT_TRUE(env.environment.isFree(t.ras)) << t.name;
  }
  // The nodule centroid and target.txt agree within a nodule radius (Patient 2's
  // nodule is large: 3.8 mm between them).
  EXPECT_LT((env.targets.front().ras - env.targets.back().ras).norm(), 6.0);
  for (const StageRecord& s : env.stages)
    std::cout << "  " << s.name << ": " << s.seconds << " s, peak " << s.peak_rss_mb << " MiB\n";
}

INSTANTIATE_TEST_SUITE_P(Patients, MedRad, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
