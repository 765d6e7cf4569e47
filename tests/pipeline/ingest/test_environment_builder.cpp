#include "ingest/environment_builder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ingest/image_io.hpp"
#include "ingest/inspect_report.hpp"
#include "ingest/phantom.hpp"
#include "ingest/surface_tools.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::expectInputError;
using testing::TempDir;
using testing::writeFile;

// One small phantom per test process, written once.
class PhantomCase : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>("env-builder");
    phantom_ = std::make_unique<Phantom>(generatePhantom({}));
    writePhantom(*phantom_, dir_->path() / "ph");
  }
  static void TearDownTestSuite() {
    phantom_.reset();
    dir_.reset();
  }
  static fs::path ph() { return dir_->path() / "ph"; }
  static std::string caseText(const std::string& ct, const std::string& extra = "") {
    return "case_id: t\n" + (ct.empty() ? std::string() : "ct: " + ct + "\n") +
           "segmentations:\n  airways: " + (ph() / "airways.nii.gz").string() +
           "\n  vessels: " + (ph() / "vessels.nii.gz").string() +
           "\n  lung: " + (ph() / "lung.nii.gz").string() + "\n" + extra;
  }
  static BuiltEnvironment build(const std::string& text) {
    return buildEnvironment(parseCaseFile(text, ph(), "case.yaml"));
  }

  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<Phantom> phantom_;
};
std::unique_ptr<TempDir> PhantomCase::dir_;
std::unique_ptr<Phantom> PhantomCase::phantom_;

TEST_F(PhantomCase, BuildsAnEnvironmentWithSurfaceObstaclesAndTargets) {
  const BuiltEnvironment env = buildEnvironment(loadCaseFile(ph() / "case.yaml"));
  EXPECT_TRUE(env.reference_grid.matches(phantom_->ct.grid));
  EXPECT_GT(env.surface.triangles, 1000u);
  EXPECT_GT(env.surface.outward_fraction, 0.9);
  ASSERT_EQ(env.targets.size(), phantom_->nodule_list.size());
  for (std::size_t i = 0; i < env.targets.size(); ++i) {
    EXPECT_LT((env.targets[i].ras - phantom_->nodule_list[i].centre).norm(), 1.6);
    EXPECT_GT(env.targets[i].clearance_mm, 3.0);
    EXPECT_TRUE(env.environment.isFree(env.targets[i].ras));
  }
  // Airway lumen is free, vessels and the world outside the lung are not.
  const auto& airway = phantom_->airway_branches[3];
  EXPECT_GT(env.environment.clearance->clearance(0.5 * (airway.start + airway.end)), 0.5);
  const auto& vessel = phantom_->vessel_branches[2];
  EXPECT_LT(env.environment.clearance->clearance(0.5 * (vessel.start + vessel.end)), 0.5);
  EXPECT_EQ(env.environment.clearance->clearance(Eigen::Vector3d(0, -100, 0)), 0.0);
  // Normals point out of the lumen: a step along the normal leaves the airway.
  const auto& surface = *env.environment.surface;
  int outward = 0;
  for (std::size_t t = 0; t < surface.triangleCount(); ++t) {
    const Eigen::Vector3d p =
        surface.mesh().centroid(t) + 1.0 * surface.normal(static_cast<int>(t));
    const Eigen::Vector3d ijk = phantom_->airways.grid.indexFromRas(p);
    outward += phantom_->airways.at(static_cast<int>(std::lround(ijk.x())),
                                    static_cast<int>(std::lround(ijk.y())),
                                    static_cast<int>(std::lround(ijk.z()))) == 0;
  }
  EXPECT_GT(outward, static_cast<int>(0.9 * surface.triangleCount()));
  EXPECT_FALSE(env.stages.empty());
}

