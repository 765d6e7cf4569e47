// The whole path: phantom -> iteration-budget plan -> results.json -> PNGs + index.json.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "formats/file_names.hpp"
#include "image.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/image_io.hpp"
#include "ingest/phantom.hpp"
#include "ingest/resample.hpp"
#include "jobs/planning_job.hpp"
#include "pipeline/pipeline_test_support.hpp"
#include "report/render_inputs.hpp"
#include "report/render_results.hpp"
#include "report/view_anatomy.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

struct Planned {
  nlohmann::json results;
  std::shared_ptr<const InsertionSurface> surface;  // the planner's
};

const Planned& planned() {
  static const Planned p = [] {
    unsetenv("DISPLAY");
    // One folder per test process: CTest runs the cases of this file in parallel.
    static const testing::TempDir phantom_dir("render-results-phantom");
    const fs::path& dir = phantom_dir.path();
    PhantomOptions phantom_options;
    phantom_options.write_dicom = false;
    phantom_options.write_nrrd = false;
    writePhantom(generatePhantom(phantom_options), dir, phantom_options);
    const CaseFile case_file = loadCaseFile(dir / "case.yaml");
    const BuiltEnvironment built = buildEnvironment(case_file);
    PlanJobOptions options = planJobOptionsFromCase(case_file);
    options.max_iterations = 3000;
    options.budget_s = 1000.0;
    options.threads = 1;
    options.seed = 1;
    return Planned{resultsJson(case_file, built, options, planTargets(built, options)),
                   built.environment.surface};
  }();
  return p;
}

const nlohmann::json& plannedResults() {
  return planned().results;
}

TEST(RenderResults, WritesEveryViewOfEveryTargetAndAnIndex) {
  const fs::path out = fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "render-results";
  RenderOptions options;
  options.width = 160;
  options.height = 128;
  const nlohmann::json index = renderResults(plannedResults(), options, out);
  EXPECT_EQ(index["format"], "bullseye-renders/1");
  EXPECT_EQ(index["size"], nlohmann::json::array({160, 128}));
  ASSERT_EQ(index["targets"].size(), plannedResults()["targets"].size());
  for (const auto& target : index["targets"]) {
    ASSERT_EQ(target["views"].size(), 6U);
    for (const std::string view :
         {"bullseye", "region", "overview", "slices", "bronchoscopy", "chart"}) {
      const std::string file = target["views"][view];
      EXPECT_EQ(file, fileStem(target["name"]) + "_" + view + ".png");
      const render::RgbImage image = render::readPng(out / file);
      EXPECT_EQ(image.width, 160);
      // The bronchoscopy strip keeps the rows of panels it fills.
      if (view == "bronchoscopy") {
        EXPECT_GT(image.height, 0);
        EXPECT_LE(image.height, 128);
      } else {
        EXPECT_EQ(image.height, 128);
      }
    }
  }
  for (const std::string key :
       {"load", "context", "bullseye", "region", "overview", "slices", "bronchoscopy", "chart"})
    EXPECT_TRUE(index["milliseconds"].contains(key)) << key;
  EXPECT_TRUE(fs::exists(out / "index.json"));
  // No staging folder is left beside the output.
  for (const auto& entry : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(entry.path().filename().string().find(".render-results.partial"), std::string::npos);
}

// Each planned target's route reaches the views: its centreline and forks as
// results.json has them, and a strip of more than one row of panels for a deep one.
TEST(RenderResults, TheRouteReachesTheBronchoscopyView) {
  const RenderInputs inputs = loadRenderInputs(plannedResults());
  const nlohmann::json& targets = plannedResults()["targets"];
  ASSERT_EQ(inputs.targets.size(), targets.size());
  int routed = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const nlohmann::json& route = targets[i]["route"];
    if (!route.is_object() || !route.value("found", false))
      continue;
    ++routed;
    const render::TargetScene& scene = inputs.targets[i];
    ASSERT_EQ(scene.route_centreline.size(), route["centreline_ras"].size());
    EXPECT_EQ(scene.route_forks.size(), route["forks"].size());
    EXPECT_EQ(scene.route_generation, route["generation"].get<int>());
    EXPECT_DOUBLE_EQ(scene.route_centreline.back().x(),
                     route["centreline_ras"].back()[0].get<double>());
  }
  EXPECT_GE(routed, 1);
}

