#include "ingest/case_file.hpp"

#include <cstdlib>

#include <gtest/gtest.h>

#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

using testing::expectInputError;

const char* kMinimal =
    "case_id: demo\n"
    "segmentations:\n"
    "  airways: a.nii.gz\n"
    "  vessels: v.nii.gz\n"
    "  lung: l.nii.gz\n";

TEST(CaseFile, MinimalCaseGetsThePapersDefaults) {
  const CaseFile c = parseCaseFile(kMinimal, "/data/cases");
  EXPECT_EQ(c.case_id, "demo");
  EXPECT_EQ(c.airways.file, std::filesystem::path("/data/cases/a.nii.gz"));
  EXPECT_DOUBLE_EQ(c.needle.min_radius_mm, 100.0);
  EXPECT_DOUBLE_EQ(c.needle.max_length_mm, 150.0);
  EXPECT_DOUBLE_EQ(c.needle.diameter_mm, 1.0);
  EXPECT_FALSE(c.obstacles.fissures_are_obstacles);
  EXPECT_DOUBLE_EQ(c.obstacles.safety_margin_mm, 0.0);
  EXPECT_DOUBLE_EQ(c.obstacles.min_vessel_diameter_mm, 0.0);
  EXPECT_EQ(c.obstacles.voxel_model, VoxelModel::Cube);
  EXPECT_EQ(c.resample, ResampleMode::None);
  EXPECT_EQ(c.limits.max_voxels, 400'000'000u);
  EXPECT_EQ(c.output, std::filesystem::path("/data/cases/output/demo"));
  EXPECT_DOUBLE_EQ(c.report.placement_tolerance_mm, 2.7);
  EXPECT_DOUBLE_EQ(c.bronchoscope.outer_diameter_mm, 0.0) << "no scope: every wall";
}

TEST(CaseFile, ReadsEveryKey) {
  const std::string text =
      std::string(kMinimal) +
      "  fissures: {file: seg.seg.nrrd, segment: Fissures}\n"
      "  extra_obstacles: [ribs.nii.gz, heart.nrrd]\n"
      "ct: ../ct\n"
      "resample: nearest\n"
      "insertion_surface: wall.stl\n"
      "targets:\n"
      "  - {name: t1, ras: [1, 2.5, -3]}\n"
      "  - {from_label: nodules.nii.gz, name_prefix: n}\n"
      "  - random: {count: 4, seed: 9, min_clearance_mm: 2}\n"
      "needle: {r_min_mm: 80, max_length_mm: 120, diameter_mm: 0.8}\n"
      "planner: {algorithm: aorrt, budget_s: 30, seed: 3, threads: 2, evaluator: sampling,"
      " new_tree_probability: 0.1, goal_bias: 0.05}\n"
      "obstacles: {fissures_are_obstacles: true, safety_margin_mm: 0.5, "
      "min_vessel_diameter_mm: 2.5}\n"
      "output: out\n"
      "limits: {max_voxels: 1000}\n"
      "report: {placement_tolerance_mm: 4.2}\n"
      "bronchoscope: {outer_diameter_mm: 4.9}\n";
  const CaseFile c = parseCaseFile(text, "/d/c");
  ASSERT_TRUE(c.fissures);
  EXPECT_EQ(c.fissures->segment, "Fissures");
  EXPECT_EQ(c.extra_obstacles.size(), 2u);
  EXPECT_EQ(*c.ct, std::filesystem::path("/d/ct"));
  EXPECT_EQ(c.resample, ResampleMode::Nearest);
  ASSERT_EQ(c.targets.size(), 3u);
  EXPECT_EQ(c.targets[0].kind, TargetSpec::Kind::Point);
  EXPECT_TRUE(c.targets[0].ras.isApprox(Eigen::Vector3d(1, 2.5, -3)));
  EXPECT_EQ(c.targets[1].kind, TargetSpec::Kind::FromLabel);
  EXPECT_EQ(c.targets[1].name_prefix, "n");
  EXPECT_EQ(c.targets[2].kind, TargetSpec::Kind::Random);
  EXPECT_EQ(c.targets[2].count, 4);
  EXPECT_EQ(c.targets[2].seed, 9u);
  EXPECT_DOUBLE_EQ(c.targets[2].min_clearance_mm, 2.0);
  EXPECT_DOUBLE_EQ(c.needle.min_radius_mm, 80.0);
  EXPECT_EQ(c.planner.at("algorithm"), "aorrt");
  EXPECT_EQ(c.planner.at("goal_bias"), "0.05");
  EXPECT_TRUE(c.obstacles.fissures_are_obstacles);
  EXPECT_DOUBLE_EQ(c.obstacles.min_vessel_diameter_mm, 2.5);
  EXPECT_EQ(c.limits.max_voxels, 1000u);
  EXPECT_DOUBLE_EQ(c.report.placement_tolerance_mm, 4.2);
  EXPECT_DOUBLE_EQ(c.bronchoscope.outer_diameter_mm, 4.9);
}

