#include "ingest/environment_cache.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include "env/distance_field.hpp"
#include "env/voxel_cube_clearance.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/phantom.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using Outcome = EnvironmentCacheUse::Outcome;

class EnvironmentCacheTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<testing::TempDir>("environment-cache");
    writePhantom(generatePhantom({}), dir_->path() / "phantom", PhantomOptions{});
    case_ = std::make_unique<CaseFile>(loadCaseFile(dir_->path() / "phantom" / "case.yaml"));
    fresh_ = std::make_unique<BuiltEnvironment>(buildEnvironment(*case_));
  }
  static void TearDownTestSuite() {
    fresh_.reset();
    case_.reset();
    dir_.reset();
  }

  static EnvironmentBuildOptions cached(const std::string& name) {
    EnvironmentBuildOptions o;
    o.cache_dir = dir_->path() / name;
    return o;
  }

  // A cached build must be the build: every field a planner, the report or inspect
  // reads, bit for bit, and the clearance at points all over the domain.
  static void expectSameEnvironment(const BuiltEnvironment& a, const BuiltEnvironment& b) {
    ASSERT_EQ(a.targets.size(), b.targets.size());
    for (std::size_t i = 0; i < a.targets.size(); ++i) {
      EXPECT_EQ(a.targets[i].name, b.targets[i].name);
      EXPECT_EQ(a.targets[i].ras, b.targets[i].ras);
      EXPECT_EQ(a.targets[i].source, b.targets[i].source);
      EXPECT_EQ(a.targets[i].voxels, b.targets[i].voxels);
    }
    EXPECT_TRUE(a.reference_grid.matches(b.reference_grid, 0.0));
    EXPECT_TRUE(a.domain_grid.matches(b.domain_grid, 0.0));
    ASSERT_EQ(a.images.size(), b.images.size());
    for (std::size_t i = 0; i < a.images.size(); ++i) {
      EXPECT_EQ(a.images[i].role, b.images[i].role);
      EXPECT_EQ(a.images[i].nonzero, b.images[i].nonzero);
    }
    EXPECT_EQ(a.lung_voxels, b.lung_voxels);
    EXPECT_EQ(a.obstacle_voxels, b.obstacle_voxels);
    EXPECT_EQ(a.obstacle_volume_ml, b.obstacle_volume_ml);
    EXPECT_EQ(a.surface.triangles, b.surface.triangles);
    EXPECT_EQ(a.surface.area_mm2, b.surface.area_mm2);
    EXPECT_EQ(a.surface.outward_fraction, b.surface.outward_fraction);
    EXPECT_EQ(a.surface.source, b.surface.source);
    const TriangleMesh& ma = a.environment.surface->mesh();
    const TriangleMesh& mb = b.environment.surface->mesh();
    EXPECT_EQ(ma.vertices, mb.vertices);
    EXPECT_EQ(ma.triangles, mb.triangles);
    // The airway tree, read back node for node, gives every triangle the same route.
    ASSERT_TRUE(a.airway_tree && b.airway_tree && a.wall_routes && b.wall_routes);
    ASSERT_EQ(a.airway_tree->nodes.size(), b.airway_tree->nodes.size());
    for (std::size_t n = 0; n < a.airway_tree->nodes.size(); ++n) {
      EXPECT_EQ(a.airway_tree->nodes[n].ras, b.airway_tree->nodes[n].ras);
      EXPECT_EQ(a.airway_tree->nodes[n].parent, b.airway_tree->nodes[n].parent);
      EXPECT_EQ(a.airway_tree->nodes[n].radius_mm, b.airway_tree->nodes[n].radius_mm);
    }
    ASSERT_EQ(a.airway_tree->branches.size(), b.airway_tree->branches.size());
    for (std::size_t k = 0; k < a.airway_tree->branches.size(); ++k) {
      EXPECT_EQ(a.airway_tree->branches[k].generation, b.airway_tree->branches[k].generation);
      EXPECT_EQ(a.airway_tree->branches[k].nodes, b.airway_tree->branches[k].nodes);
    }
    EXPECT_EQ(a.airway_tree->lumen_voxels, b.airway_tree->lumen_voxels);
    EXPECT_EQ(a.airway_tree->lumen_nodes, b.airway_tree->lumen_nodes);
    EXPECT_EQ(a.wall_routes->nodes, b.wall_routes->nodes);
    EXPECT_EQ(a.wall_routes->axes, b.wall_routes->axes);
    EXPECT_EQ(a.wall_routes->narrowest_diameter_mm, b.wall_routes->narrowest_diameter_mm);
    const auto& da = distanceField(*a.environment.clearance);
    const auto& db = distanceField(*b.environment.clearance);
    EXPECT_EQ(da.distances().data, db.distances().data);
    const GridGeometry& g = a.domain_grid;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Vector3d ijk(unit(rng) * g.size.x(), unit(rng) * g.size.y(),
                                unit(rng) * g.size.z());
      const Eigen::Vector3d p = g.origin + g.direction * ijk.cwiseProduct(g.spacing);
      ASSERT_EQ(a.environment.clearance->clearance(p), b.environment.clearance->clearance(p));
    }
    ASSERT_TRUE(a.structures && b.structures);
    EXPECT_TRUE(a.structures->grid.matches(b.structures->grid, 0.0));
    EXPECT_EQ(a.structures->data, b.structures->data);
    EXPECT_EQ(a.environment.needle.min_radius_mm, b.environment.needle.min_radius_mm);
    EXPECT_EQ(a.environment.safety_margin_mm, b.environment.safety_margin_mm);
  }

  // The distance field under the clearance, whichever voxel model wraps it.
  static const DistanceFieldClearance& distanceField(const ClearanceField& clearance) {
    if (const auto* cells = dynamic_cast<const VoxelCubeClearance*>(&clearance))
      return dynamic_cast<const DistanceFieldClearance&>(cells->centres());
    return dynamic_cast<const DistanceFieldClearance&>(clearance);
  }

  static std::unique_ptr<testing::TempDir> dir_;
  static std::unique_ptr<CaseFile> case_;
  static std::unique_ptr<BuiltEnvironment> fresh_;
};

