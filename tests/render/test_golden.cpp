// Golden images of the four planning views on the seed-1 phantom, with a fixed,
// hand-built plan and funnel (independent of the planner and the funnel code, so a
// change there does not move the pictures; the full pipeline is tested in
// test_render_results.cpp). Baselines: tests/golden/*.png, 256x256;
// scripts/update-golden rewrites them deliberately.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "ingest/phantom.hpp"
#include "offscreen_context.hpp"
#include "pipeline/pipeline_test_support.hpp"
#include "render/golden_compare.hpp"
#include "report/render_inputs.hpp"
#include "views.hpp"

namespace bullseye::render {
namespace {

using testing::checkGolden;
using testing::compareImages;
using testing::GoldenTolerance;
using testing::ImageComparison;

constexpr int kSize = 256;

struct GoldenWorld {
  std::unique_ptr<OffscreenContext> context;
  pipeline::RenderInputs inputs;
  TargetScene target;   // with the fixed plan
  TargetScene no_plan;  // the same target, no plan found
};

// A straight plan from the airway wall point nearest the target, U = the facing
// triangles within 4.5 mm of p_1 (bullseye distance 4.5 - offset), R = 3 mm.
TargetScene fixedTarget(const AnatomyScene& anatomy, const Eigen::Vector3d& target_ras) {
  const TriangleMesh& wall = *anatomy.airway_wall;
  std::size_t nearest = 0;
  double best = 1e300;
  for (std::size_t t = 0; t < wall.triangleCount(); ++t) {
    const double d = (wall.centroid(t) - target_ras).norm();
    if (d < best) {
      best = d;
      nearest = t;
    }
  }
  TargetScene scene;
  scene.name = "nodule-1";
  scene.status = "found";
  scene.target = target_ras;
  scene.insertion_point = wall.centroid(nearest);
  scene.insertion_normal = wall.normal(nearest);
  const Eigen::Vector3d heading = (target_ras - scene.insertion_point).normalized();
  scene.insertion_direction = heading;
  Eigen::Matrix3d rotation;
  const Eigen::Vector3d x = heading.unitOrthogonal();
  rotation.col(0) = x;
  rotation.col(1) = heading.cross(x);
  rotation.col(2) = heading;
  Arc arc;
  arc.start = Pose(rotation, scene.insertion_point);
  arc.length = (target_ras - scene.insertion_point).norm();
  scene.plan = Plan({arc});
  scene.robustness_radius_mm = 3.0;
  const double u_radius = 4.5;
  for (std::size_t t = 0; t < wall.triangleCount(); ++t) {
    const Eigen::Vector3d offset = wall.centroid(t) - scene.insertion_point;
    const double lateral = (offset - offset.dot(heading) * heading).norm();
    if (offset.norm() < u_radius && wall.normal(t).dot(heading) > 0.0) {
      scene.valid_triangles.push_back(static_cast<int>(t));
      scene.boundary_distance_mm.push_back(u_radius - lateral);
    }
  }
  const double extension = 10.0;
  const int discs = 40;
  for (int i = 0; i <= discs; ++i) {
    const double s = -extension + (arc.length + extension) * i / discs;
    FunnelDisc disc;
    disc.centre = scene.insertion_point + s * heading;
    disc.tangent = heading;
    disc.radius_mm = u_radius * (1.0 - std::max(0.0, s) / arc.length) + 0.05 * std::min(0.0, s);
    scene.funnel.push_back(disc);
  }
  scene.history.push_back(
      {"nodule-1", {{0.01, 0.4}, {0.05, 1.5}, {0.2, 2.2}, {0.6, 3.0}, {1.0, 3.0}}});
  return scene;
}

// The scope's route to p_1 along the phantom's known airway tree: down the branches
// from the trachea to the one whose wall lies nearest p_1, a centreline point every
// millimetre, a fork where each branch begins.
void addFixedRoute(TargetScene& scene, const std::vector<pipeline::PhantomBranch>& branches) {
  const auto wallDistance = [&](const pipeline::PhantomBranch& b, const Eigen::Vector3d& p) {
    const Eigen::Vector3d ab = b.end - b.start;
    const double t = std::clamp((p - b.start).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return std::abs((p - (b.start + t * ab)).norm() - b.radius_mm);
  };
  std::size_t last = 0;
  for (std::size_t b = 1; b < branches.size(); ++b)
    if (wallDistance(branches[b], scene.insertion_point) <
        wallDistance(branches[last], scene.insertion_point))
      last = b;
  std::vector<std::size_t> chain = {last};
  while (branches[chain.back()].generation > 0) {
    const pipeline::PhantomBranch& child = branches[chain.back()];
    std::size_t parent = chain.back();
    for (std::size_t b = 0; b < branches.size(); ++b)
      if (branches[b].generation + 1 == child.generation &&
          (branches[b].end - child.start).norm() < 1e-6)
        parent = b;
    ASSERT_NE(parent, chain.back()) << "the phantom's branch " << chain.back() << " has no parent";
    chain.push_back(parent);
  }
  std::reverse(chain.begin(), chain.end());
  for (std::size_t c = 0; c < chain.size(); ++c) {
    const pipeline::PhantomBranch& b = branches[chain[c]];
    Eigen::Vector3d end = b.end;
    if (c + 1 == chain.size()) {  // to the foot of p_1 on the last branch's axis
      const Eigen::Vector3d ab = b.end - b.start;
      end = b.start +
            std::clamp((scene.insertion_point - b.start).dot(ab) / ab.squaredNorm(), 0.0, 1.0) * ab;
    }
    if (c > 0)
      scene.route_forks.push_back({scene.route_centreline.size(), b.generation});
    const int steps = std::max(1, static_cast<int>(std::ceil((end - b.start).norm())));
    for (int k = c == 0 ? 0 : 1; k <= steps; ++k)
      scene.route_centreline.push_back(b.start + (end - b.start) * k / steps);
  }
  scene.route_generation = branches[last].generation;
}

GoldenWorld& world() {
  static GoldenWorld* w = [] {
    unsetenv("DISPLAY");
    auto* out = new GoldenWorld;
    // CTest runs each test case in its own process, in parallel: each needs its own
    // phantom folder, or one process rewrites the files another is reading.
    static const pipeline::testing::TempDir phantom_dir("golden-phantom");
    const std::filesystem::path& dir = phantom_dir.path();
    pipeline::PhantomOptions options;
    options.seed = 1;
    options.write_dicom = false;
    options.write_nrrd = false;
    const pipeline::Phantom phantom = pipeline::generatePhantom(options);
    pipeline::writePhantom(phantom, dir, options);
    const nlohmann::json results = {{"format", "bullseye-results/1"},
                                    {"case_file", (dir / "case.yaml").string()},
                                    {"targets", nlohmann::json::array()}};
    out->inputs = pipeline::loadRenderInputs(results);
    out->target = fixedTarget(out->inputs.anatomy, phantom.nodule_list.front().centre);
    addFixedRoute(out->target, phantom.airway_branches);
    out->no_plan = out->target;
    out->no_plan.plan.reset();
    out->no_plan.status = "no_plan";
    out->no_plan.valid_triangles.clear();
    out->no_plan.boundary_distance_mm.clear();
    out->no_plan.funnel.clear();
    out->context = OffscreenContext::create(kSize, kSize);
    return out;
  }();
  return *w;
}

TEST(Golden, Bullseye) {
  GoldenWorld& w = world();
  const RgbImage image = renderBullseye(*w.context, w.inputs.anatomy, w.target);
  const std::string problem = checkGolden("bullseye", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, BullseyeWithoutPlan) {
  GoldenWorld& w = world();
  const RgbImage image = renderBullseye(*w.context, w.inputs.anatomy, w.no_plan);
  const std::string problem = checkGolden("bullseye_no_plan", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, Overview) {
  GoldenWorld& w = world();
  const RgbImage image = renderOverview(*w.context, w.inputs.anatomy, w.target);
  const std::string problem = checkGolden("overview", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, Slices) {
  GoldenWorld& w = world();
  const RgbImage image = renderSlices(*w.context, w.inputs.anatomy, w.target);
  const std::string problem = checkGolden("slices", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, SlicesFromLabelMapsWhenThereIsNoCt) {
  GoldenWorld& w = world();
  AnatomyScene labels_only = w.inputs.anatomy;
  labels_only.ct.reset();
  const RgbImage image = renderSlices(*w.context, labels_only, w.target);
  const std::string problem = checkGolden("slices_labels", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, Bronchoscopy) {
  GoldenWorld& w = world();
  ASSERT_GE(w.target.route_forks.size(), 2u);
  const RgbImage image = renderBronchoscopy(*w.context, w.inputs.anatomy, w.target);
  const std::string problem = checkGolden("bronchoscopy", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, BronchoscopyWithoutPlan) {
  GoldenWorld& w = world();
  const RgbImage image = renderBronchoscopy(*w.context, w.inputs.anatomy, w.no_plan);
  const std::string problem = checkGolden("bronchoscopy_no_plan", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(Golden, Chart) {
  GoldenWorld& w = world();
  const RgbImage image = renderConvergence(*w.context, w.target);
  const std::string problem = checkGolden("chart", image);
  EXPECT_TRUE(problem.empty()) << problem;
}

TEST(GoldenProperties, TwoRendersAreIdentical) {
  GoldenWorld& w = world();
  EXPECT_EQ(renderBullseye(*w.context, w.inputs.anatomy, w.target).pixels,
            renderBullseye(*w.context, w.inputs.anatomy, w.target).pixels);
  EXPECT_EQ(renderOverview(*w.context, w.inputs.anatomy, w.target).pixels,
            renderOverview(*w.context, w.inputs.anatomy, w.target).pixels);
  EXPECT_EQ(renderSlices(*w.context, w.inputs.anatomy, w.target).pixels,
            renderSlices(*w.context, w.inputs.anatomy, w.target).pixels);
  EXPECT_EQ(renderConvergence(*w.context, w.target).pixels,
            renderConvergence(*w.context, w.target).pixels);
}

// The comparison must catch the regressions it exists for.
TEST(GoldenProperties, AChangedColourMapFails) {
  if (testing::updatingGoldens())
    GTEST_SKIP() << "updating baselines";
  GoldenWorld& w = world();
  BullseyeViewOptions options;
  options.colours.high = {0.35, 0.0, 0.05};  // dark red instead of dark blue
  options.colours.mid = {0.85, 0.35, 0.2};
  const RgbImage image = renderBullseye(*w.context, w.inputs.anatomy, w.target, options);
  const RgbImage baseline = readPng(testing::goldenPath("bullseye"));
  EXPECT_FALSE(compareImages(baseline, image).matches(GoldenTolerance{}))
      << compareImages(baseline, image).describe();
}

TEST(GoldenProperties, AMovedCameraFails) {
  if (testing::updatingGoldens())
    GTEST_SKIP() << "updating baselines";
  GoldenWorld& w = world();
  BullseyeViewOptions zoomed;
  zoomed.extent_factor = 3.8;  // 9% wider field of view
  const RgbImage bullseye = renderBullseye(*w.context, w.inputs.anatomy, w.target, zoomed);
  EXPECT_FALSE(compareImages(readPng(testing::goldenPath("bullseye")), bullseye).matches({}));

  OverviewViewOptions turned;
  turned.tilt_toward_target_deg = 38.0;  // 3 degrees
  const RgbImage overview = renderOverview(*w.context, w.inputs.anatomy, w.target, turned);
  EXPECT_FALSE(compareImages(readPng(testing::goldenPath("overview")), overview).matches({}));
}

TEST(GoldenProperties, ToleranceAcceptsSmallNoiseButNotAOnePixelShift) {
  GoldenWorld& w = world();
  const RgbImage image = renderBullseye(*w.context, w.inputs.anatomy, w.target);
  RgbImage noisy = image;
  for (std::size_t i = 0; i < noisy.pixels.size(); i += 7)
    noisy.pixels[i] = static_cast<std::uint8_t>(std::min(255, noisy.pixels[i] + 10));
  EXPECT_TRUE(compareImages(image, noisy).matches({}));
  RgbImage shifted = image;
  for (int y = 0; y < image.height; ++y)
    for (int x = 1; x < image.width; ++x)
      for (int c = 0; c < 3; ++c)
        shifted.pixels[static_cast<std::size_t>((y * image.width + x) * 3 + c)] =
            image.pixels[static_cast<std::size_t>((y * image.width + x - 1) * 3 + c)];
  EXPECT_FALSE(compareImages(image, shifted).matches({}));
}

// R(alpha) for heading errors: thin rings in their own colour inside R's circle.
TEST(GoldenProperties, HeadingRingsAreDrawn) {
  GoldenWorld& w = world();
  TargetScene ringed = w.target;
  ringed.heading_rings = {{2.0, 0.8 * w.target.robustness_radius_mm},
                          {5.0, 0.5 * w.target.robustness_radius_mm}};
  const BullseyeViewOptions options;
  const auto ring_pixels = [&](const RgbImage& image) {
    int count = 0;
    for (std::size_t i = 0; i + 2 < image.pixels.size(); i += 3) {
      bool close = true;
      for (std::size_t c = 0; c < 3; ++c)
        close = close && std::abs(static_cast<double>(image.pixels[i + c]) -
                                  255.0 * options.ring_colour[c]) < 30.0;
      count += close ? 1 : 0;
    }
    return count;
  };
  EXPECT_LT(ring_pixels(renderBullseye(*w.context, w.inputs.anatomy, w.target)), 20);
  EXPECT_GT(ring_pixels(renderBullseye(*w.context, w.inputs.anatomy, ringed)), 200);
}

// A triangle valid only in part shows its valid pieces in the bullseye colours over
// its grey: U drawn as pieces (each triangle of U split at its edge midpoints) looks
// as U drawn whole in the bullseye and the overview, and (bullseye) unlike the wall
// without U.
TEST(GoldenProperties, ValidPiecesAreDrawnOverTheirTriangles) {
  GoldenWorld& w = world();
  const TriangleMesh& wall = *w.inputs.anatomy.airway_wall;
  TargetScene pieced = w.target;
  pieced.valid_triangles.clear();
  pieced.boundary_distance_mm.clear();
  for (std::size_t k = 0; k < w.target.valid_triangles.size(); ++k) {
    const auto t = static_cast<std::size_t>(w.target.valid_triangles[k]);
    const Eigen::Vector3d a = wall.corner(t, 0), b = wall.corner(t, 1), c = wall.corner(t, 2);
    const Eigen::Vector3d ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
    for (const auto& corners :
         {std::array<Eigen::Vector3d, 3>{a, ab, ca}, std::array<Eigen::Vector3d, 3>{ab, b, bc},
          std::array<Eigen::Vector3d, 3>{ca, bc, c}, std::array<Eigen::Vector3d, 3>{ab, bc, ca}})
      pieced.valid_pieces.push_back({corners, w.target.boundary_distance_mm[k]});
  }
  TargetScene bare = pieced;
  bare.valid_pieces.clear();
  const std::function<RgbImage(const TargetScene&)> views[] = {
      [&](const TargetScene& t) { return renderBullseye(*w.context, w.inputs.anatomy, t); },
      [&](const TargetScene& t) { return renderOverview(*w.context, w.inputs.anatomy, t); }};
  for (const auto& render : views) {
    const RgbImage whole = render(w.target);
    const RgbImage pieces = render(pieced);
    const RgbImage none = render(bare);
    const ImageComparison same = compareImages(whole, pieces);
    EXPECT_TRUE(same.matches({})) << same.describe();
    if (&render == &views[0]) {  // the overview shows U too small to tell
      const ImageComparison differs = compareImages(whole, none);
      EXPECT_FALSE(differs.matches({})) << "U must show in the view at all";
    }
  }
}

// The start-region view: U* in its plans' colours and R*'s circle about c; each of
// them shows (another split of U* between the plans, another R*, no region at all).
TEST(GoldenProperties, TheStartRegionViewShowsEachPlanAndRStar) {
  GoldenWorld& w = world();
  TargetScene region = w.target;
  TargetScene::StartRegion u;
  u.centre = w.target.insertion_point;
  u.normal = w.target.insertion_normal;
  u.radius_mm = 1.5 * w.target.robustness_radius_mm;
  u.plans = 2;
  u.triangles = w.target.valid_triangles;
  for (std::size_t k = 0; k < u.triangles.size(); ++k)
    u.triangle_plans.push_back(static_cast<int>(k % 2));
  region.start_region = u;
  TargetScene one_plan = region;
  one_plan.start_region->triangle_plans.assign(u.triangles.size(), 0);
  TargetScene wider = region;
  wider.start_region->radius_mm *= 1.3;
  TargetScene none = w.target;
  none.start_region.reset();
  const auto render = [&](const TargetScene& t) {
    return renderStartRegion(*w.context, w.inputs.anatomy, t);
  };
  const RgbImage shown = render(region);
  EXPECT_TRUE(compareImages(shown, render(region)).matches({})) << "deterministic";
  EXPECT_FALSE(compareImages(shown, render(one_plan)).matches({})) << "the plans must show";
  EXPECT_FALSE(compareImages(shown, render(wider)).matches({})) << "R* must show";
  EXPECT_FALSE(compareImages(shown, render(none)).matches({})) << "U* must show";
  EXPECT_FALSE(
      compareImages(shown, renderBullseye(*w.context, w.inputs.anatomy, region)).matches({}));
}

// The panels follow the route: a fork fewer is a panel fewer, and the exit panel draws
// the needle's heading.
TEST(GoldenProperties, TheBronchoscopyFollowsTheRouteAndTheHeading) {
  GoldenWorld& w = world();
  const RgbImage base = renderBronchoscopy(*w.context, w.inputs.anatomy, w.target);
  TargetScene fewer = w.target;
  fewer.route_forks.erase(fewer.route_forks.begin());
  EXPECT_FALSE(
      compareImages(base, renderBronchoscopy(*w.context, w.inputs.anatomy, fewer)).matches({}));
  TargetScene turned = w.target;
  turned.insertion_direction =
      (w.target.insertion_direction + 0.8 * w.target.insertion_direction.unitOrthogonal())
          .normalized();
  // The arrow is small at this size: any pixel that moved counts.
  EXPECT_FALSE(compareImages(base, renderBronchoscopy(*w.context, w.inputs.anatomy, turned))
                   .matches({16, 0.0}));
  TargetScene no_route = w.target;
  no_route.route_centreline.clear();
  no_route.route_forks.clear();
  EXPECT_FALSE(
      compareImages(base, renderBronchoscopy(*w.context, w.inputs.anatomy, no_route)).matches({}));
}

TEST(GoldenProperties, NoPlanDiffersFromThePlanView) {
  GoldenWorld& w = world();
  const RgbImage with = renderOverview(*w.context, w.inputs.anatomy, w.target);
  const RgbImage without = renderOverview(*w.context, w.inputs.anatomy, w.no_plan);
  EXPECT_FALSE(compareImages(with, without).matches({}));
}

// Wall between the camera and U (a fold, another branch, the near side of a narrow
// bronchus; lumen side toward the camera, so culling keeps it) does not hide U in the
// bullseye and the start-region views: both cut the scene just in front of U's
// shallowest corner. The occluder covers p_1 and lies in the views' depth slab, so
// without the cut both pictures would change.
TEST(GoldenProperties, WallInFrontOfTheStartRegionIsCutAway) {
  GoldenWorld& w = world();
  const TriangleMesh& wall = *w.inputs.anatomy.airway_wall;
  const Eigen::Vector3d& p1 = w.target.insertion_point;
  const Eigen::Vector3d& d = w.target.insertion_direction;
  double shallowest = 0.0;
  for (int t : w.target.valid_triangles)
    for (int k = 0; k < 3; ++k)
      shallowest = std::min(shallowest, (wall.corner(static_cast<std::size_t>(t), k) - p1).dot(d));
  const BullseyeViewOptions options;
  const double half_extent =
      std::max(options.extent_factor * w.target.robustness_radius_mm, options.min_half_extent_mm);
  const double depth = 0.5 * (shallowest - 0.05 * half_extent - 2.0 * half_extent);
  ASSERT_LT(depth, shallowest - 0.05 * half_extent);
  ASSERT_GT(depth, -2.0 * half_extent);
  // A triangle about p_1 at that depth, 3 mm across, its normal along d.
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  TriangleMesh occluded = wall;
  const Eigen::Vector3d centre = p1 + depth * d;
  const int first = static_cast<int>(occluded.vertices.size());
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * 3.14159265358979 * k / 3.0;
    occluded.vertices.push_back(centre + 3.0 * (std::cos(a) * e1 + std::sin(a) * e2));
  }
  occluded.triangles.push_back({first, first + 1, first + 2});
  ASSERT_GT(occluded.normal(occluded.triangleCount() - 1).dot(d), 0.99);
  AnatomyScene anatomy = w.inputs.anatomy;
  anatomy.airway_wall = std::make_shared<const TriangleMesh>(occluded);

  TargetScene region = w.target;
  TargetScene::StartRegion u;
  u.centre = p1;
  u.normal = w.target.insertion_normal;
  u.radius_mm = w.target.robustness_radius_mm;
  u.plans = 1;
  u.triangles = w.target.valid_triangles;
  u.triangle_plans.assign(u.triangles.size(), 0);
  region.start_region = u;
  const ImageComparison bullseye =
      compareImages(renderBullseye(*w.context, w.inputs.anatomy, w.target),
                    renderBullseye(*w.context, anatomy, w.target));
  EXPECT_TRUE(bullseye.matches({})) << bullseye.describe();
  const ImageComparison start_region =
      compareImages(renderStartRegion(*w.context, w.inputs.anatomy, region),
                    renderStartRegion(*w.context, anatomy, region));
  EXPECT_TRUE(start_region.matches({})) << start_region.describe();
  // Behind the cut, the same triangle does show: the test can tell.
  TriangleMesh behind = occluded;
  for (int k = 0; k < 3; ++k)
    behind.vertices[static_cast<std::size_t>(first + k)] +=
        (shallowest - 0.02 * half_extent - depth) * d;
  AnatomyScene visible = w.inputs.anatomy;
  visible.airway_wall = std::make_shared<const TriangleMesh>(behind);
  EXPECT_FALSE(compareImages(renderBullseye(*w.context, w.inputs.anatomy, w.target),
                             renderBullseye(*w.context, visible, w.target))
                   .matches({}));
}

}  // namespace
}  // namespace bullseye::render