TEST(CaseFile, UnknownKeySuggestsTheNearestOne) {
  expectInputError([] { parseCaseFile("case_id: x\nsegmentaions: {}\n", "/"); },
                   {"case.yaml: unknown key 'segmentaions' (did you mean 'segmentations'?)"});
  expectInputError([&] { parseCaseFile(std::string(kMinimal) + "needle: {r_min: 5}\n", "/"); },
                   {"unknown key 'needle.r_min'", "did you mean 'r_min_mm'?"});
}

TEST(CaseFile, WrongTypesAndRangesNameTheKey) {
  expectInputError([&] { parseCaseFile(std::string(kMinimal) + "needle: {r_min_mm: -1}\n", "/"); },
                   {"needle.r_min_mm", "> 0"});
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "needle: {r_min_mm: fast}\n", "/"); },
      {"needle.r_min_mm", "number"});
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "targets:\n  - random: {count: 0}\n", "/"); },
      {"targets[0].random.count", "1..100000"});
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "targets:\n  - {name: a, ras: [1, 2]}\n", "/"); },
      {"targets[0].ras", "three numbers"});
  expectInputError([&] { parseCaseFile(std::string(kMinimal) + "resample: linear\n", "/"); },
                   {"resample", "none or nearest"});
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "planner: {algorithm: prm}\n", "/"); },
      {"planner.algorithm", "rrt or aorrt"});
  expectInputError(
      [&] {
        parseCaseFile(std::string(kMinimal) + "obstacles: {fissures_are_obstacles: 3}\n", "/");
      },
      {"obstacles.fissures_are_obstacles", "true or false"});
  expectInputError(
      [&] {
        parseCaseFile(std::string(kMinimal) + "obstacles: {min_vessel_diameter_mm: -2}\n", "/");
      },
      {"obstacles.min_vessel_diameter_mm"});
  EXPECT_EQ(parseCaseFile(std::string(kMinimal) + "obstacles: {voxel_model: centre}\n", "/")
                .obstacles.voxel_model,
            VoxelModel::Centre);
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "obstacles: {voxel_model: sphere}\n", "/"); },
      {"obstacles.voxel_model", "cube or centre", "sphere"});
  for (const char* bad : {"0", "-1", "wide", ".nan"}) {
    SCOPED_TRACE(bad);
    expectInputError(
        [&] {
          parseCaseFile(std::string(kMinimal) + "report: {placement_tolerance_mm: " + bad + "}\n",
                        "/");
        },
        {"report.placement_tolerance_mm"});
  }
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "bronchoscope: {outer_diameter_mm: 0}\n", "/"); },
      {"bronchoscope.outer_diameter_mm", "> 0"});
  expectInputError(
      [&] {
        parseCaseFile(std::string(kMinimal) + "bronchoscope: {min_bend_radius_mm: -3}\n", "/");
      },
      {"bronchoscope.min_bend_radius_mm", "> 0"});
  EXPECT_DOUBLE_EQ(
      parseCaseFile(std::string(kMinimal) + "bronchoscope: {min_bend_radius_mm: 12}\n", "/")
          .bronchoscope.min_bend_radius_mm,
      12.0);
  expectInputError(
      [&] { parseCaseFile(std::string(kMinimal) + "report: {tolerance_mm: 2}\n", "/"); },
      {"unknown key 'report.tolerance_mm'"});
  expectInputError([] { parseCaseFile("case_id: x\n", "/"); }, {"segmentations", "required"});
  expectInputError([] { parseCaseFile("case_id: [x\n", "/"); }, {"not valid YAML"});
}