std::unique_ptr<testing::TempDir> EnvironmentCacheTest::dir_;
std::unique_ptr<CaseFile> EnvironmentCacheTest::case_;
std::unique_ptr<BuiltEnvironment> EnvironmentCacheTest::fresh_;

// Both builds tell once that their label maps are read (plan starts the views'
// background work then).
TEST_F(EnvironmentCacheTest, ASecondBuildReadsTheEntryAndIsTheSameEnvironment) {
  EnvironmentBuildOptions o = cached("hit");
  int labels_read = 0;
  o.on_labels_read = [&labels_read] { ++labels_read; };
  const BuiltEnvironment first = buildEnvironment(*case_, o);
  EXPECT_EQ(labels_read, 1);
  EXPECT_EQ(first.cache.outcome, Outcome::Miss);
  EXPECT_TRUE(fs::is_regular_file(first.cache.entry)) << first.cache.note;
  const BuiltEnvironment second = buildEnvironment(*case_, o);
  EXPECT_EQ(labels_read, 2);
  EXPECT_EQ(second.cache.outcome, Outcome::Hit);
  EXPECT_EQ(second.cache.entry, first.cache.entry);
  expectSameEnvironment(*fresh_, first);
  expectSameEnvironment(*fresh_, second);
  for (const StageRecord& s : second.stages) {
    EXPECT_NE(s.name, "surface") << "a hit must not mesh the airways again";
    EXPECT_NE(s.name, "crop + obstacles") << "a hit must not crop the label maps again";
  }
}

// What does not shape the anatomy (targets, needle, margin, the planner) shares the
// entry; the targets are still resolved and checked against the case.
TEST_F(EnvironmentCacheTest, TargetsNeedleAndMarginChangesReuseTheAnatomy) {
  const EnvironmentBuildOptions o = cached("reuse");
  buildEnvironment(*case_, o);
  CaseFile changed = *case_;
  changed.needle.diameter_mm = 1.4;
  changed.obstacles.safety_margin_mm = 0.25;
  changed.planner["budget_s"] = "3";
  changed.targets.resize(1);
  const BuiltEnvironment hit = buildEnvironment(changed, o);
  EXPECT_EQ(hit.cache.outcome, Outcome::Hit);
  EXPECT_EQ(hit.targets.size(), buildEnvironment(changed).targets.size());
  EXPECT_EQ(hit.environment.needle.diameter_mm, 1.4);
  EXPECT_EQ(hit.environment.safety_margin_mm, 0.25);
}

