#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "env/grid_index_map.hpp"
#include "env/structure_mask.hpp"
#include "errors.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/image_io.hpp"
#include "ingest/phantom.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// The phantom's lung map against the lung bullseye builds from its lobe masks
// (case-lobes.yaml): both environments, built once.
class LobeLung : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>("lobe-lung");
    phantom_ = std::make_unique<Phantom>(generatePhantom({}));
    PhantomOptions options;
    options.write_dicom = false;
    options.write_nrrd = false;
    writePhantom(*phantom_, dir_->path() / "ph", options);
    from_map_ = std::make_unique<BuiltEnvironment>(
        buildEnvironment(loadCaseFile(dir_->path() / "ph" / "case.yaml")));
    from_lobes_ = std::make_unique<BuiltEnvironment>(
        buildEnvironment(loadCaseFile(dir_->path() / "ph" / "case-lobes.yaml")));
  }
  static void TearDownTestSuite() {
    from_lobes_.reset();
    from_map_.reset();
    phantom_.reset();
    dir_.reset();
  }
  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<Phantom> phantom_;
  static std::unique_ptr<BuiltEnvironment> from_map_;
  static std::unique_ptr<BuiltEnvironment> from_lobes_;
};
std::unique_ptr<TempDir> LobeLung::dir_;
std::unique_ptr<Phantom> LobeLung::phantom_;
std::unique_ptr<BuiltEnvironment> LobeLung::from_map_;
std::unique_ptr<BuiltEnvironment> LobeLung::from_lobes_;

bool outsideLungAt(const BuiltEnvironment& env, const Eigen::Vector3d& ras) {
  const LabelVolume& s = *env.structures;
  const Eigen::Vector3i v = GridIndexMap::nearestVoxel(GridIndexMap(s.grid).indexFromRas(ras));
  if (!s.grid.inBounds(v.x(), v.y(), v.z()))
    return true;
  return (s.at(v.x(), v.y(), v.z()) & structure::kOutsideLung) != 0;
}

// The lung-map voxels in the lung built from the lobes, and the other way round.
TEST_F(LobeLung, TheLungBuiltFromTheLobesIsTheLungMap) {
  const LabelVolume& map = phantom_->lung;
  std::size_t in_map = 0, kept = 0;
  for (int k = 0; k < map.grid.size.z(); ++k)
    for (int j = 0; j < map.grid.size.y(); ++j)
      for (int i = 0; i < map.grid.size.x(); ++i) {
        if (map.at(i, j, k) == 0)
          continue;
        ++in_map;
        kept +=
            outsideLungAt(*from_lobes_, map.grid.rasFromIndex(Eigen::Vector3d(i, j, k))) ? 0 : 1;
      }
  EXPECT_GT(static_cast<double>(kept), 0.99 * static_cast<double>(in_map));
  // Nothing outside the lung map is taken in, beyond a voxel's rounding at its edge.
  const LabelVolume& s = *from_lobes_->structures;
  std::size_t lung = 0, outside_map = 0;
  for (int k = 0; k < s.grid.size.z(); ++k)
    for (int j = 0; j < s.grid.size.y(); ++j)
      for (int i = 0; i < s.grid.size.x(); ++i) {
        if ((s.at(i, j, k) & structure::kOutsideLung) != 0)
          continue;
        ++lung;
        const Eigen::Vector3d ras = s.grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        outside_map += outsideLungAt(*from_map_, ras) ? 1 : 0;
      }
  EXPECT_LT(static_cast<double>(outside_map), 0.002 * static_cast<double>(lung));
  EXPECT_EQ(from_lobes_->lobes.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(from_lobes_->lobes[k].name, kPhantomLobes[k]);
    EXPECT_EQ(from_lobes_->lobes[k].overlap_voxels, 0u);
  }
}

// The airway wall stays an insertion surface with room in front of it: the lobes
// alone, as the lung, would make it an obstacle (clearance 0, so R 0).
TEST_F(LobeLung, TheAirwayWallKeepsItsAreaAndItsClearance) {
  EXPECT_GT(from_lobes_->surface.area_mm2, 0.97 * from_map_->surface.area_mm2);
  const auto wallClearances = [](const BuiltEnvironment& env) {
    const InsertionSurface& wall = *env.environment.surface;
    std::vector<double> c;
    for (std::size_t t = 0; t < wall.triangleCount(); ++t) {
      const Eigen::Vector3d p = wall.mesh().centroid(t) + 1.0 * wall.normal(static_cast<int>(t));
      c.push_back(env.environment.clearance->clearance(p));
    }
    std::sort(c.begin(), c.end());
    return c;
  };
  const std::vector<double> map = wallClearances(*from_map_);
  const std::vector<double> lobes = wallClearances(*from_lobes_);
  EXPECT_GT(lobes[lobes.size() / 2], 0.9 * map[map.size() / 2]);
  EXPECT_GT(lobes[lobes.size() / 10], 0.8 * map[map.size() / 10]);

  // The lobes alone as the lung map: the wall is gone or has no room.
  LabelVolume union_of_lobes = phantom_->lobes;
  for (std::uint8_t& v : union_of_lobes.data)
    v = v != 0 ? 1 : 0;
  const fs::path union_file = dir_->path() / "ph" / "lobes-union.nii.gz";
  writeLabelVolume(union_of_lobes, union_file);
  CaseFile c = loadCaseFile(dir_->path() / "ph" / "case.yaml");
  c.lung = LabelSource{union_file, ""};
  const BuiltEnvironment naive_env = buildEnvironment(c);
  const std::vector<double> naive = wallClearances(naive_env);
  EXPECT_LT(naive_env.surface.area_mm2, 0.5 * from_map_->surface.area_mm2);
  EXPECT_LT(naive[naive.size() / 2], 0.5 * map[map.size() / 2]);
}