TEST(CaseFile, ReadsLobesAsMasksOrAsOneLabelledMap) {
  const std::string no_lung =
      "case_id: demo\nsegmentations:\n  airways: a.nii.gz\n  vessels: v.nii.gz\n";
  // Masks: a path (named by its file), a segment, a label of a map, a name given.
  const CaseFile masks =
      parseCaseFile(no_lung +
                        "  lobes:\n"
                        "    - lobes/lung_upper_lobe_left.nii.gz\n"
                        "    - {file: s.seg.nrrd, segment: LLL}\n"
                        "    - {file: total.nii.gz, label: 12, name: right upper lobe}\n"
                        "  lobe_closing_mm: 3\n",
                    "/data");
  EXPECT_FALSE(masks.lung.has_value());
  ASSERT_EQ(masks.lobes.lobes.size(), 3u);
  EXPECT_EQ(masks.lobes.lobes[0].name, "lung_upper_lobe_left");
  EXPECT_EQ(masks.lobes.lobes[0].source.file,
            std::filesystem::path("/data/lobes/lung_upper_lobe_left.nii.gz"));
  EXPECT_EQ(masks.lobes.lobes[0].label_value, 0);
  EXPECT_EQ(masks.lobes.lobes[1].name, "LLL");
  EXPECT_EQ(masks.lobes.lobes[1].source.segment, "LLL");
  EXPECT_EQ(masks.lobes.lobes[2].name, "right upper lobe");
  EXPECT_EQ(masks.lobes.lobes[2].label_value, 12);
  EXPECT_EQ(masks.lobes.lobes[2].key, "segmentations.lobes[2]");
  EXPECT_DOUBLE_EQ(masks.lobes.closing_radius_mm, 3.0);
  // One labelled map.
  const CaseFile labelled = parseCaseFile(
      no_lung + "  lobes: {file: lobes.nii.gz, labels: {1: RUL, 2: RML, 3: RLL}}\n", "/data");
  ASSERT_EQ(labelled.lobes.lobes.size(), 3u);
  EXPECT_EQ(labelled.lobes.lobes[1].name, "RML");
  EXPECT_EQ(labelled.lobes.lobes[1].label_value, 2);
  EXPECT_EQ(labelled.lobes.lobes[1].key, "segmentations.lobes.labels.2");
  EXPECT_DOUBLE_EQ(labelled.lobes.closing_radius_mm, 2.0) << "the default";
  // Lobes may come with a lung map: they then name the lobes and draw the fissures.
  const CaseFile both =
      parseCaseFile(std::string(kMinimal) + "  lobes: [a.nii.gz, b.nii.gz]\n", "/");
  EXPECT_TRUE(both.lung.has_value());
  EXPECT_EQ(both.lobes.lobes.size(), 2u);
  // Fissures as obstacles need fissures or lobes.
  EXPECT_TRUE(parseCaseFile(
                  no_lung + "  lobes: [a.nii.gz]\nobstacles: {fissures_are_obstacles: true}\n", "/")
                  .obstacles.fissures_are_obstacles);

  expectInputError([&] { parseCaseFile(no_lung, "/"); },
                   {"segmentations.lung", "unless segmentations.lobes"});
  expectInputError([&] { parseCaseFile(no_lung + "  lobes: []\n", "/"); },
                   {"segmentations.lobes", "no lobe"});
  expectInputError([&] { parseCaseFile(no_lung + "  lobes: [a.nii.gz, x/a.nii.gz]\n", "/"); },
                   {"segmentations.lobes[1]", "second lobe named 'a'"});
  expectInputError(
      [&] { parseCaseFile(no_lung + "  lobes: {file: l.nii.gz, labels: {0: RUL}}\n", "/"); },
      {"segmentations.lobes.labels.0", "1..255"});
  expectInputError(
      [&] { parseCaseFile(no_lung + "  lobes: {file: l.nii.gz, labels: {one: RUL}}\n", "/"); },
      {"segmentations.lobes.labels.one", "integer"});
  expectInputError([&] { parseCaseFile(no_lung + "  lobes: {file: l.nii.gz}\n", "/"); },
                   {"segmentations.lobes", "'file' and 'labels'"});
  expectInputError(
      [&] { parseCaseFile(no_lung + "  lobes:\n    - {file: a.nii, name: \"<b>\"}\n", "/"); },
      {"segmentations.lobes[0].name", "letters"});
  expectInputError(
      [&] { parseCaseFile(no_lung + "  lobes:\n    - {file: a.nii, colour: red}\n", "/"); },
      {"unknown key 'segmentations.lobes[0].colour'"});
  expectInputError([&] { parseCaseFile(std::string(kMinimal) + "  lobe_closing_mm: 2\n", "/"); },
                   {"segmentations.lobe_closing_mm", "segmentations.lobes is not given"});
  expectInputError(
      [&] { parseCaseFile(no_lung + "  lobes: [a.nii.gz]\n  lobe_closing_mm: 11\n", "/"); },
      {"segmentations.lobe_closing_mm", "at most 10"});
  expectInputError(
      [&] {
        parseCaseFile(std::string(kMinimal) + "obstacles: {fissures_are_obstacles: true}\n", "/");
      },
      {"obstacles.fissures_are_obstacles",
       "neither segmentations.fissures nor segmentations.lobes"});
}