// A hit checks the targets against the airway lumen as a build does: random targets
// are drawn outside it (the same ones), and a target inside a bronchus is refused. (An
// entry once gave a hit no lumen: random targets fell in the airways, and differed.)
TEST_F(EnvironmentCacheTest, AHitDrawsTheRandomTargetsOfABuildAndRefusesOnesInTheLumen) {
  const EnvironmentBuildOptions o = cached("lumen");
  CaseFile random = *case_;
  TargetSpec spec;
  spec.kind = TargetSpec::Kind::Random;
  spec.key = "targets[0]";
  spec.count = 200;
  spec.seed = 3;
  spec.name_prefix = "random";
  random.targets = {spec};
  const BuiltEnvironment fresh = buildEnvironment(random);
  EXPECT_EQ(buildEnvironment(random, o).cache.outcome, Outcome::Miss);
  const BuiltEnvironment hit = buildEnvironment(random, o);
  ASSERT_EQ(hit.cache.outcome, Outcome::Hit);
  ASSERT_EQ(hit.targets.size(), fresh.targets.size());
  for (std::size_t i = 0; i < hit.targets.size(); ++i)
    EXPECT_EQ(hit.targets[i].ras, fresh.targets[i].ras) << hit.targets[i].name;

  ASSERT_TRUE(fresh_->airway_tree && !fresh_->airway_tree->nodes.empty());
  CaseFile in_lumen = *case_;
  TargetSpec point;
  point.kind = TargetSpec::Kind::Point;
  point.key = "targets[0]";
  point.name = "in-a-bronchus";
  point.ras = fresh_->airway_tree->nodes.front().ras;
  in_lumen.targets = {point};
  testing::expectInputError([&] { buildEnvironment(in_lumen); }, {"targets[0]", "airway lumen"});
  testing::expectInputError([&] { buildEnvironment(in_lumen, o); }, {"targets[0]", "airway lumen"});
}

TEST_F(EnvironmentCacheTest, AChangedInputByteOrBuildOptionMisses) {
  const std::string base = anatomyCacheKey(*case_, {});
  EXPECT_EQ(base.size(), 64U);
  EXPECT_EQ(anatomyCacheKey(*case_, {}), base);

  // One byte more in each anatomy input gives a new key (the key reads bytes; it
  // does not parse them).
  for (const fs::path* file : {&case_->airways.file, &case_->lung->file, &case_->vessels.file}) {
    SCOPED_TRACE(file->string());
    const fs::path copy = dir_->path() / ("copy-" + file->filename().string());
    fs::copy_file(*file, copy, fs::copy_options::overwrite_existing);
    CaseFile changed = *case_;
    (file == &case_->airways.file ? changed.airways.file
     : file == &case_->lung->file ? changed.lung->file
                                  : changed.vessels.file) = copy;
    EXPECT_EQ(anatomyCacheKey(changed, {}), base) << "the same bytes elsewhere share the key";
    std::ofstream(copy, std::ios::binary | std::ios::app) << '\0';
    EXPECT_NE(anatomyCacheKey(changed, {}), base);
  }
  CaseFile fissures = *case_;
  fissures.obstacles.fissures_are_obstacles = !fissures.obstacles.fissures_are_obstacles;
  EXPECT_NE(anatomyCacheKey(fissures, {}), base);
  CaseFile opened = *case_;
  opened.obstacles.min_vessel_diameter_mm = 1.5;
  EXPECT_NE(anatomyCacheKey(opened, {}), base);
  CaseFile scoped = *case_;
  scoped.bronchoscope.outer_diameter_mm = 4.0;
  EXPECT_NE(anatomyCacheKey(scoped, {}), base);
  CaseFile stiff = *case_;
  stiff.bronchoscope.min_bend_radius_mm = 20.0;
  EXPECT_NE(anatomyCacheKey(stiff, {}), base);
  CaseFile tolerant = *case_;
  tolerant.report.placement_tolerance_mm = 4.0;
  EXPECT_EQ(anatomyCacheKey(tolerant, {}), base) << "the report's tolerance shapes no anatomy";
  EnvironmentBuildOptions margin;
  margin.crop_margin_mm = 5.5;
  EXPECT_NE(anatomyCacheKey(*case_, margin), base);
  EnvironmentBuildOptions edges;
  edges.surface.target_edge_mm = 0.7;
  EXPECT_NE(anatomyCacheKey(*case_, edges), base);
  EnvironmentBuildOptions cap;
  cap.surface_max_edge_mm = 1.0;
  EXPECT_NE(anatomyCacheKey(*case_, cap), base);
  // The thread count does not change the result, so not the key either.
  EnvironmentBuildOptions threads;
  threads.threads = 1;
  EXPECT_EQ(anatomyCacheKey(*case_, threads), base);
}

