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

// Lobe masks on real anatomy. Med-RAD's lung map is one piece across the mediastinum
// and its fissures are incomplete, so they cut no lobes out of it; four pieces cut by
// two planes through the lung's centroid (sagittal and axial) stand in for lobes.
// Each leaves out what lobe segmentations leave out: a seam of 1 mm either side of
// the cuts, the airways and the vessels. Given instead of the lung map and the
// fissures, they must rebuild the lung and its wall, plan as the lung map does, and
// pass verify against the exact clearance.
LabelVolume lobesCutFromTheLung(const CaseFile& c) {
  const LabelVolume lung = readLabelVolume(c.lung->file);
  const LabelVolume airways = readLabelVolume(c.airways.file);
  const LabelVolume vessels = readLabelVolume(c.vessels.file);
  const GridGeometry& g = lung.grid;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::size_t voxels = 0;
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i)
        if (lung.at(i, j, k) != 0) {
          centroid += g.rasFromIndex(Eigen::Vector3d(i, j, k));
          ++voxels;
        }
  centroid /= static_cast<double>(voxels);
  constexpr double kSeamMm = 1.0;
  LabelVolume lobes(g, 0);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d d = g.rasFromIndex(Eigen::Vector3d(i, j, k)) - centroid;
        if (lung.at(i, j, k) == 0 || airways.at(i, j, k) != 0 || vessels.at(i, j, k) != 0 ||
            std::abs(d.x()) < kSeamMm || std::abs(d.z()) < kSeamMm)
          continue;
        lobes.at(i, j, k) =
            static_cast<std::uint8_t>(1 + (d.x() > 0.0 ? 1 : 0) + (d.z() > 0.0 ? 2 : 0));
      }
  return lobes;
}

class MedRadLobes : public ::testing::TestWithParam<int> {};

TEST_P(MedRadLobes, LobesCutFromTheLungRebuildItAndPlanLikeIt) {
  const fs::path case_file = testing::medradCase(GetParam());
  if (case_file.empty())
    GTEST_SKIP() << "Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)";
  const CaseFile c = loadCaseFile(case_file);
  const std::size_t count = 4;
  const LabelVolume labels = lobesCutFromTheLung(c);
  testing::TempDir dir("medrad-lobes");
  const fs::path file = dir.path() / "lobes.nii.gz";
  writeLabelVolume(labels, file);
  CaseFile from_lobes = c;
  from_lobes.lung.reset();
  from_lobes.fissures.reset();
  for (std::size_t k = 1; k <= count; ++k)
    from_lobes.lobes.lobes.push_back({"segmentations.lobes.labels." + std::to_string(k),
                                      "lobe " + std::to_string(k), LabelSource{file, ""},
                                      static_cast<int>(k)});
  const BuiltEnvironment map = buildEnvironment(c);
  const BuiltEnvironment lobes = buildEnvironment(from_lobes);
  EnvironmentBuildOptions exact;
  exact.clearance = ClearanceKind::KdTree;
  const BuiltEnvironment oracle = buildEnvironment(from_lobes, exact);
  std::cout << "Patient" << GetParam() << ": " << count << " lobes; lung " << lobes.lung_voxels
            << " voxels from the lobes, " << map.lung_voxels << " in the map; wall "
            << lobes.surface.area_mm2 << " mm2, " << map.surface.area_mm2 << " mm2\n";
  EXPECT_GT(static_cast<double>(lobes.lung_voxels), 0.98 * static_cast<double>(map.lung_voxels));
  EXPECT_LT(static_cast<double>(lobes.lung_voxels), 1.02 * static_cast<double>(map.lung_voxels));
  EXPECT_GT(lobes.surface.area_mm2, 0.9 * map.surface.area_mm2);
  for (const BuiltEnvironment* e : {&map, &lobes})
    std::cout << (e == &map ? "  lung map:" : "  lobes:") << " ingest " << e->total_seconds
              << " s, peak " << e->stages.back().peak_rss_mb << " MiB\n";
  PlanJobOptions o;
  o.budget_s = 600.0;
  o.max_iterations = 3000;
  o.seed = 2;
  const auto with_map = planTargets(map, o);
  const auto with_lobes = planTargets(lobes, o);
  ASSERT_EQ(with_map.size(), with_lobes.size());
  double sum_map = 0.0, sum_lobes = 0.0;
  for (std::size_t i = 0; i < with_map.size(); ++i) {
    std::cout << "Patient" << GetParam() << " " << with_map[i].target.name
              << ": R = " << with_map[i].search.best_radius_mm << " mm with the lung map, "
              << with_lobes[i].search.best_radius_mm << " mm with the lobes\n";
    sum_map += with_map[i].search.best_radius_mm;
    sum_lobes += with_lobes[i].search.best_radius_mm;
  }
  EXPECT_GT(sum_lobes, 0.5 * sum_map) << "the wall keeps its room";
  const nlohmann::json results = resultsJson(from_lobes, lobes, o, with_lobes);
  for (const nlohmann::json& t : results["targets"])
    if (t["path"].is_object()) {
      EXPECT_TRUE(t["target_lobe"].is_string()) << t["name"];
      EXPECT_EQ(t["path"]["fissures_from"], "lobes");
    }
  std::ostringstream log;
  const ResultCheck check = checkResults(readResultsDocument(results, "results.json"), lobes,
                                         oracle, ResultCheckOptions{}, log);
  EXPECT_EQ(check.failures(), 0) << log.str();
}

INSTANTIATE_TEST_SUITE_P(Patients, MedRadLobes, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
