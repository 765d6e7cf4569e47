#include <fstream>
#include <sstream>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Importer.hpp>

#include "formats/exports.hpp"
#include "formats/mesh_io.hpp"
#include "geometry/tube_mesh.hpp"
#include "palette.hpp"
#include "pipeline_test_support.hpp"
#include "test_report_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json readJson(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Checks the keys markups-schema-v1.0.3 requires and the frame/units bullseye writes.
void expectMarkups(const json& doc, const std::string& type, std::size_t min_points) {
  ASSERT_TRUE(doc.contains("@schema"));
  EXPECT_NE(doc["@schema"].get<std::string>().find("markups-schema-v1.0.3.json"),
            std::string::npos);
  ASSERT_TRUE(doc.contains("markups") && doc["markups"].is_array());
  ASSERT_EQ(doc["markups"].size(), 1u);
  const json& m = doc["markups"][0];
  EXPECT_EQ(m.at("type"), type);
  EXPECT_EQ(m.at("coordinateSystem"), "RAS");
  EXPECT_EQ(m.at("coordinateUnits"), "mm");
  ASSERT_TRUE(m.at("controlPoints").is_array());
  EXPECT_GE(m["controlPoints"].size(), min_points);
  for (const json& p : m["controlPoints"]) {
    EXPECT_TRUE(p.at("id").is_string());
    EXPECT_TRUE(p.at("label").is_string());
    ASSERT_EQ(p.at("position").size(), 3u);
    for (const json& x : p["position"])
      EXPECT_TRUE(x.is_number());
    EXPECT_EQ(p.at("positionStatus"), "defined");
  }
}

void expectSameCounts(const fs::path& file, const TriangleMesh& original) {
  const TriangleMesh back = readTriangleMesh(file);
  EXPECT_EQ(back.vertices.size(), original.vertices.size()) << file;
  EXPECT_EQ(back.triangles.size(), original.triangles.size()) << file;
}

TEST(Exports, MeshesRoundTripThroughAssimp) {
  testing::TempDir dir("exports-meshes");
  const TriangleMesh grid = testing::gridTestMesh();
  writeMeshFile(dir / "grid.ply", grid);
  expectSameCounts(dir / "grid.ply", grid);
  writeMeshFile(dir / "grid.stl", grid);
  expectSameCounts(dir / "grid.stl", grid);
  writeMeshFile(dir / "grid.glb", grid);
  expectSameCounts(dir / "grid.glb", grid);
  EXPECT_EQ(readText(dir / "grid.stl").substr(0, 9), "SPACE=RAS");
  EXPECT_NE(readText(dir / "grid.ply").find("comment SPACE=RAS\n"), std::string::npos);

  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {0, 0, 2}, {0, 1, 4}};
  const TriangleMesh tube =
      tubeMesh(tubeRingsThrough(centres, {1.0, 0.5, 0.02}), 16, TubeEnds::Capped);
  writeMeshFile(dir / "tube.ply", tube);
  expectSameCounts(dir / "tube.ply", tube);
  writeMeshFile(dir / "tube.glb", tube);
  expectSameCounts(dir / "tube.glb", tube);
  // STL stores each triangle with its own corners and normal: faces survive.
  writeMeshFile(dir / "tube.stl", tube);
  EXPECT_EQ(readTriangleMesh(dir / "tube.stl").triangles.size(), tube.triangles.size());

  testing::expectInputError([&] { writeMeshFile(dir / "grid.xyz", grid); }, {"grid.xyz", "format"});
}

TEST(Exports, ValidSurfaceKeepsColoursPerVertex) {
  testing::TempDir dir("exports-u");
  const TriangleMesh grid = testing::gridTestMesh();
  const ResultsDocument results = readResultsDocument(testing::sampleResults(), "r.json");
  const TargetRecord& target = results.targets.back();  // "middle", R 3 mm
  ASSERT_TRUE(target.evaluation);
  const ColouredMesh u = validSurfaceMesh(grid, *target.evaluation, target.where);
  EXPECT_EQ(u.mesh.triangles.size(), 20u);
  ASSERT_EQ(u.colours.size(), u.mesh.vertices.size());
  // Every triangle of the sample's U is 1 mm from the funnel boundary, the most robust:
  // the deep end of the bullseye map.
  for (const Rgb& c : u.colours)
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_EQ(c[k], std::lround(255.0 * palette::kRobustnessHigh[k]));
  writeMeshFile(dir / "u.ply", u.mesh, u.colours);
  expectSameCounts(dir / "u.ply", u.mesh);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((dir / "u.ply").string(), 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumMeshes, 1u);
  const aiMesh* m = scene->mMeshes[0];
  ASSERT_TRUE(m->HasVertexColors(0));
  // Vertex colours survive (within 8-bit rounding), in the file's vertex order.
  ASSERT_EQ(m->mNumVertices, u.colours.size());
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    EXPECT_NEAR(m->mColors[0][i].r * 255.0f, u.colours[i][0], 1.0f);
    EXPECT_NEAR(m->mColors[0][i].g * 255.0f, u.colours[i][1], 1.0f);
  }
  EvaluationRecord bad = *target.evaluation;
  bad.valid_triangles.push_back(100000);
  testing::expectInputError([&] { validSurfaceMesh(grid, bad, target.where); },
                            {"r.json: targets[middle].evaluation.valid_triangles", "100000"});
}