// A damaged entry is found, reported, removed and rebuilt; it is never used.
TEST_F(EnvironmentCacheTest, TruncatedOrDamagedEntriesAreRebuiltNeverTrusted) {
  const EnvironmentBuildOptions o = cached("damage");
  const fs::path entry = buildEnvironment(*case_, o).cache.entry;
  const std::string whole = testing::readBytes(entry);
  ASSERT_GT(whole.size(), 1000U);
  const std::vector<std::pair<std::string, std::string>> damages = {
      {"truncated", whole.substr(0, whole.size() / 2)},
      {"header only", whole.substr(0, 40)},
      {"a flipped byte",
       [&] {
         std::string bytes = whole;
         bytes[bytes.size() / 3] = static_cast<char>(bytes[bytes.size() / 3] ^ 0x20);
         return bytes;
       }()},
      {"another file", std::string("not an entry at all\n")},
      {"empty", std::string()}};
  for (const auto& [what, bytes] : damages) {
    SCOPED_TRACE(what);
    testing::writeFile(entry, bytes);
    const BuiltEnvironment rebuilt = buildEnvironment(*case_, o);
    EXPECT_EQ(rebuilt.cache.outcome, Outcome::Rebuilt);
    EXPECT_NE(rebuilt.cache.note.find(entry.string()), std::string::npos) << rebuilt.cache.note;
    expectSameEnvironment(*fresh_, rebuilt);
    EnvironmentCache check(o.cache_dir, 1ULL << 40);
    std::string problem;
    EXPECT_TRUE(check.load(anatomyCacheKey(*case_, {}), &problem)) << "written anew: " << problem;
  }
  EnvironmentCache cache(o.cache_dir, 1ULL << 40);
  std::string problem;
  testing::writeFile(entry, testing::readBytes(entry).substr(0, whole.size() - 1));
  EXPECT_FALSE(cache.load(anatomyCacheKey(*case_, {}), &problem));
  EXPECT_NE(problem.find("truncated"), std::string::npos) << problem;
  EXPECT_FALSE(fs::exists(entry)) << "a damaged entry is removed";
}

