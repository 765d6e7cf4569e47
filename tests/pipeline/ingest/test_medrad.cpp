// Med-RAD Patients 1-3 (real anatomy, not in the repository): skipped when absent.
#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "env/distance_field.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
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
  std::size_t plannable = 0;
  for (const Target& t : env.targets) {
    // Under the cube obstacle model a nodule may abut a vessel's cells (Patient 2's
    // centroid is 0.15 mm from one): it is then kept, with the reason, not planned.
    EXPECT_EQ(env.environment.isFree(t.ras), t.unplannable_reason.empty()) << t.name;
    plannable += t.unplannable_reason.empty() ? 1 : 0;
  }
  EXPECT_GE(plannable, 1u);
  // The nodule centroid and target.txt agree within a nodule radius (Patient 2's
  // nodule is large: 3.8 mm between them).
  EXPECT_LT((env.targets.front().ras - env.targets.back().ras).norm(), 6.0);
  for (const StageRecord& s : env.stages)
    std::cout << "  " << s.name << ": " << s.seconds << " s, peak " << s.peak_rss_mb << " MiB\n";
}

// The distance field the planner and the funnel read never overstates the exact
// distance to the nearest obstacle voxel centre (the k-d tree verify uses), at
// points where decisions are made: off the airway wall, 0-4 mm into the parenchyma.
TEST(MedRadClearance, FieldIsALowerBoundOfTheExactDistance) {
  const fs::path case_file = testing::medradCase(1);
  if (case_file.empty())
    GTEST_SKIP() << "Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)";
  // The voxel centres: the cube model shifts both fields by the same half diagonal,
  // and its own bound is tested in tests/env/test_voxel_cube_clearance.cpp.
  CaseFile c = loadCaseFile(case_file);
  c.obstacles.voxel_model = VoxelModel::Centre;
  const BuiltEnvironment field = buildEnvironment(c);
  EnvironmentBuildOptions exact_options;
  exact_options.clearance = ClearanceKind::KdTree;
  const BuiltEnvironment exact = buildEnvironment(c, exact_options);
  const TriangleMesh& mesh = field.environment.surface->mesh();
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, mesh.triangleCount() - 1);
  std::uniform_real_distribution<double> depth(0.0, 4.0);
  double worst_over = -1.0;
  double worst_under = 0.0;
  int near = 0;
  for (int n = 0; n < 20000; ++n) {
    const std::size_t t = pick(rng);
    const Eigen::Vector3d p =
        mesh.centroid(t) + depth(rng) * field.environment.surface->normal(static_cast<int>(t));
    const double e = exact.environment.clearance->clearance(p);
    const double f = field.environment.clearance->clearance(p);
    worst_over = std::max(worst_over, f - e);
    if (e < 3.0) {
      ++near;
      worst_under = std::max(worst_under, e - f);
    }
  }
  std::cout << "  field - exact: max " << worst_over << " mm; below 3 mm at most " << worst_under
            << " mm under (" << near << " points)\n";
  EXPECT_GT(near, 1000);
  EXPECT_LE(worst_over, 1e-5);
  EXPECT_LE(worst_under, DistanceFieldClearance::kExactRefinementErrorMm + 0.03);
}

INSTANTIATE_TEST_SUITE_P(Patients, MedRad, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