// plan and demo hand the renderer their own surface instead of rebuilding the case:
// the pictures must not change.
TEST(RenderResults, ThePlannersSurfaceGivesTheSameImagesAsRebuildingIt) {
  RenderOptions options;
  options.width = 128;
  options.height = 128;
  options.views = {"bullseye", "overview"};
  const fs::path out = fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "render-reused-surface";
  const nlohmann::json rebuilt = renderResults(plannedResults(), options, out / "rebuilt");
  options.inputs.surface = planned().surface;
  const nlohmann::json reused = renderResults(plannedResults(), options, out / "reused");
  ASSERT_EQ(rebuilt["targets"].size(), reused["targets"].size());
  for (std::size_t t = 0; t < rebuilt["targets"].size(); ++t) {
    for (const std::string view : {"bullseye", "overview"}) {
      const std::string file = rebuilt["targets"][t]["views"][view];
      EXPECT_EQ(render::readPng(out / "rebuilt" / file).pixels,
                render::readPng(out / "reused" / file).pixels)
          << file;
    }
  }
}

// The same anatomy, bit for bit: the wall, the meshes, the label maps and the CT.
void expectSameAnatomy(const RenderInputs& direct, const RenderInputs& cached) {
  const render::AnatomyScene& a = direct.anatomy;
  const render::AnatomyScene& b = cached.anatomy;
  for (const auto& [x, y] :
       {std::pair{a.airway_wall, b.airway_wall}, {a.lung, b.lung}, {a.vessels, b.vessels}}) {
    ASSERT_TRUE(x && y);
    EXPECT_EQ(x->vertices, y->vertices);
    EXPECT_EQ(x->triangles, y->triangles);
  }
  ASSERT_TRUE(a.slice_labels && b.slice_labels);
  EXPECT_TRUE(a.slice_labels->grid.matches(b.slice_labels->grid, 0.0));
  EXPECT_EQ(a.slice_labels->data, b.slice_labels->data);
  ASSERT_TRUE(a.ct && b.ct);
  EXPECT_EQ(a.ct->data, b.ct->data);
}

// Through the environment cache, the views get what reading and meshing the case
// gives, bit for bit: on the miss that fills it, on the hit, and after a damaged
// views entry was replaced.
TEST(RenderResults, TheEnvironmentCacheGivesTheViewsTheSameAnatomy) {
  const RenderInputs direct = loadRenderInputs(plannedResults());
  const testing::TempDir cache_dir("render-inputs-cache");
  RenderInputOptions options;
  options.environment.cache_dir = cache_dir.path();
  auto expectSame = [&](const RenderInputs& cached) { expectSameAnatomy(direct, cached); };
  auto viewsEntries = [&] {
    std::vector<fs::path> entries;
    for (const auto& item : fs::directory_iterator(cache_dir.path())) {
      if (item.path().extension() == ".bullseye-views")
        entries.push_back(item.path());
    }
    return entries;
  };
  {
    SCOPED_TRACE("miss");
    const RenderInputs miss = loadRenderInputs(plannedResults(), options);
    expectSame(miss);
    EXPECT_TRUE(miss.cache_problems.empty());
  }
  const std::vector<fs::path> entries = viewsEntries();
  ASSERT_EQ(entries.size(), 1U);
  const std::string whole = testing::readBytes(entries[0]);
  {
    SCOPED_TRACE("hit");
    const RenderInputs hit = loadRenderInputs(plannedResults(), options);
    expectSame(hit);
    EXPECT_TRUE(hit.cache_problems.empty());
  }
  testing::writeFile(entries[0], whole.substr(0, whole.size() / 2));
  {
    SCOPED_TRACE("damaged entry");
    const RenderInputs rebuilt = loadRenderInputs(plannedResults(), options);
    expectSame(rebuilt);
    ASSERT_EQ(rebuilt.cache_problems.size(), 1U) << "a damaged entry is said, not hidden";
    EXPECT_NE(rebuilt.cache_problems[0].find(entries[0].filename().string()), std::string::npos)
        << rebuilt.cache_problems[0];
    EXPECT_NE(rebuilt.cache_problems[0].find("rebuilt"), std::string::npos);
  }
  EXPECT_EQ(testing::readBytes(entries[0]), whole) << "the damaged entry is written anew";
}