// The target maps are entries of their own, written with the anatomy's: a hit takes
// the targets from them (what an entry says is what the targets are), a damaged one
// is read again and replaced, and the key follows the map's bytes and its role.
TEST_F(EnvironmentCacheTest, TargetMapsAreEntriesOfTheirOwn) {
  const EnvironmentBuildOptions o = cached("targets");
  buildEnvironment(*case_, o);
  const std::string anatomy_key = anatomyCacheKey(*case_, o);
  const EnvironmentCache cache(o.cache_dir, 1ULL << 40);
  const TargetSpec* spec = nullptr;
  for (const TargetSpec& t : case_->targets)
    if (t.kind == TargetSpec::Kind::FromLabel && spec == nullptr)
      spec = &t;
  ASSERT_NE(spec, nullptr) << "the phantom has a from_label target";
  const std::string key = targetMapCacheKey(anatomy_key, spec->key, spec->label);
  const fs::path entry = cache.targetMapEntryPath(key);
  std::string problem;
  std::optional<CachedTargetMap> stored = cache.loadTargetMap(key, &problem);
  ASSERT_TRUE(stored) << problem;
  EXPECT_EQ(stored->image.role, spec->key);
  EXPECT_LT(stored->voxels.data.size(), fresh_->reference_grid.voxelCount() / 100)
      << "the entry holds the map's bounding box, not the map";
  const BuiltEnvironment hit = buildEnvironment(*case_, o);
  EXPECT_EQ(hit.cache.outcome, Outcome::Hit);
  EXPECT_TRUE(hit.cache.note.empty()) << hit.cache.note;
  expectSameEnvironment(*fresh_, hit);

  // An entry whose voxels sit one voxel over: the hit's label targets move with it.
  CachedTargetMap moved = *stored;
  moved.voxels.grid.origin += moved.voxels.grid.direction.col(0) * moved.voxels.grid.spacing.x();
  cache.storeTargetMap(key, moved);
  const BuiltEnvironment shifted = buildEnvironment(*case_, o);
  ASSERT_EQ(shifted.targets.size(), fresh_->targets.size());
  int moved_targets = 0;
  for (std::size_t i = 0; i < shifted.targets.size(); ++i) {
    if (fresh_->targets[i].source.rfind("label", 0) != 0)
      continue;
    ++moved_targets;
    EXPECT_NEAR((shifted.targets[i].ras - fresh_->targets[i].ras).norm(),
                moved.voxels.grid.spacing.x(), 1e-9);
  }
  EXPECT_GT(moved_targets, 0);

  // Damaged: read again from the map, said in the note, and written anew.
  cache.storeTargetMap(key, *stored);
  std::string bytes = testing::readBytes(entry);
  bytes[bytes.size() - 5] = static_cast<char>(bytes[bytes.size() - 5] ^ 0x10);
  testing::writeFile(entry, bytes);
  const BuiltEnvironment repaired = buildEnvironment(*case_, o);
  EXPECT_EQ(repaired.cache.outcome, Outcome::Hit) << "the anatomy entry is whole";
  EXPECT_NE(repaired.cache.note.find(entry.string()), std::string::npos) << repaired.cache.note;
  expectSameEnvironment(*fresh_, repaired);
  EXPECT_TRUE(cache.loadTargetMap(key, &problem)) << "written anew: " << problem;

  // The key: the same bytes elsewhere share it; one byte more, or another role, not.
  LabelSource copy = spec->label;
  copy.file = dir_->path() / "copy-of-target-map.nii.gz";
  fs::copy_file(spec->label.file, copy.file, fs::copy_options::overwrite_existing);
  EXPECT_EQ(targetMapCacheKey(anatomy_key, spec->key, copy), key);
  EXPECT_NE(targetMapCacheKey(anatomy_key, "targets[9]", copy), key);
  EXPECT_NE(targetMapCacheKey(anatomyCacheKey(*case_, {}) + "x", spec->key, copy), key);
  std::ofstream(copy.file, std::ios::binary | std::ios::app) << '\0';
  EXPECT_NE(targetMapCacheKey(anatomy_key, spec->key, copy), key);
}

// The view anatomy (meshes and label maps for the views) round-trips bit for bit,
// its key follows the mesh settings, and a damaged entry is refused and removed.
TEST_F(EnvironmentCacheTest, ViewAnatomyEntriesRoundTripAndDamageIsRefused) {
  const EnvironmentBuildOptions o = cached("views");
  const EnvironmentCache cache(o.cache_dir, 1ULL << 40);
  CachedViewAnatomy views;
  views.lung_mesh = fresh_->environment.surface->mesh();
  views.vessel_mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5}};
  views.vessel_mesh.triangles = {{0, 1, 2}};
  GridGeometry g;
  g.size = {7, 5, 3};
  g.spacing = {0.5, 0.75, 1.25};
  g.origin = {-3.0, 2.0, 10.0};
  views.slice_labels = LabelVolume(g, 0);
  for (std::size_t i = 0; i < views.slice_labels.data.size(); ++i)
    views.slice_labels.data[i] = static_cast<std::uint8_t>((i * 13) % 7 < 3 ? 0 : i % 250);
  const std::string anatomy_key = anatomyCacheKey(*case_, o);
  const std::string key = viewAnatomyCacheKey(anatomy_key, 2.0, 1.0);
  EXPECT_NE(key, anatomy_key);
  EXPECT_NE(key, viewAnatomyCacheKey(anatomy_key, 2.0, 0.5));
  EXPECT_NE(key, viewAnatomyCacheKey(anatomy_key, 1.5, 1.0));
  EXPECT_EQ(key, viewAnatomyCacheKey(anatomy_key, 2.0, 1.0));
  EXPECT_FALSE(cache.loadViews(key, nullptr)) << "nothing stored yet";
  cache.storeViews(key, views);
  const fs::path entry = cache.viewsEntryPath(key);
  ASSERT_TRUE(fs::exists(entry));
  EXPECT_FALSE(cache.load(key, nullptr)) << "a views entry is not an anatomy entry";
  std::string problem;
  const std::optional<CachedViewAnatomy> back = cache.loadViews(key, &problem);
  ASSERT_TRUE(back) << problem;
  EXPECT_EQ(back->lung_mesh.vertices, views.lung_mesh.vertices);
  EXPECT_EQ(back->lung_mesh.triangles, views.lung_mesh.triangles);
  EXPECT_EQ(back->vessel_mesh.vertices, views.vessel_mesh.vertices);
  EXPECT_EQ(back->vessel_mesh.triangles, views.vessel_mesh.triangles);
  EXPECT_TRUE(back->slice_labels.grid.matches(views.slice_labels.grid, 0.0));
  EXPECT_EQ(back->slice_labels.data, views.slice_labels.data);
  const std::string whole = testing::readBytes(entry);
  std::string flipped = whole;
  flipped[whole.size() - 7] = static_cast<char>(flipped[whole.size() - 7] ^ 0x01);
  for (const std::string& damaged : {whole.substr(0, whole.size() - 3), flipped}) {
    testing::writeFile(entry, damaged);
    problem.clear();
    EXPECT_FALSE(cache.loadViews(key, &problem));
    EXPECT_NE(problem.find(entry.string()), std::string::npos) << problem;
    EXPECT_FALSE(fs::exists(entry)) << "a damaged entry is removed";
  }
}