// U* with each triangle and piece in its plan's colour of the region palette.
TEST(Exports, StartRegionColoursEveryPieceByItsPlan) {
  testing::TempDir dir("exports-region");
  const TriangleMesh grid = testing::gridTestMesh();
  const ResultsDocument results = readResultsDocument(testing::sampleResults(), "r.json");
  const TargetRecord& target = results.targets.back();
  ASSERT_TRUE(target.start_region);
  const ColouredMesh u = startRegionMesh(grid, *target.start_region, target.where);
  ASSERT_EQ(u.mesh.triangles.size(), 21u);  // 20 triangles and one piece
  ASSERT_EQ(u.colours.size(), 3 * u.mesh.triangles.size());
  const auto rgb = [](const palette::Colour& c) {
    return Rgb{static_cast<std::uint8_t>(std::lround(255.0 * c[0])),
               static_cast<std::uint8_t>(std::lround(255.0 * c[1])),
               static_cast<std::uint8_t>(std::lround(255.0 * c[2]))};
  };
  for (std::size_t t = 0; t < 20; ++t) {
    const Rgb expected = rgb(palette::kRegionPlans[t % 2]);
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(u.colours[3 * t + static_cast<std::size_t>(c)], expected) << t;
  }
  EXPECT_EQ(u.colours.back(), rgb(palette::kRegionPlans[1]));
  EXPECT_EQ(u.mesh.vertices.back(), Eigen::Vector3d(0.0, 0.5, 0.0));
  // Triangles of different plans share corners but not colours: each keeps its own.
  writeMeshFile(dir / "u.ply", u.mesh, u.colours);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((dir / "u.ply").string(), 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumMeshes, 1u);
  const aiMesh* m = scene->mMeshes[0];
  ASSERT_EQ(m->mNumFaces, 21u);
  ASSERT_TRUE(m->HasVertexColors(0));
  for (unsigned f = 0; f + 1 < m->mNumFaces; ++f) {
    const Rgb expected = rgb(palette::kRegionPlans[f % 2]);
    for (unsigned c = 0; c < 3; ++c) {
      const aiColor4D& colour = m->mColors[0][m->mFaces[f].mIndices[c]];
      EXPECT_NEAR(colour.r * 255.0f, expected[0], 1.0f) << f;
      EXPECT_NEAR(colour.b * 255.0f, expected[2], 1.0f) << f;
    }
  }
  StartRegionRecord bad = *target.start_region;
  bad.surface.valid_triangles.back() = 100000;
  testing::expectInputError([&] { startRegionMesh(grid, bad, target.where); },
                            {"r.json: targets[middle].start_region.valid_triangles", "100000"});
}

TEST(Exports, WritesMarkupsAndMeshesForEveryPlannedTarget) {
  testing::TempDir dir("exports-all");
  const TriangleMesh grid = testing::gridTestMesh();
  const json results = testing::sampleResults();
  const auto files = writeExports(dir / "exports", results, &grid);
  for (const char* name : {"airway.ply", "best.points.mrk.json", "best.plan.mrk.json",
                           "best.plan-tube.ply", "best.funnel.ply", "best.valid-surface.ply",
                           "best.start-region.ply", "unreachable.points.mrk.json"}) {
    EXPECT_TRUE(fs::exists(dir / "exports" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "exports" / "unreachable.plan.mrk.json"));
  expectSameCounts(dir / "exports" / "airway.ply", grid);

  const json points = readJson(dir / "exports" / "best.points.mrk.json");
  expectMarkups(points, "Fiducial", 2);
  const json& target = points["markups"][0]["controlPoints"][0]["position"];
  const Eigen::Vector3d expected = testing::sampleTestPlan().target();
  EXPECT_NEAR(target[0].get<double>(), expected.x(), 1e-9);
  EXPECT_NEAR(target[2].get<double>(), expected.z(), 1e-9);

  const json curve = readJson(dir / "exports" / "best.plan.mrk.json");
  expectMarkups(curve, "Curve", 20);  // 50 mm, a point every 2 mm
  const json& last = curve["markups"][0]["controlPoints"].back()["position"];
  EXPECT_NEAR(last[1].get<double>(), expected.y(), 1e-6);

  const TriangleMesh funnel = readTriangleMesh(dir / "exports" / "best.funnel.ply");
  EXPECT_GT(funnel.triangles.size(), 100u);
}

TEST(Exports, FileNamesAreSafeAndUnique) {
  testing::TempDir dir("exports-names");
  json results = testing::sampleResults();
  results["targets"][0]["name"] = "../../etc/x";
  results["targets"][1]["name"] = "../../etc/x";
  const auto files = writeExports(dir.path(), results, nullptr);
  for (const auto& f : files)
    EXPECT_EQ(f.parent_path(), dir.path()) << f;
  EXPECT_TRUE(fs::exists(dir / "______etc_x.points.mrk.json"));
  EXPECT_TRUE(fs::exists(dir / "______etc_x-2.points.mrk.json"));
}

}  // namespace
}  // namespace bullseye::pipeline