// plan and demo start the view anatomy in the background before the ingest: the
// views get exactly what loading it when rendering gives, with and without the
// cache; it is taken once, only for its own case and settings, and one that is
// never taken stops and goes away.
TEST(RenderResults, AViewAnatomyStartedInTheBackgroundIsTheSame) {
  const RenderInputs direct = loadRenderInputs(plannedResults());
  const CaseFile case_file = loadCaseFile(plannedResults()["case_file"].get<std::string>());
  const testing::TempDir cache_dir("render-inputs-prefetch-cache");
  for (const bool cached : {false, true, true}) {
    SCOPED_TRACE(cached);
    RenderInputOptions options;
    if (cached)
      options.environment.cache_dir = cache_dir.path();
    options.views = std::make_shared<ViewAnatomyPrefetch>(case_file, options);
    const RenderInputs background = loadRenderInputs(plannedResults(), options);
    expectSameAnatomy(direct, background);
    EXPECT_TRUE(background.cache_problems.empty());
    EXPECT_THROW(loadRenderInputs(plannedResults(), options), std::logic_error) << "taken twice";
  }
  RenderInputOptions other;
  other.views = std::make_shared<ViewAnatomyPrefetch>(case_file, RenderInputOptions{});
  other.lung_edge_mm = 3.0;
  EXPECT_THROW(loadRenderInputs(plannedResults(), other), std::logic_error);
  // Never taken: stopped at its next step, then joined.
  { const ViewAnatomyPrefetch unused(case_file, RenderInputOptions{}); }
}

// The slice labels hold each of the case's maps as its bit, voxel for voxel.
TEST(RenderResults, TheSliceLabelsHoldTheLungAirwayAndVesselMapsAsBits) {
  const RenderInputs inputs = loadRenderInputs(plannedResults());
  ASSERT_TRUE(inputs.anatomy.slice_labels);
  const LabelVolume& labels = *inputs.anatomy.slice_labels;
  const CaseFile case_file = loadCaseFile(plannedResults()["case_file"].get<std::string>());
  const LabelVolume lung = readLabelVolume(case_file.lung->file);
  const LabelVolume airways = readLabelVolume(case_file.airways.file);
  const LabelVolume vessels = readLabelVolume(case_file.vessels.file);
  ASSERT_TRUE(labels.grid.matches(lung.grid, 0.0));
  ASSERT_EQ(labels.data.size(), airways.data.size());
  ASSERT_EQ(labels.data.size(), vessels.data.size());
  std::size_t mismatches = 0;
  std::size_t with_bits[3] = {0, 0, 0};
  for (std::size_t i = 0; i < labels.data.size(); ++i) {
    const int expected = (lung.data[i] != 0 ? render::slice_label::kLung : 0) |
                         (airways.data[i] != 0 ? render::slice_label::kAirway : 0) |
                         (vessels.data[i] != 0 ? render::slice_label::kVessel : 0);
    mismatches += labels.data[i] != expected;
    for (int b = 0; b < 3; ++b)
      with_bits[b] += (labels.data[i] >> b) & 1;
  }
  EXPECT_EQ(mismatches, 0U);
  for (int b = 0; b < 3; ++b)
    EXPECT_GT(with_bits[b], 0U) << "bit " << b;
}

// A vessel map on another grid (a case with `resample: nearest`) goes into the slice
// labels as the slice view would sample it: by its nearest voxel on the lung's grid.
TEST(RenderResults, AMapOnAnotherGridIsResampledIntoTheSliceLabels) {
  CaseFile changed = loadCaseFile(plannedResults()["case_file"].get<std::string>());
  const LabelVolume vessels = readLabelVolume(changed.vessels.file);
  GridGeometry shifted = vessels.grid;
  shifted.origin += 0.6 * shifted.direction * shifted.spacing;
  const LabelVolume moved = resampleNearest(vessels, shifted);
  const testing::TempDir dir("view-anatomy-resampled");
  const fs::path moved_file = dir.path() / "vessels-shifted.nii.gz";
  writeLabelVolume(moved, moved_file);
  changed.vessels.file = moved_file;
  changed.resample = ResampleMode::Nearest;
  RenderInputOptions options;
  options.build_meshes = false;
  std::vector<std::string> problems;
  const CachedViewAnatomy views = loadViewAnatomy(changed, options, problems);
  ASSERT_FALSE(views.slice_labels.grid.matches(moved.grid, 1e-3));
  const LabelVolume expected = resampleNearest(moved, views.slice_labels.grid);
  std::size_t mismatches = 0;
  std::size_t vessel_voxels = 0;
  for (std::size_t i = 0; i < expected.data.size(); ++i) {
    const bool vessel = (views.slice_labels.data[i] & render::slice_label::kVessel) != 0;
    mismatches += vessel != (expected.data[i] != 0);
    vessel_voxels += vessel;
  }
  EXPECT_EQ(mismatches, 0U);
  EXPECT_GT(vessel_voxels, 0U);
  EXPECT_TRUE(views.lung_mesh.triangles.empty()) << "no meshes asked for";
}