// Over the limit, the least recently used entries go; nothing but entries is touched.
TEST_F(EnvironmentCacheTest, EvictionKeepsTheNewestWithinTheLimitAndNothingElse) {
  EnvironmentBuildOptions o = cached("evict");
  fs::create_directories(o.cache_dir);
  testing::writeFile(o.cache_dir / "notes.txt", "mine\n");
  testing::writeFile(o.cache_dir / (std::string(64, 'a') + ".txt"), "mine too\n");
  o.cache_max_bytes = 1;  // every older entry must go
  const fs::path first = buildEnvironment(*case_, o).cache.entry;
  EXPECT_TRUE(fs::exists(first)) << "the newest entry stays even above the limit";
  const EnvironmentCache cache(o.cache_dir, 1ULL << 40);
  const std::string views_key = viewAnatomyCacheKey(anatomyCacheKey(*case_, o), 2.0, 1.0);
  cache.storeViews(views_key, CachedViewAnatomy{});
  ASSERT_TRUE(fs::exists(cache.viewsEntryPath(views_key)));
  o.crop_margin_mm = 6.0;
  const BuiltEnvironment second = buildEnvironment(*case_, o);
  EXPECT_NE(second.cache.entry, first);
  EXPECT_TRUE(fs::exists(second.cache.entry));
  EXPECT_FALSE(fs::exists(first)) << "the older entry is evicted";
  EXPECT_FALSE(fs::exists(cache.viewsEntryPath(views_key))) << "views entries count too";
  EXPECT_TRUE(fs::exists(o.cache_dir / "notes.txt"));
  EXPECT_TRUE(fs::exists(o.cache_dir / (std::string(64, 'a') + ".txt")));
}

TEST_F(EnvironmentCacheTest, TheKdTreeClearanceAndAnEmptyFolderNameTurnItOff) {
  EnvironmentBuildOptions kd = cached("off");
  kd.clearance = ClearanceKind::KdTree;
  EXPECT_EQ(buildEnvironment(*case_, kd).cache.outcome, Outcome::Off);
  EXPECT_FALSE(fs::exists(kd.cache_dir));
  EXPECT_EQ(fresh_->cache.outcome, Outcome::Off);
}

// A cache folder that cannot be written costs the next run its speed, not this run.
TEST_F(EnvironmentCacheTest, AnUnwritableCacheIsANoteNotAFailure) {
  EnvironmentBuildOptions o;
  o.cache_dir = dir_->path() / "phantom" / "case.yaml" / "cache";  // below a file
  const BuiltEnvironment built = buildEnvironment(*case_, o);
  EXPECT_EQ(built.cache.outcome, Outcome::Miss);
  EXPECT_NE(built.cache.note.find("not stored"), std::string::npos) << built.cache.note;
  expectSameEnvironment(*fresh_, built);
}

}  // namespace
}  // namespace bullseye::pipeline