// The builder caps the wall's edges at twice the airway map's finest spacing, so R
// sees the wall at the voxel size rather than the mesher's; a cap of the caller's
// choosing applies too.
TEST_F(PhantomCase, TheWallsEdgesAreCappedAtTwiceTheVoxelSize) {
  const CaseFile c = loadCaseFile(ph() / "case.yaml");
  const auto longestEdge = [](const TriangleMesh& mesh) {
    double longest = 0.0;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
      for (int k = 0; k < 3; ++k)
        longest = std::max(longest, (mesh.corner(t, k) - mesh.corner(t, (k + 1) % 3)).norm());
    return longest;
  };
  const double cap = 2.0 * phantom_->airways.grid.spacing.minCoeff();
  const BuiltEnvironment env = buildEnvironment(c);
  EXPECT_LE(longestEdge(env.environment.surface->mesh()), cap + 1e-9);
  EnvironmentBuildOptions finer;
  finer.surface_max_edge_mm = 0.5 * cap;
  const BuiltEnvironment fine = buildEnvironment(c, finer);
  EXPECT_LE(longestEdge(fine.environment.surface->mesh()), 0.5 * cap + 1e-9);
  EXPECT_GT(fine.environment.surface->triangleCount(), env.environment.surface->triangleCount());
}

TEST_F(PhantomCase, NiftiNrrdAndDicomCtGiveTheSameEnvironment) {
  const BuiltEnvironment a = build(caseText((ph() / "ct.nii.gz").string()));
  const BuiltEnvironment b = build(caseText((ph() / "ct.nrrd").string()));
  const BuiltEnvironment c = build(caseText((ph() / "dicom").string()));
  for (const BuiltEnvironment* e : {&b, &c}) {
    EXPECT_TRUE(e->reference_grid.matches(a.reference_grid, 1e-4))
        << e->reference_grid.describe() << " vs " << a.reference_grid.describe();
    EXPECT_TRUE(e->domain_grid.matches(a.domain_grid, 1e-4));
    EXPECT_EQ(e->obstacle_voxels, a.obstacle_voxels);
    EXPECT_EQ(e->lung_voxels, a.lung_voxels);
    EXPECT_EQ(e->surface.triangles, a.surface.triangles);
  }
  // And the label maps as NRRD give the same obstacles.
  writeLabelVolume(phantom_->vessels, ph() / "vessels.nrrd");
  const std::string text =
      "case_id: t\nsegmentations:\n  airways: airways.nii.gz\n  vessels: vessels.nrrd\n  lung: "
      "lung.nii.gz\n";
  EXPECT_EQ(build(text).obstacle_voxels, a.obstacle_voxels);
}