TEST(CaseFile, AKeyGivenTwiceIsAnError) {
  expectInputError([] { parseCaseFile(std::string(kMinimal) + "case_id: again\n", "/"); },
                   {"case.yaml", "line 6", "key 'case_id' is given twice"});
  expectInputError(
      [] { parseCaseFile(std::string(kMinimal) + "needle: {r_min_mm: 100, r_min_mm: 50}\n", "/"); },
      {"key 'needle.r_min_mm' is given twice"});
  // A recursive alias (found by fuzz_case_file: it overflowed the stack).
  expectInputError([] { parseCaseFile("case_id: &x [a, *x]\n", "/"); },
                   {"case_id", "nested deeper than", "recursive YAML alias"});
}

TEST(CaseFile, ExpandsEnvironmentVariablesWithDefaults) {
  ::setenv("BULLSEYE_TEST_DIR", "/srv/data", 1);
  ::unsetenv("BULLSEYE_UNSET_DIR");
  const std::string text =
      "case_id: x\nsegmentations:\n  airways: ${BULLSEYE_TEST_DIR}/a.nii\n"
      "  vessels: ${BULLSEYE_UNSET_DIR:-fallback}/v.nii\n  lung: ${BULLSEYE_MEDRAD_DIR}/l.nii\n";
  ::unsetenv("BULLSEYE_MEDRAD_DIR");
  const CaseFile c = parseCaseFile(text, "/base");
  EXPECT_EQ(c.airways.file, std::filesystem::path("/srv/data/a.nii"));
  EXPECT_EQ(c.vessels.file, std::filesystem::path("/base/fallback/v.nii"));
  const auto medrad =
      (std::filesystem::path(BULLSEYE_SOURCE_DIR) / "../shared/data/medrad-lungs/l.nii")
          .lexically_normal();
  EXPECT_EQ(c.lung->file, medrad);
  expectInputError([] { parseCaseFile("case_id: x\nct: ${BULLSEYE_UNSET_DIR}/ct\n", "/"); },
                   {"ct", "BULLSEYE_UNSET_DIR is not set"});
}

TEST(CaseFile, ReadsATargetFromAPointFile) {
  testing::TempDir dir("case-file");
  testing::writeFile(dir / "target.txt", "12.5\n-3\n40.25\n");
  testing::writeFile(dir / "case.yaml",
                     std::string(kMinimal) + "targets:\n  - {name: t, ras_file: target.txt}\n");
  const CaseFile c = loadCaseFile(dir / "case.yaml");
  ASSERT_EQ(c.targets.size(), 1u);
  EXPECT_TRUE(c.targets[0].ras.isApprox(Eigen::Vector3d(12.5, -3, 40.25)));
  expectInputError([&] { loadCaseFile(dir / "missing.yaml"); }, {"missing.yaml", "not found"});
}

TEST(CaseFile, ShippedCasesParse) {
  for (const char* name :
       {"phantom.yaml", "medrad-patient1.yaml", "medrad-patient2.yaml", "medrad-patient3.yaml"}) {
    const auto file = std::filesystem::path(BULLSEYE_SOURCE_DIR) / "cases" / name;
    SCOPED_TRACE(file.string());
    if (std::string(name) == "phantom.yaml") {
      EXPECT_NO_THROW(loadCaseFile(file));
    } else if (std::filesystem::exists(std::filesystem::path(BULLSEYE_SOURCE_DIR) /
                                       "../shared/data/medrad-lungs") ||
               std::getenv("BULLSEYE_MEDRAD_DIR")) {
      EXPECT_NO_THROW(loadCaseFile(file));  // reads target.txt
    }
  }
}

TEST(CaseFile, EditDistance) {
  EXPECT_EQ(editDistance("kitten", "sitting"), 3);
  EXPECT_EQ(closestMatch("segmentaions", {"segmentations", "targets"}), "segmentations");
  EXPECT_EQ(closestMatch("zzz", {"segmentations", "targets"}), "");
}

}  // namespace
}  // namespace bullseye::pipeline
