#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#ifdef BULLSEYE_HAVE_NANOFLANN
#include "env/kdtree_clearance.hpp"
#endif
#include "formats/results_document.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/image_io.hpp"
#include "jobs/planning_job.hpp"
#include "jobs/result_check.hpp"
#include "pipeline_test_support.hpp"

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
  std::size_t planned = 0;
  for (const TargetOutcome& t : outcomes) {
    // A target closer to the vessel cells than the needle needs (Patient 2's nodule
    // centroid, 0.15 mm from one) is reported, not planned.
    EXPECT_EQ(env.environment.isFree(t.target.ras), t.target.unplannable_reason.empty())
        << t.target.name;
    if (!t.target.unplannable_reason.empty()) {
      EXPECT_EQ(t.search.status, PlannerStatus::InvalidTarget) << t.target.name;
      EXPECT_FALSE(t.search.best_plan) << t.target.name;
      continue;
    }
    ++planned;
    ASSERT_TRUE(t.search.best_plan) << t.target.name << ": " << toString(t.search.status);
    EXPECT_NO_THROW(t.search.best_plan->validate(env.environment.needle,
                                                 PlanTolerances{1e-6, 1e-6, 1e-6, 1e-6}));
    std::cout << "Patient" << GetParam() << " " << t.target.name
              << ": R = " << t.search.best_radius_mm << " mm, " << t.search.plans_found
              << " plans\n";
  }
  EXPECT_GE(planned, 1u) << "every target of the patient was refused";

  // What `bullseye verify` checks, with its settings, on the results as written: U
  // and R recomputed, witnesses from U and from the whole circle of R and of each
  // R(alpha), against the exact clearance.
  const nlohmann::json results = resultsJson(c, env, o, outcomes);
  std::ostringstream log;
  const ResultCheck check = checkResults(readResultsDocument(results, "results.json"), env, oracle,
                                         ResultCheckOptions{}, log);
  std::cout << log.str();
  for (const TargetCheck& t : check.targets) {
    EXPECT_TRUE(t.passed()) << t.name;
    if (t.planned) {
      EXPECT_GT(t.sampled, 0u) << t.name << ": no point of U was checked";
    }
  }
  EXPECT_EQ(check.failures(), 0);

  // Issue 16 on real anatomy: each structure's clearance against the exact distance
  // to its label map as read from the file (a k-d tree over the whole map, no crop,
  // no structure mask), and the fissure crossings against where that distance
  // comes within a voxel's circumradius.
#ifdef BULLSEYE_HAVE_NANOFLANN
  const KdTreeClearance vessels(readLabelVolume(c.vessels.file));
  const KdTreeClearance fissures(readLabelVolume(c.fissures->file));
  const double circumradius = 0.5 * env.structures->grid.spacing.norm();
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    if (!outcomes[i].search.best_plan)
      continue;
    const nlohmann::json& path = results["targets"][i]["path"];
    ASSERT_TRUE(path.is_object());
    const double step = path["sample_step_mm"].get<double>();
    double vessel_min = std::numeric_limits<double>::infinity();
    double fissure_min = std::numeric_limits<double>::infinity();
    for (const PlanSample& sample : outcomes[i].search.best_plan->sample(0.02)) {
      vessel_min = std::min(vessel_min, vessels.clearance(sample.pose.position));
      fissure_min = std::min(fissure_min, fissures.clearance(sample.pose.position));
    }
    const nlohmann::json& vessel = path["clearances"][0];
    ASSERT_EQ(vessel["structure"], "vessels");
    // The cases' cube obstacle model: the centre distance less the cells' half diagonal.
    ASSERT_EQ(path["distance_to"], "voxel cells");
    const double vessel_cells = std::max(0.0, vessel_min - circumradius);
    EXPECT_LE(vessel["clearance_mm"].get<double>(), vessel_cells + 1e-9);
    // The dense minimum may itself be up to half its own step (0.01 mm) above the exact.
    EXPECT_GE(vessel["clearance_mm"].get<double>() + 0.5 * step + 0.01 + 1e-9, vessel_cells);
    // Passing through a fissure voxel (the dense samples' nearest voxel is one) is
    // always reported; a reported crossing comes within the contact distance.
    const int reported = static_cast<int>(path["fissure_crossings"].size());
    if (fissure_min == 0.0) {
      EXPECT_GE(reported, 1) << path.dump();
    }
    if (reported > 0) {
      EXPECT_LE(fissure_min, circumradius + 0.5 * step + 1e-9) << path.dump();
    }
    if (fissure_min > circumradius + 0.5 * step) {
      EXPECT_EQ(reported, 0) << path.dump();
    }
    std::cout << "Patient" << GetParam() << " " << outcomes[i].target.name << ": vessel clearance "
              << vessel["clearance_mm"] << " mm, fissure crossings " << reported
              << ", across a fissure " << path["target_across_fissure"] << ", depth "
              << path["parenchyma_depth_mm"] << " mm\n";
  }
#endif
}

INSTANTIATE_TEST_SUITE_P(Patients, MedRadPlanning, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