TEST_F(PhantomCase, PermutedAndFlippedAxesGiveTheSameRasSurface) {
  // Re-store every label map with axes permuted (i<-k, j<-i, k<-j) and i flipped:
  // the same voxels in RAS, a non-identity direction matrix.
  auto permute = [](const LabelVolume& v) {
    GridGeometry g;
    const Eigen::Vector3i n = v.grid.size;
    g.size = Eigen::Vector3i(n.z(), n.x(), n.y());
    g.spacing = Eigen::Vector3d(v.grid.spacing.z(), v.grid.spacing.x(), v.grid.spacing.y());
    // new (a, b, c) <- old (i = b, j = c, k = n.z - 1 - a)
    g.direction.col(0) = -v.grid.direction.col(2);
    g.direction.col(1) = v.grid.direction.col(0);
    g.direction.col(2) = v.grid.direction.col(1);
    g.origin = v.grid.rasFromIndex(Eigen::Vector3d(0, 0, n.z() - 1));
    LabelVolume out(g, 0);
    for (int c = 0; c < g.size.z(); ++c)
      for (int b = 0; b < g.size.y(); ++b)
        for (int a = 0; a < g.size.x(); ++a)
          out.at(a, b, c) = v.at(b, c, n.z() - 1 - a);
    return out;
  };
  writeLabelVolume(permute(phantom_->airways), ph() / "p-airways.nii.gz");
  writeLabelVolume(permute(phantom_->vessels), ph() / "p-vessels.nii.gz");
  writeLabelVolume(permute(phantom_->lung), ph() / "p-lung.nii.gz");
  const BuiltEnvironment a = build(caseText(""));
  const BuiltEnvironment p = build(
      "case_id: p\nsegmentations:\n  airways: p-airways.nii.gz\n  vessels: p-vessels.nii.gz\n  "
      "lung: p-lung.nii.gz\n");
  EXPECT_FALSE(p.reference_grid.direction.isIdentity());
  EXPECT_EQ(p.obstacle_voxels, a.obstacle_voxels);
  EXPECT_NEAR(p.surface.area_mm2, a.surface.area_mm2, 0.02 * a.surface.area_mm2);
  EXPECT_LT((p.surface.centroid - a.surface.centroid).norm(), 1.0);
  EXPECT_LT((p.surface.bounds_min - a.surface.bounds_min).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LT((p.surface.bounds_max - a.surface.bounds_max).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GT(p.surface.outward_fraction, 0.9);
  const Eigen::Vector3d q(40.0, -20.0, 0.0);
  EXPECT_NEAR(p.environment.clearance->clearance(q), a.environment.clearance->clearance(q), 1e-3);
}

TEST_F(PhantomCase, MismatchedGridsAreRefusedUnlessResampled) {
  LabelVolume shifted = phantom_->vessels;
  shifted.grid.origin += Eigen::Vector3d(0.5, 0, 0);
  writeLabelVolume(shifted, ph() / "shifted.nii.gz");
  const std::string text =
      "case_id: t\nsegmentations:\n  airways: airways.nii.gz\n  vessels: shifted.nii.gz\n  lung: "
      "lung.nii.gz\n";
  expectInputError([&] { build(text); },
                   {"shifted.nii.gz", "does not match the reference grid", "airways.nii.gz",
                    "origin (-129.500", "origin (-130.000", "resample: nearest"});
  const BuiltEnvironment r = build(text + "resample: nearest\n");
  EXPECT_GT(r.obstacle_voxels, 0u);
  EXPECT_TRUE(r.images[2].resampled);
}

TEST_F(PhantomCase, BadTargetsAndInputsNameTheProblem) {
  expectInputError([&] { build(caseText("", "targets:\n  - {name: far, ras: [0, 0, 900]}\n")); },
                   {"targets[0]", "target 'far'", "outside the image"});
  expectInputError([&] { build(caseText("", "targets:\n  - {name: heart, ras: [0, -30, 0]}\n")); },
                   {"target 'heart'", "outside the lung"});
  // A point on an airway branch's axis: inside the lumen, where no plan can end.
  const auto& airway = phantom_->airway_branches[1];
  const Eigen::Vector3d in_lumen = 0.5 * (airway.start + airway.end);
  ASSERT_TRUE(insideMask(phantom_->airways, in_lumen));
  expectInputError(
      [&] {
        build(caseText("", "targets:\n  - {name: bronchus, ras: [" + std::to_string(in_lumen.x()) +
                               ", " + std::to_string(in_lumen.y()) + ", " +
                               std::to_string(in_lumen.z()) + "]}\n"));
      },
      {"targets[0]", "target 'bronchus'", "inside the airway lumen"});
  const auto& v = phantom_->vessel_branches[1];
  const Eigen::Vector3d in_vessel = 0.5 * (v.start + v.end);
  expectInputError(
      [&] {
        build(caseText("", "targets:\n  - {name: vessel, ras: [" + std::to_string(in_vessel.x()) +
                               ", " + std::to_string(in_vessel.y()) + ", " +
                               std::to_string(in_vessel.z()) + "]}\n"));
      },
      {"target 'vessel'", "obstacle"});
  expectInputError([&] { build(caseText("", "limits: {max_voxels: 1000}\n")); },
                   {"airways.nii.gz", "limit of 1000"});
  LabelVolume empty = phantom_->airways;
  std::fill(empty.data.begin(), empty.data.end(), 0);
  writeLabelVolume(empty, ph() / "no-airways.nii.gz");
  expectInputError(
      [&] {
        build(
            "case_id: t\nsegmentations:\n  airways: no-airways.nii.gz\n  vessels: vessels.nii.gz\n "
            " lung: lung.nii.gz\n");
      },
      {"no-airways.nii.gz", "empty"});
  expectInputError(
      [&] {
        build(
            "case_id: t\nsegmentations:\n  airways: nowhere.nii.gz\n  vessels: vessels.nii.gz\n  "
            "lung: lung.nii.gz\n");
      },
      {"nowhere.nii.gz", "file not found"});
}

// A segmentation with nothing near the lung (another patient's, another frame's) is
// refused by name instead of being planned around as if it were no obstacle at all.
TEST_F(PhantomCase, SegmentationsAwayFromTheLungAreRefused) {
  LabelVolume stray = phantom_->vessels;
  std::fill(stray.data.begin(), stray.data.end(), 0);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        stray.data[stray.grid.linearIndex(i, j, k)] = 1;  // a corner of the image
  writeLabelVolume(stray, ph() / "stray.nii.gz");
  expectInputError(
      [&] {
        build(
            "case_id: t\nsegmentations:\n  airways: airways.nii.gz\n  vessels: stray.nii.gz\n  "
            "lung: lung.nii.gz\n");
      },
      {"stray.nii.gz", "segmentations.vessels", "no voxel within 5 mm of the lung"});
  expectInputError(
      [&] {
        build(
            "case_id: t\nsegmentations:\n  airways: stray.nii.gz\n  vessels: vessels.nii.gz\n  "
            "lung: lung.nii.gz\n");
      },
      {"stray.nii.gz", "segmentations.airways", "of the lung"});
  EXPECT_GT(build(caseText("")).obstacle_voxels, 0u);  // the phantom's own maps pass
  expectInputError(
      [&] {
        build(
            "case_id: t\nsegmentations:\n  airways: airways.nii.gz\n  vessels: vessels.nii.gz\n  "
            "lung: lung.nii.gz\n  extra_obstacles: [stray.nii.gz]\n");
      },
      {"stray.nii.gz", "segmentations.extra_obstacles[0]"});
}

TEST_F(PhantomCase, RandomTargetsAreFreeAndDeterministic) {
  const std::string extra = "targets:\n  - random: {count: 5, seed: 11, min_clearance_mm: 3}\n";
  const BuiltEnvironment a = build(caseText("", extra));
  const BuiltEnvironment b = build(caseText("", extra));
  ASSERT_EQ(a.targets.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(a.targets[i].ras, b.targets[i].ras);
    EXPECT_GE(a.targets[i].clearance_mm, 3.0);
    EXPECT_FALSE(insideMask(phantom_->airways, a.targets[i].ras))
        << "a random target in a bronchus";
  }
}

TEST_F(PhantomCase, InsertionSurfaceFromAMeshFileIsReorientedOutOfTheLumen) {
  const BuiltEnvironment a = build(caseText(""));
  // Write the surface with reversed winding; the builder must flip it back.
  TriangleMesh mesh = a.environment.surface->mesh();
  for (auto& t : mesh.triangles)
    std::swap(t[1], t[2]);
  std::string obj;
  for (const auto& v : mesh.vertices)
    obj += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
           std::to_string(v.z()) + "\n";
  for (const auto& t : mesh.triangles)
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
           std::to_string(t[2] + 1) + "\n";
  writeFile(ph() / "wall.obj", obj);
  const BuiltEnvironment m = build(caseText("", "insertion_surface: wall.obj\n"));
  EXPECT_TRUE(m.surface.flipped);
  EXPECT_EQ(m.surface.triangles, a.surface.triangles);
  EXPECT_NEAR(m.surface.area_mm2, a.surface.area_mm2, 1e-3 * a.surface.area_mm2);
  EXPECT_GT(m.surface.outward_fraction, 0.9);
}

// Only the major vessels as obstacles (the paper's choice): thin branches go, thick
// ones stay.
TEST_F(PhantomCase, ThinVesselsAreNotObstaclesWhenAskedFor) {
  const BuiltEnvironment all = build(caseText(""));
  const BuiltEnvironment major = build(caseText("", "obstacles: {min_vessel_diameter_mm: 5}\n"));
  EXPECT_LT(major.obstacle_voxels, all.obstacle_voxels);
  int thin = 0, thin_freed = 0, thick = 0;
  for (const PhantomBranch& v : phantom_->vessel_branches) {
    const Eigen::Vector3d middle = 0.5 * (v.start + v.end);
    if (all.environment.isFree(middle))
      continue;  // the thinnest branches are narrower than the 1.6 mm voxels
    if (v.radius_mm <= 1.7) {
      ++thin;
      thin_freed += major.environment.isFree(middle) ? 1 : 0;
    } else if (v.radius_mm >= 3.5) {
      ++thick;
      EXPECT_FALSE(major.environment.isFree(middle)) << "a " << v.radius_mm << " mm vessel";
    }
  }
  ASSERT_GT(thin, 0);
  ASSERT_GT(thick, 0);
  // The pleura or a thick neighbour may still be near some thin branches.
  EXPECT_GT(thin_freed, thin * 8 / 10) << thin_freed << " of " << thin;
}

// The wall's clearance bounds R before any planning: inspect reports its spread.
TEST_F(PhantomCase, InspectReportsTheClearanceAtTheWall) {
  const CaseFile c = loadCaseFile(ph() / "case.yaml");
  const BuiltEnvironment env = buildEnvironment(c);
  const nlohmann::json wall = inspectJson(c, env)["surface"]["clearance_mm"];
  const double median = wall["median"].get<double>();
  EXPECT_GT(median, 0.0);
  EXPECT_LE(median, wall["p90"].get<double>());
  EXPECT_LE(wall["p90"].get<double>(), wall["p99"].get<double>());
  EXPECT_LE(wall["p99"].get<double>(), wall["max"].get<double>());
  // No wall point is farther from every obstacle than the farthest one.
  const TriangleMesh& mesh = env.environment.surface->mesh();
  for (std::size_t t = 0; t < mesh.triangleCount(); t += 97)
    EXPECT_LE(env.environment.clearance->clearance(mesh.centroid(t)), wall["max"].get<double>());
  EXPECT_NE(inspectText(c, env).find("clearance at the triangle centroids: median"),
            std::string::npos);
  // The potential never exceeds the clearance less the needle radius; each target's
  // ceiling is in both reports.
  const nlohmann::json report = inspectJson(c, env);
  EXPECT_LE(report["surface"]["potential_mm"]["max"].get<double>(),
            wall["max"].get<double>() - 0.5 * c.needle.diameter_mm + 1e-9);
  for (const nlohmann::json& t : report["targets"])
    EXPECT_GT(t["ceiling_mm"].get<double>(), 0.0) << t["name"];
  EXPECT_NE(inspectText(c, env).find("potential (R the wall could offer"), std::string::npos);
  EXPECT_NE(inspectText(c, env).find(" mm, ceiling "), std::string::npos);
}

// A bronchoscope keeps the wall it can reach from the trachea: the wide proximal
// bronchi (generations 1-2, lumen radius 5.1-6.4 mm) stay, the narrow distal ones
// (generations 5-6, 2.1-2.6 mm) go for a 7 mm scope; one wider than the trachea
// (16 mm) is an input error naming the key; inspect reports what remains.
TEST_F(PhantomCase, ABronchoscopeKeepsOnlyTheWallItReaches) {
  const BuiltEnvironment all = build(caseText(""));
  const std::string scope = "bronchoscope: {outer_diameter_mm: 7}\n";
  const CaseFile scoped_case = parseCaseFile(caseText("", scope), ph(), "case.yaml");
  const BuiltEnvironment scoped = buildEnvironment(scoped_case);
  const TriangleMesh& wall = all.environment.surface->mesh();
  const TriangleMesh& kept = scoped.environment.surface->mesh();
  ASSERT_GT(kept.triangleCount(), 0U);
  ASSERT_LT(kept.triangleCount(), wall.triangleCount());
  EXPECT_DOUBLE_EQ(scoped.surface.area_before_scope_mm2, all.surface.area_mm2);
  EXPECT_LT(scoped.surface.area_mm2, all.surface.area_mm2);
  // Each wall triangle belongs to the branch whose wall it lies nearest.
  const auto generationOf = [&](const Eigen::Vector3d& p) {
    double best = 1e300;
    int generation = -1;
    for (const PhantomBranch& b : phantom_->airway_branches) {
      const Eigen::Vector3d ab = b.end - b.start;
      const double t = std::clamp((p - b.start).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double off = std::abs((p - (b.start + t * ab)).norm() - b.radius_mm);
      if (off < best) {
        best = off;
        generation = b.generation;
      }
    }
    return generation;
  };
  // Whether a triangle of the whole wall is still there: kept vertices are copies.
  std::set<std::array<double, 3>> kept_centroids;
  for (std::size_t t = 0; t < kept.triangleCount(); ++t) {
    const Eigen::Vector3d c = kept.centroid(t);
    kept_centroids.insert({c.x(), c.y(), c.z()});
  }
  int proximal = 0, proximal_kept = 0, distal = 0, distal_kept = 0;
  for (std::size_t t = 0; t < wall.triangleCount(); ++t) {
    const Eigen::Vector3d c = wall.centroid(t);
    const bool is_kept = kept_centroids.count({c.x(), c.y(), c.z()}) != 0;
    const int generation = generationOf(c);
    if (generation >= 1 && generation <= 2) {
      ++proximal;
      proximal_kept += is_kept ? 1 : 0;
    } else if (generation >= 5) {
      ++distal;
      distal_kept += is_kept ? 1 : 0;
    }
  }
  ASSERT_GT(proximal, 100);
  ASSERT_GT(distal, 100);
  EXPECT_GT(proximal_kept, proximal * 9 / 10) << proximal_kept << " of " << proximal;
  EXPECT_LT(distal_kept, distal / 20) << distal_kept << " of " << distal;

  const nlohmann::json reach = inspectJson(scoped_case, scoped)["surface"]["bronchoscope"];
  EXPECT_EQ(reach["outer_diameter_mm"], 7.0);
  EXPECT_NEAR(reach["reached_fraction"].get<double>(),
              scoped.surface.area_mm2 / all.surface.area_mm2, 1e-12);
  EXPECT_NE(inspectText(scoped_case, scoped).find("bronchoscope: a 7.00 mm scope reaches"),
            std::string::npos);
  // The trachea is 16 mm wide, the main bronchi 12.8 mm.
  expectInputError([&] { build(caseText("", "bronchoscope: {outer_diameter_mm: 17}\n")); },
                   {"case.yaml: bronchoscope.outer_diameter_mm", "17 mm scope", "trachea"});
  expectInputError([&] { build(caseText("", "bronchoscope: {outer_diameter_mm: 14}\n")); },
                   {"case.yaml: bronchoscope.outer_diameter_mm", "14 mm scope",
                    "reaches none of the airway wall"});
  // Every kept triangle's route fits the scope; a stiff scope keeps less.
  ASSERT_TRUE(scoped.wall_routes);
  ASSERT_EQ(scoped.wall_routes->size(), kept.triangleCount());
  for (std::size_t t = 0; t < kept.triangleCount(); ++t)
    ASSERT_GE(scoped.wall_routes->narrowest_diameter_mm[t], 7.0) << t;
  std::vector<double> bends = scoped.wall_routes->tightest_bend_radius_mm;
  std::sort(bends.begin(), bends.end());
  const double median_bend = bends[bends.size() / 2];
  ASSERT_GT(median_bend, bends.front());
  std::ostringstream stiff_scope;
  stiff_scope << std::setprecision(17)
              << "bronchoscope: {outer_diameter_mm: 7, min_bend_radius_mm: " << median_bend
              << "}\n";
  const BuiltEnvironment stiff =
      buildEnvironment(parseCaseFile(caseText("", stiff_scope.str()), ph(), "case.yaml"));
  EXPECT_LT(stiff.environment.surface->triangleCount(), kept.triangleCount());
  EXPECT_GE(stiff.environment.surface->triangleCount(), kept.triangleCount() / 3);
  for (std::size_t t = 0; t < stiff.wall_routes->size(); ++t)
    ASSERT_GE(stiff.wall_routes->tightest_bend_radius_mm[t], median_bend) << t;
}

}  // namespace
}  // namespace bullseye::pipeline