TEST(RenderResults, ATargetWithoutAPlanStillRenders) {
  nlohmann::json results = plannedResults();
  results["targets"][0]["plan"] = nullptr;
  results["targets"][0]["evaluation"] = nullptr;
  results["targets"][0]["start_region"] = nullptr;
  results["targets"][0]["status"] = "no_plan";
  RenderOptions options;
  options.width = 96;
  options.height = 96;
  options.views = {"bullseye", "chart"};
  const nlohmann::json index =
      renderResults(results, options, fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "render-no-plan");
  EXPECT_EQ(index["targets"][0]["views"].size(), 2U);
}

// The valid pieces of U's partial triangles travel from the results to the views:
// the seed-1 phantom plan of nodule-1 has one such triangle.
TEST(RenderResults, TheValidPiecesOfPartialTrianglesReachTheViews) {
  const nlohmann::json& results = plannedResults();
  const RenderInputs inputs = loadRenderInputs(results);
  std::size_t pieces = 0;
  for (std::size_t t = 0; t < inputs.targets.size(); ++t) {
    const nlohmann::json& e = results["targets"][t]["evaluation"];
    const auto& scene = inputs.targets[t];
    ASSERT_EQ(scene.valid_pieces.size(), e["valid_pieces"].size());
    std::set<int> partial(e["partial_triangles"].begin(), e["partial_triangles"].end());
    EXPECT_EQ(partial.empty(), e["valid_pieces"].empty());
    for (std::size_t k = 0; k < scene.valid_pieces.size(); ++k) {
      const nlohmann::json& piece = e["valid_pieces"][k];
      EXPECT_EQ(partial.count(piece["triangle"].get<int>()), 1U) << "a piece of a partial triangle";
      EXPECT_EQ(scene.valid_pieces[k].boundary_distance_mm, piece["boundary_distance_mm"]);
      for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < 3; ++i)
          EXPECT_EQ(scene.valid_pieces[k].corners[c][static_cast<Eigen::Index>(i)],
                    piece["corners_ras"][c][i].get<double>());
    }
    pieces += scene.valid_pieces.size();
  }
  EXPECT_GT(pieces, 0U) << "the phantom's plans should have a partial triangle";
  nlohmann::json broken = results;
  for (nlohmann::json& t : broken["targets"]) {
    if (!t["evaluation"]["valid_pieces"].empty())
      t["evaluation"]["valid_pieces"][0]["corners_ras"].erase(0);
  }
  testing::expectInputError([&] { loadRenderInputs(broken); },
                            {"results.json: targets[",
                             "].evaluation.valid_pieces[0].corners_ras: must be three corners"});
}

TEST(RenderResults, BadInputsAreClearErrors) {
  EXPECT_THROW(parseRenderViews("bullseye,3d"), InputError);
  EXPECT_EQ(parseRenderViews("chart,bullseye,chart"),
            (std::vector<std::string>{"chart", "bullseye"}));
  EXPECT_THROW(renderResults(nlohmann::json{{"format", "other"}}, {}, "/tmp/unused"), InputError);
  nlohmann::json broken = plannedResults();
  broken["targets"][0]["evaluation"]["valid_triangles"] = "many";
  EXPECT_THROW(loadRenderInputs(broken), InputError);
  // A result rendered against another case's (or version's) airway wall.
  nlohmann::json elsewhere = plannedResults();
  const std::uint64_t triangles = elsewhere["environment"]["surface_triangles"];
  elsewhere["environment"]["surface_triangles"] = triangles + 1;
  RenderInputOptions reuse;
  reuse.surface = planned().surface;
  testing::expectInputError([&] { loadRenderInputs(elsewhere, reuse); },
                            {"environment.surface_triangles", std::to_string(triangles)});
  EXPECT_EQ(fileStem("left lobe/1"), "left_lobe_1");
}

}  // namespace
}  // namespace bullseye::pipeline
