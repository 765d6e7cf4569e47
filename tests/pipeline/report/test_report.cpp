#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "image.hpp"
#include "pipeline_test_support.hpp"
#include "report/report.hpp"
#include "report/report_images.hpp"
#include "report/report_model.hpp"
#include "test_report_support.hpp"

namespace bullseye::pipeline {
namespace {

using nlohmann::json;
using testing::sampleResults;

std::string readText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string reportFor(const json& results, const ReportImages& images = {}) {
  return renderReportHtml(buildReportModel(results, images));
}

TEST(Report, EscapesEveryUserString) {
  json results = sampleResults("<script>alert(1)</script>");
  results["targets"][0]["name"] = "<img src=x onerror=alert(2)>";
  results["targets"][1]["target_source"] = "label \"a&b\".nii.gz";
  results["case_file"] = "/tmp/<b>case</b>.yaml";
  const std::string html = reportFor(results);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<b>case</b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("&lt;img src=x onerror=alert(2)&gt;"), std::string::npos);
  EXPECT_NE(html.find("&quot;a&amp;b&quot;"), std::string::npos);
}

TEST(Report, TemplateUsesRawOutputOnlyForItsOwnCss) {
  const std::string& tmpl = reportTemplate();
  std::smatch m;
  std::string rest = tmpl;
  std::vector<std::string> raw;
  const std::regex triple("\\{\\{\\{\\s*([^}]+?)\\s*\\}\\}\\}|\\{\\{&\\s*([^}]+?)\\s*\\}\\}");
  while (std::regex_search(rest, m, triple)) {
    raw.push_back(m[1].matched ? m[1].str() : m[2].str());
    rest = m.suffix();
  }
  // Raw: bullseye's own stylesheet and scripts (three.js is Debian's), and the 3D
  // scene, whose every '<' is escaped (ReportImages::scenes).
  EXPECT_EQ(raw, (std::vector<std::string>{"report_css", "scene_json", "three_js",
                                           "orbit_controls_js", "viewer_js"}));
}

TEST(Report, ASceneCannotCloseItsScriptElement) {
  testing::TempDir dir("report-scene-escape");
  const std::string name = "</script><script>alert(1)</script>";
  const nlohmann::json scene = {
      {"format", "bullseye-scene/1"}, {"name", name}, {"layers", nlohmann::json::array()}};
  testing::writeFile(dir / "t_3d.json", scene.dump());
  testing::writeFile(
      dir / "index.json",
      nlohmann::json(
          {{"format", "bullseye-renders/1"},
           {"targets",
            {{{"name", "best"}, {"views", nlohmann::json::object()}, {"scene_3d", "t_3d.json"}}}}})
          .dump());
  const ReportImages images = loadReportImages(dir.path());
  ASSERT_EQ(images.scenes.count("best"), 1U);
  EXPECT_EQ(images.scenes.at("best").find('<'), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(images.scenes.at("best"))["name"], name) << "still the same JSON";
  const std::string html =
      renderReportHtml(buildReportModel(sampleResults(), images, {}, "r.json"));
  EXPECT_EQ(html.find("<script>alert(1)"), std::string::npos);
  if (reportHas3dViewer())
    EXPECT_NE(html.find("class=\"viewer-data\""), std::string::npos);
  else
    EXPECT_NE(html.find("built without three.js"), std::string::npos);
}

TEST(Report, SaysResearchUseAndFrame) {
  const std::string html = reportFor(sampleResults());
  EXPECT_NE(html.find("For research use only. Not for clinical use."), std::string::npos);
  EXPECT_NE(html.find("Coordinates: RAS, mm"), std::string::npos);
  EXPECT_NE(html.find("phantom-test"), std::string::npos);
  EXPECT_NE(html.find("abc123def456"), std::string::npos);  // commit
  EXPECT_NE(html.find("@media print"), std::string::npos);  // CSS inline
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(Report, SummaryRowsMostRobustFirst) {
  const json model = buildReportModel(sampleResults(), {});
  ASSERT_EQ(model["summary"].size(), 4u);
  EXPECT_EQ(model["summary"][0]["name"], "best");
  EXPECT_EQ(model["summary"][1]["name"], "middle");
  EXPECT_EQ(model["summary"][2]["name"], "low-r");
  EXPECT_EQ(model["summary"][3]["name"], "unreachable");
  EXPECT_EQ(model["summary"][0]["radius_mm"], "4.20");
  EXPECT_EQ(model["summary"][0]["length_mm"], "50.0");
  EXPECT_EQ(model["summary"][0]["min_radius_mm"], "150.0");
  EXPECT_EQ(model["summary"][0]["min_clearance_mm"], "0.60");
  // The same order in the HTML.
  const std::string html = renderReportHtml(model);
  const auto best = html.find(">best</a>");
  const auto middle = html.find(">middle</a>");
  const auto low = html.find(">low-r</a>");
  const auto none = html.find(">unreachable</a>");
  ASSERT_NE(best, std::string::npos);
  EXPECT_LT(best, middle);
  EXPECT_LT(middle, low);
  EXPECT_LT(low, none);
}

TEST(Report, SaysWhichObstacleModelTheDistancesUse) {
  json results = sampleResults();
  results.erase("environment");
  const std::string old = renderReportHtml(buildReportModel(results, {}));
  EXPECT_NE(old.find("voxel centres (the paper&apos;s)"), std::string::npos)
      << "results from before the choice used centres";
  EXPECT_NE(old.find("centreline to the nearest voxel centre."), std::string::npos);
  results["environment"]["obstacle_voxel_model"] = "cube";
  const std::string cells = renderReportHtml(buildReportModel(results, {}));
  EXPECT_NE(cells.find("voxel cells (each obstacle voxel as its whole cell)"), std::string::npos);
  EXPECT_NE(cells.find("centreline to the nearest voxel cell, as a lower bound."),
            std::string::npos);
  EXPECT_EQ(cells.find("nearest voxel centre"), std::string::npos);
}

TEST(Report, WarnsInWords) {
  const json model = buildReportModel(sampleResults(), {});
  auto warnings = [&](const std::string& name) {
    for (const json& t : model["targets"])
      if (t["name"] == name)
        return t["warnings"].dump();
    return std::string();
  };
  EXPECT_NE(warnings("unreachable").find("No plan found"), std::string::npos);
  json beside = sampleResults();
  for (json& t : beside["targets"]) {
    if (t["name"] == "unreachable") {
      t["status"] = "invalid_target";
      t["target_problem"] = "the target is 0.31 mm from an obstacle; the needle needs <0.53> mm";
    }
  }
  const json beside_model = buildReportModel(beside, {});
  for (const json& t : beside_model["targets"]) {
    if (t["name"] == "unreachable") {
      EXPECT_NE(t["warnings"].dump().find("Not planned: the target is 0.31 mm from an obstacle"),
                std::string::npos);
    }
  }
  const std::string beside_html = renderReportHtml(beside_model);
  EXPECT_NE(beside_html.find("needs &lt;0.53&gt; mm"), std::string::npos) << "escaped";
  EXPECT_EQ(beside_html.find("needs <0.53>"), std::string::npos);
  EXPECT_NE(warnings("low-r").find("Below the placement tolerance: R = 1.50 mm is less than the "
                                   "2.70 mm placement error"),
            std::string::npos);
  EXPECT_NE(warnings("best").find("Small clearance"), std::string::npos);
  EXPECT_EQ(warnings("middle"), "[]");
  ReportOptions strict;
  strict.placement_tolerance_mm = 5.0;
  const json strict_model = buildReportModel(sampleResults(), {}, strict);
  EXPECT_NE(strict_model["targets"][1]["warnings"].dump().find("less than the 5.00 mm"),
            std::string::npos);
}

// The case's tolerance (recorded in results.json) decides, over the report's default:
// each target says whether R reaches it, and the summary counts those that do.
TEST(Report, JudgesEveryTargetAgainstTheCasesPlacementTolerance) {
  json results = sampleResults();
  auto reaches = [](const json& model) {
    std::map<std::string, std::string> by_name;
    for (const json& row : model["summary"])
      by_name[row["name"]] = row["reaches_tolerance"];
    return by_name;
  };
  const json by_default = buildReportModel(results, {});
  EXPECT_EQ(by_default["thresholds"]["placement_tolerance_mm"], "2.70");
  EXPECT_EQ(by_default["tolerance_target_count"], "2");
  const std::map<std::string, std::string> expected_default = {
      {"low-r", "no"}, {"best", "yes"}, {"unreachable", "—"}, {"middle", "yes"}};
  EXPECT_EQ(reaches(by_default), expected_default);
  results["placement_tolerance_mm"] = 3.5;
  ReportOptions ignored;
  ignored.placement_tolerance_mm = 1.0;
  const json from_case = buildReportModel(results, {}, ignored);
  EXPECT_EQ(from_case["thresholds"]["placement_tolerance_mm"], "3.50");
  EXPECT_EQ(from_case["tolerance_target_count"], "1");
  EXPECT_EQ(reaches(from_case).at("middle"), "no");
  EXPECT_NE(from_case["targets"].dump().find("R = 3.00 mm is less than the 3.50 mm"),
            std::string::npos);
  results["targets"][1]["insertion_airway_width_mm"] = 4.3;
  results["targets"][1]["ceiling_mm"] = 6.0;
  results["targets"][1]["radius_over_ceiling"] = 0.7;
  const std::string html = reportFor(results);
  EXPECT_NE(html.find("1 of 4 reach the 3.50 mm placement tolerance"), std::string::npos);
  EXPECT_NE(html.find("Airway width at the insertion point</dt><dd>4.3 mm"), std::string::npos);
  EXPECT_NE(html.find("Ceiling</dt><dd>6.00 mm"), std::string::npos);
  EXPECT_NE(html.find("R is 70% of it"), std::string::npos);
}

TEST(Report, ShowsPlanSectionsAndInsertion) {
  const std::string html = reportFor(sampleResults());
  EXPECT_NE(html.find("Plan sections"), std::string::npos);
  EXPECT_NE(html.find("straight"), std::string::npos);
  EXPECT_NE(html.find("(0.0000, 0.0000, 1.0000)"), std::string::npos);  // direction
  EXPECT_NE(html.find("No plan for this target."), std::string::npos);
  // R for heading errors: R(0) = 4.20 mm, R(2) = 3.36 mm, R(5) = 2.10 mm on one target.
  EXPECT_NE(html.find("Heading errors"), std::string::npos);
  EXPECT_NE(
      html.find(R"(<td class="num">2.0</td><td class="num">3.36</td><td class="num">25.2</td>)"),
      std::string::npos);
  EXPECT_NE(html.find(R"(<td class="num">5.0</td><td class="num">2.10</td>)"), std::string::npos);
}

// U* and R*: the radius about its centre, R*(alpha), and every plan with its own R,
// start, how much of U* it certifies and its plan file (names escaped).
TEST(Report, ShowsTheStartRegionOfManyPlans) {
  json results = sampleResults();
  results["targets"][1]["start_region"]["plans"][1]["file"] = "plans/region/<b>-1.plan.json";
  const std::string html = reportFor(results);
  EXPECT_NE(html.find("R* (many plans)</dt><dd class=\"r\">5.25 mm about (0.00, 0.00, 0.00)"),
            std::string::npos);
  EXPECT_NE(html.find("R*(2.0&deg;) 4.20 mm"), std::string::npos);
  EXPECT_NE(html.find("no start region about this centre can exceed 6.30 mm, whatever the plans "
                      "(farther out the airway wall faces away from the target"),
            std::string::npos);
  // A ceiling at a vessel says so.
  json at_vessel = results;
  at_vessel["targets"][1]["start_region"]["ceiling"]["limited_by"] = "near_obstacle";
  EXPECT_NE(reportFor(at_vessel).find("6.30 mm, whatever the plans (farther out the airway wall "
                                      "lies nearer an obstacle than the needle may pass"),
            std::string::npos);
  // Results from before the ceiling do not mention it.
  for (json& target : results["targets"])
    if (target.contains("start_region") && target["start_region"].is_object())
      target["start_region"].erase("ceiling");
  EXPECT_EQ(reportFor(results).find("no start region about this centre"), std::string::npos);
  EXPECT_NE(html.find(R"(<td class="num">0 (centre)</td><td class="num">4.20</td>)"),
            std::string::npos);
  // Plan 1 certifies the 10 odd triangles and the piece.
  EXPECT_NE(html.find(R"(<td class="num">11</td><td>plans/region/&lt;b&gt;-1.plan.json</td>)"),
            std::string::npos);
  EXPECT_EQ(html.find("<b>-1"), std::string::npos);
}

// With lobes: the target's lobe, the lobes where the plan enters and ends, and the
// lobes each fissure crossing separates, escaped like every user string.
TEST(Report, NamesTheLobesOfTheTargetThePlanAndItsFissureCrossings) {
  json results = sampleResults();
  json& target = results["targets"][0];
  target["target_lobe"] = "lung_lower_lobe_right";
  target["path"] = {{"clearances", json::array()},
                    {"fissures_segmented", false},
                    {"fissures_from", "lobes"},
                    {"entry_lobe", "RUL <upper>"},
                    {"target_lobe", "lung_lower_lobe_right"},
                    {"fissure_crossings", json::array({{{"at_mm", 30.04},
                                                        {"ras", {1.0, 2.0, 3.0}},
                                                        {"from_lobe", "RUL <upper>"},
                                                        {"to_lobe", "lung_lower_lobe_right"}}})},
                    {"target_across_fissure", true},
                    {"parenchyma_depth_mm", 40.0}};
  const std::string html = reportFor(results);
  EXPECT_NE(html.find("pleura; in lobe lung_lower_lobe_right"), std::string::npos);
  EXPECT_NE(html.find("Fissures crossed (where the lobes meet): 1 (at 30.0 mm from the "
                      "insertion point, from RUL &lt;upper&gt; into lung_lower_lobe_right)"),
            std::string::npos);
  EXPECT_NE(html.find("the plan enters lung tissue in RUL &lt;upper&gt;, target in "
                      "lung_lower_lobe_right"),
            std::string::npos);
  EXPECT_EQ(html.find("RUL <upper>"), std::string::npos);
  // A file without lobes says nothing of them.
  EXPECT_EQ(reportFor(sampleResults()).find("in lobe"), std::string::npos);
}

TEST(Report, SaysTheScopesRoute) {
  json results = sampleResults();
  results["targets"][0]["route"] = {{"found", true},
                                    {"generation", 4},
                                    {"length_mm", 131.4},
                                    {"narrowest_lumen_diameter_mm", 3.26},
                                    {"tightest_bend_radius_mm", nullptr},
                                    {"arrival_direction_ras", {0.0, 0.0, -1.0}},
                                    {"scope_to_needle_angle_deg", 41.6},
                                    {"scope_fits", false}};
  results["targets"][1]["route"] = {{"found", false}};
  const std::string html = reportFor(results);
  EXPECT_NE(html.find("Route: the exit point is at airway generation 4, 131 mm along the airway "
                      "centreline"),
            std::string::npos);
  EXPECT_NE(
      html.find("narrowest lumen on the way 3.3 mm, tightest bend radius — mm; the needle "
                "leaves the scope's direction of arrival by 42&deg; (the bronchoscope of the case "
                "does not fit)"),
      std::string::npos);
  EXPECT_EQ(html.find("Route:", html.find("Route:") + 1), std::string::npos) << "one route";
  EXPECT_EQ(html.find("The aiming device sits at the scope's tip"), std::string::npos)
      << "about the wall's normal by default";
  // About the scope's axis the route says the cone it aims in.
  results["options"]["aiming_reference"] = "scope_axis";
  results["options"]["aiming_max_angle_deg"] = 70.0;
  EXPECT_NE(reportFor(results).find("The aiming device sits at the scope's tip: every plan "
                                    "starts, and every certified heading lies, within 70&deg; of "
                                    "that direction."),
            std::string::npos);
}

TEST(Report, RejectsOtherDocuments) {
  testing::expectInputError(
      [] {
        buildReportModel(json{{"format", "x"}}, {}, {}, "r.json");
      },
      {"r.json", "format"});
}

TEST(Report, EmbedsIndexedImagesAndMarksMissingOnes) {
  testing::TempDir dir("report-images");
  render::RgbImage image;
  image.width = 4;
  image.height = 3;
  image.pixels.assign(4 * 3 * 3, 200);
  render::writePng(image, dir / "best_bullseye.png");
  testing::writeFile(dir / "fake.png", "not a png");
  const json index = {{"format", "bullseye-renders/1"},
                      {"size", {4, 3}},
                      {"targets",
                       {{{"name", "best"},
                         {"views",
                          {{"bullseye", "best_bullseye.png"},
                           {"overview", "fake.png"},
                           {"slices", "../outside.png"},
                           {"chart", "absent.png"}}}}}}};
  testing::writeFile(dir / "index.json", index.dump());
  const ReportImages images = loadReportImages(dir.path());
  ASSERT_NE(images.find("best", "bullseye"), nullptr);
  EXPECT_EQ(images.find("best", "overview"), nullptr);
  EXPECT_EQ(images.find("best", "slices"), nullptr);
  EXPECT_EQ(images.find("best", "chart"), nullptr);
  const std::string html = reportFor(sampleResults(), images);
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos);
  EXPECT_NE(html.find("image not rendered"), std::string::npos);

  const ReportImages none = loadReportImages(dir / "no-such-folder");
  EXPECT_TRUE(none.data_uris.empty());
  EXPECT_FALSE(none.note.empty());
}

// The virtual bronchoscopy strip is one of the report's views, titled for what it shows.
TEST(Report, ShowsTheVirtualBronchoscopyStrip) {
  testing::TempDir dir("report-bronchoscopy");
  render::RgbImage image;
  image.width = 8;
  image.height = 4;
  image.pixels.assign(8 * 4 * 3, 90);
  render::writePng(image, dir / "best_bronchoscopy.png");
  const json index = {
      {"format", "bullseye-renders/1"},
      {"size", {8, 8}},
      {"targets", {{{"name", "best"}, {"views", {{"bronchoscopy", "best_bronchoscopy.png"}}}}}}};
  testing::writeFile(dir / "index.json", index.dump());
  const ReportImages images = loadReportImages(dir.path());
  ASSERT_NE(images.find("best", "bronchoscopy"), nullptr);
  const std::string html = reportFor(sampleResults(), images);
  const std::size_t title = html.find("Virtual bronchoscopy along the scope&apos;s route");
  ASSERT_NE(title, std::string::npos);
  EXPECT_NE(html.find("alt=\"bronchoscopy view of best\""), std::string::npos);
  EXPECT_NE(html.find(*images.find("best", "bronchoscopy")), std::string::npos);
}

TEST(Report, Base64MatchesRfc4648) {
  EXPECT_EQ(base64Encode(""), "");
  EXPECT_EQ(base64Encode("f"), "Zg==");
  EXPECT_EQ(base64Encode("fo"), "Zm8=");
  EXPECT_EQ(base64Encode("foo"), "Zm9v");
  EXPECT_EQ(base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64Encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64Encode(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(Report, WriteReportFolderWritesReportAndExports) {
  testing::TempDir dir("report-folder");
  const TriangleMesh mesh = testing::gridTestMesh();
  ReportFolderOptions options;
  options.airway = &mesh;
  const ReportFolderResult out = writeReportFolder(dir.path(), sampleResults(), options);
  EXPECT_EQ(out.report, dir / "report.html");
  EXPECT_TRUE(std::filesystem::exists(out.report));
  EXPECT_NE(readText(out.report).find("image not rendered"), std::string::npos);
  EXPECT_FALSE(out.exports.empty());
  for (const auto& file : out.exports)
    EXPECT_TRUE(std::filesystem::exists(file)) << file;
}

}  // namespace
}  // namespace bullseye::pipeline