// Every lung voxel is named by its lobe; the fissures are where the lobes meet.
TEST_F(LobeLung, EveryPointIsNamedByItsLobeAndTheFissuresAreTheLobesSeams) {
  ASSERT_TRUE(from_lobes_->lobe_territories);
  const LabelVolume& t = *from_lobes_->lobe_territories;
  const LabelVolume& s = *from_lobes_->structures;
  std::size_t named = 0, right = 0, fissure = 0, fissure_near_plane = 0;
  for (int k = 0; k < t.grid.size.z(); ++k)
    for (int j = 0; j < t.grid.size.y(); ++j)
      for (int i = 0; i < t.grid.size.x(); ++i) {
        const Eigen::Vector3d ras = t.grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        const std::uint8_t bits = s.at(i, j, k);
        if ((bits & structure::kFissure) != 0) {
          ++fissure;
          // Within the seam (0.8 mm) and two voxels of it of the phantom's planes.
          const int lobe = phantomLobeOf(ras);
          bool near_plane = false;
          for (const Eigen::Vector3d& step :
               {Eigen::Vector3d(0, 0, 4.0), Eigen::Vector3d(0, 0, -4.0), Eigen::Vector3d(0, 4.0, 0),
                Eigen::Vector3d(0, -4.0, 0)})
            near_plane = near_plane || phantomLobeOf(ras + step) != lobe;
          fissure_near_plane += near_plane ? 1 : 0;
        }
        if ((bits & (structure::kOutsideLung | structure::kAirway | structure::kVessel)) != 0)
          continue;
        if (phantomLobeOf(ras) == 0)
          continue;
        ++named;
        right += t.at(i, j, k) == phantomLobeOf(ras) ? 1 : 0;
      }
  EXPECT_GT(static_cast<double>(right), 0.99 * static_cast<double>(named));
  EXPECT_GT(fissure, 1000u);
  EXPECT_EQ(fissure_near_plane, fissure);
  for (const PhantomNodule& n : phantom_->nodule_list)
    EXPECT_EQ(lobeNameAt(*from_lobes_, n.centre), kPhantomLobes[phantomLobeOf(n.centre) - 1]);
  EXPECT_EQ(lobeNameAt(*from_map_, phantom_->nodule_list.front().centre), "");
  // The same targets either way.
  ASSERT_EQ(from_lobes_->targets.size(), from_map_->targets.size());
  for (std::size_t i = 0; i < from_map_->targets.size(); ++i)
    EXPECT_EQ(from_lobes_->targets[i].ras, from_map_->targets[i].ras);
}

// A labelled map: each named value is a lobe; one with no voxel is an input error
// naming it.
TEST_F(LobeLung, ALabelledLobeMapWorksAndAMissingLabelIsNamed) {
  const fs::path labelled = dir_->path() / "ph" / "lobes-labelled.nii.gz";
  writeLabelVolume(phantom_->lobes, labelled);
  const std::string base = "case_id: l\nsegmentations:\n  airways: " +
                           (dir_->path() / "ph" / "airways.nii.gz").string() +
                           "\n  vessels: " + (dir_->path() / "ph" / "vessels.nii.gz").string() +
                           "\n  lobes: {file: " + labelled.string() + ", labels: {";
  const BuiltEnvironment env = buildEnvironment(parseCaseFile(
      base + "1: RUL, 2: RML, 3: RLL, 4: LUL, 5: LLL}}\n", dir_->path(), "case.yaml"));
  EXPECT_EQ(env.lung_voxels, from_lobes_->lung_voxels);
  ASSERT_EQ(env.lobes.size(), 5u);
  EXPECT_EQ(env.lobes[2].name, "RLL");
  EXPECT_EQ(env.lobes[2].voxels, from_lobes_->lobes[2].voxels);
  EXPECT_EQ(env.lobe_territories->data, from_lobes_->lobe_territories->data);
  testing::expectInputError(
      [&] {
        buildEnvironment(parseCaseFile(base + "1: RUL, 7: nothing}}\n", dir_->path(), "case.yaml"));
      },
      {"segmentations.lobes.labels.7", "'nothing'", "no voxel of that label"});
}

// Read back from the environment cache, the lobes and their territories are the same.
TEST_F(LobeLung, TheCacheKeepsTheLobes) {
  EnvironmentBuildOptions cached;
  cached.cache_dir = dir_->path() / "cache";
  const CaseFile c = loadCaseFile(dir_->path() / "ph" / "case-lobes.yaml");
  const BuiltEnvironment first = buildEnvironment(c, cached);
  const BuiltEnvironment again = buildEnvironment(c, cached);
  EXPECT_EQ(first.cache.outcome, EnvironmentCacheUse::Outcome::Miss);
  ASSERT_EQ(again.cache.outcome, EnvironmentCacheUse::Outcome::Hit);
  ASSERT_EQ(again.lobes.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(again.lobes[k].name, from_lobes_->lobes[k].name);
    EXPECT_EQ(again.lobes[k].voxels, from_lobes_->lobes[k].voxels);
  }
  ASSERT_TRUE(again.lobe_territories);
  EXPECT_EQ(again.lobe_territories->data, from_lobes_->lobe_territories->data);
  EXPECT_EQ(again.structures->data, from_lobes_->structures->data);
}

}  // namespace
}  // namespace bullseye::pipeline
