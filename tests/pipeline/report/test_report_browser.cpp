// Loads the HTML report in headless Chromium (Debian package `chromium`): no console
// message, no network request, and a screenshot for a person to look at
// (build/test-output/report-browser/report.png). Skips when Chromium is absent.
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "image.hpp"
#include "pipeline_test_support.hpp"
#include "report/report.hpp"
#include "report/scene_3d.hpp"
#include "scene_3d_support.hpp"
#include "test_report_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const char* kChromium = "/usr/bin/chromium";

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct BrowserRun {
  int status = -1;
  std::string log;                         // chromium's stderr
  std::vector<std::string> page_requests;  // URLs the page itself asked the network for
  std::vector<std::string> console;        // console messages
};

// One headless load with a fresh profile, a screenshot (or, with `dom`, the document
// as the page's scripts left it) and a net log. `fragment` is appended to the URL.
BrowserRun loadInChromium(const fs::path& html, const fs::path& screenshot, const fs::path& work,
                          const std::string& fragment = "", const fs::path& dom = {},
                          const std::string& flags = "") {
  const fs::path profile = work / "profile";
  fs::remove_all(profile);
  const fs::path netlog = work / "netlog.json";
  const fs::path log = work / "chromium.log";
  const std::string command =
      std::string("timeout 120 ") + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run " + flags +
      " --disable-background-networking --disable-component-update --disable-sync"
      " --user-data-dir='" +
      profile.string() +
      "' --enable-logging=stderr --v=0"
      " --log-net-log='" +
      netlog.string() + "'" +
      (dom.empty() ? " --screenshot='" + screenshot.string() + "'" : std::string(" --dump-dom")) +
      " --window-size=1280,2000 'file://" + fs::absolute(html).string() + fragment + "' > '" +
      (dom.empty() ? log.string() : dom.string()) + "' 2>" +
      (dom.empty() ? "&1" : "'" + log.string() + "'");
  BrowserRun run;
  run.status = std::system(command.c_str());
  run.log = readText(log);
  std::istringstream lines(run.log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(":CONSOLE") != std::string::npos)
      run.console.push_back(line);
  // Requests made for the page carry its (file://) network isolation key; the
  // browser's own background requests do not.
  const json net = json::parse(readText(netlog), nullptr, false);
  if (!net.is_discarded() && net.contains("events")) {
    const int start_job = net["constants"]["logEventTypes"].value("URL_REQUEST_START_JOB", -1);
    for (const json& e : net["events"]) {
      if (e.value("type", -2) != start_job || !e.contains("params"))
        continue;
      const json& p = e["params"];
      const std::string url = p.value("url", "");
      const std::string key = p.value("network_isolation_key", "");
      if (key.find("file://") == std::string::npos)
        continue;
      if (url.rfind("file://", 0) == 0 || url.rfind("data:", 0) == 0)
        continue;
      run.page_requests.push_back(url);
    }
  }
  return run;
}

// Every src/href value in the document's markup (inline scripts' code aside; a
// <script src> is caught): data URIs and in-page anchors only.
std::vector<std::string> externalReferences(const std::string& page) {
  std::vector<std::string> bad;
  // By hand: std::regex recurses per character and overflows the stack on the
  // inlined scripts (about 1 MB).
  std::string html;
  for (std::size_t at = 0;;) {
    const std::size_t open = page.find("<script", at);
    const std::size_t tag_end = open == std::string::npos ? open : page.find('>', open);
    const std::size_t close =
        tag_end == std::string::npos ? tag_end : page.find("</script>", tag_end);
    if (close == std::string::npos) {
      html += page.substr(at);
      break;
    }
    html += page.substr(at, tag_end + 1 - at);
    at = close;
  }
  const std::regex attribute(
      "\\b(src|href|action|srcset|poster|data)\\s*=\\s*(\"([^\"]*)\"|'([^']*)'|([^\\s>]+))",
      std::regex::icase);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attribute);
       it != std::sregex_iterator(); ++it) {
    const std::string value = (*it)[3].matched   ? (*it)[3].str()
                              : (*it)[4].matched ? (*it)[4].str()
                                                 : (*it)[5].str();
    if (value.rfind("data:image/png;base64,", 0) == 0 || value.rfind("#", 0) == 0)
      continue;
    bad.push_back((*it)[1].str() + "=" + value.substr(0, 80));
  }
  const std::regex css_url("url\\s*\\(", std::regex::icase);
  if (std::regex_search(html, css_url))
    bad.push_back("CSS url(...)");
  if (html.find("@import") != std::string::npos)
    bad.push_back("CSS @import");
  return bad;
}

class ReportInBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kChromium))
      GTEST_SKIP() << kChromium << " not found: install the Debian package `chromium` "
                   << "(scripts/install-deps does) to run the browser check";
  }
};

TEST_F(ReportInBrowser, LoadsWithoutConsoleMessagesOrNetworkAndScreenshots) {
  const fs::path work = fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "report-browser";
  fs::remove_all(work);
  fs::create_directories(work / "renders");
  // A report with one rendered view and the escaping probe as its case id.
  render::RgbImage image;
  image.width = 160;
  image.height = 120;
  image.pixels.resize(160 * 120 * 3);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const double d = std::hypot(x - 80.0, y - 60.0);
      const bool ring = static_cast<int>(d / 12.0) % 2 == 0;
      const std::size_t i = (static_cast<std::size_t>(y) * 160 + static_cast<std::size_t>(x)) * 3;
      image.pixels[i] = ring ? 40 : 240;
      image.pixels[i + 1] = ring ? 170 : 240;
      image.pixels[i + 2] = ring ? 70 : 240;
    }
  render::writePng(image, work / "renders" / "best_bullseye.png");
  testing::writeFile(
      work / "renders" / "index.json",
      json({{"format", "bullseye-renders/1"},
            {"size", {160, 120}},
            {"targets", {{{"name", "best"}, {"views", {{"bullseye", "best_bullseye.png"}}}}}}})
          .dump());
  ReportFolderOptions options;
  options.renders = work / "renders";
  options.exports = false;
  const auto written =
      writeReportFolder(work, testing::sampleResults("<script>alert(1)</script>"), options);
  const std::string html = readText(written.report);
  EXPECT_EQ(externalReferences(html), std::vector<std::string>{});

  const BrowserRun run = loadInChromium(written.report, work / "report.png", work);
  ASSERT_EQ(run.status, 0) << run.log;
  EXPECT_EQ(run.console, std::vector<std::string>{}) << "console messages";
  EXPECT_EQ(run.page_requests, std::vector<std::string>{}) << "network requests";
  const render::RgbImage shot = render::readPng(work / "report.png");
  EXPECT_EQ(shot.width, 1280);
  EXPECT_GT(shot.height, 0);
  // Not blank: the red research-use banner is on screen.
  int red = 0;
  for (int y = 0; y < std::min(shot.height, 200); ++y)
    for (int x = 0; x < shot.width; x += 4) {
      const auto p = shot.at(x, y);
      red += p[0] > 150 && p[1] < 60 && p[2] < 60;
    }
  EXPECT_GT(red, 100) << "no research-use banner in " << (work / "report.png");
}

// Issue 16: the interactive 3D view draws in headless Chromium (software WebGL), with
// no console message and no network request; hiding a layer changes the picture.
TEST_F(ReportInBrowser, TheThreeDViewDrawsOfflineAndALayerToggleChangesIt) {
  if (!reportHas3dViewer())
    GTEST_SKIP() << "this build has no three.js (Debian's libjs-three): no 3D view to check";
  const fs::path work = fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "report-browser-3d";
  fs::remove_all(work);
  fs::create_directories(work / "renders");
  const nlohmann::json scene = scene3dJson(testing::sceneAnatomy(), testing::sceneTarget());
  testing::writeFile(work / "renders" / "best_3d.json", scene.dump());
  testing::writeFile(
      work / "renders" / "index.json",
      json({{"format", "bullseye-renders/1"},
            {"size", {160, 120}},
            {"targets",
             {{{"name", "best"}, {"views", json::object()}, {"scene_3d", "best_3d.json"}}}}})
          .dump());
  ReportFolderOptions options;
  options.renders = work / "renders";
  options.exports = false;
  const auto written = writeReportFolder(work, testing::sampleResults(), options);
  const std::string html = readText(written.report);
  ASSERT_NE(html.find("class=\"viewer-data\""), std::string::npos) << "no 3D view in the report";
  ASSERT_NE(html.find("OrbitControls"), std::string::npos) << "three.js is not inlined";
  EXPECT_EQ(externalReferences(html), std::vector<std::string>{});

  const BrowserRun run =
      loadInChromium(written.report, {}, work, "#viewer-selftest", work / "dom.html",
                     // Software WebGL (SwiftShader), as on a machine without a GPU.
                     "--enable-unsafe-swiftshader");
  ASSERT_EQ(run.status, 0) << run.log;
  // The self-test's own readPixels makes the GL driver note a stall: that alone.
  std::vector<std::string> console;
  for (const std::string& line : run.console)
    if (line.find("GPU stall due to ReadPixels") == std::string::npos)
      console.push_back(line);
  EXPECT_EQ(console, std::vector<std::string>{}) << "console messages";
  EXPECT_EQ(run.page_requests, std::vector<std::string>{}) << "network requests";
  const std::string dom = readText(work / "dom.html");
  std::smatch lit;
  ASSERT_TRUE(std::regex_search(dom, std::regex("data-viewer-selftest=\"1\""))) << "no view ran";
  ASSERT_TRUE(std::regex_search(
      dom, lit,
      std::regex("data-lit-pixels=\"([0-9]+)\" data-lit-pixels-without-airway=\"([0-9]+)\"")))
      << dom.substr(0, 2000);
  const long with_airway = std::stol(lit[1]);
  const long without = std::stol(lit[2]);
  EXPECT_GT(with_airway, 2000) << "the canvas is blank";
  EXPECT_LT(without, with_airway) << "hiding the airway wall did not change the picture";
}

// Issue 16: printed, the report is the summary and then one A4 page a target, each
// with its four views, facts, path risks, warnings and plan sections.
TEST_F(ReportInBrowser, PrintsOneA4PageATarget) {
  const fs::path work = fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "report-browser-print";
  fs::remove_all(work);
  fs::create_directories(work / "renders");
  render::RgbImage image;
  image.width = 640;
  image.height = 640;
  image.pixels.assign(640 * 640 * 3, 90);
  json results = testing::sampleResults();
  json index_targets = json::array();
  for (json& t : results["targets"]) {
    const std::string name = t["name"].get<std::string>();
    json views = json::object();
    for (const char* view : {"bullseye", "overview", "slices", "chart"}) {
      const std::string file = name + "_" + view + ".png";
      render::writePng(image, work / "renders" / file);
      views[view] = file;
    }
    index_targets.push_back({{"name", name}, {"views", views}});
    if (!t["plan"].is_object())
      continue;
    json clearances = json::array();
    for (const char* structure : {"vessels", "pleura", "fissures", "extra_obstacles"})
      clearances.push_back({{"structure", structure},
                            {"segmented", true},
                            {"obstacle", true},
                            {"clearance_mm", 1.9},
                            {"at_mm", 36.6}});
    t["path"] = {{"clearances", clearances},
                 {"fissures_segmented", true},
                 {"fissure_crossings", {{{"at_mm", 13.2}, {"ras", {1.0, 2.0, 3.0}}}}},
                 {"target_across_fissure", false},
                 {"parenchyma_depth_mm", 63.6},
                 {"insertion_angle_deg", 74.1}};
    t["target_pleura_distance_mm"] = 4.5;
    t["warnings"] = {
        {{"code", "vessel_clearance"},
         {"reason", "the plan passes 1.91 mm from a vessel 36.6 mm from p_1, closer than 2.0 mm"}},
        {{"code", "fissure_crossed"},
         {"reason",
          "the plan crosses a fissure 1 time (at 13.2 mm from p_1): crossing a "
          "fissure raises the risk of a pneumothorax"}},
        {{"code", "target_near_pleura"},
         {"reason", "the target is 4.5 mm from the pleura, closer than 10.0 mm"}}};
  }
  testing::writeFile(work / "renders" / "index.json",
                     json({{"format", "bullseye-renders/1"}, {"targets", index_targets}}).dump());
  ReportFolderOptions options;
  options.renders = work / "renders";
  options.exports = false;
  const auto written = writeReportFolder(work, results, options);
  const fs::path pdf = work / "report.pdf";
  const std::string command = std::string("timeout 120 ") + kChromium +
                              " --headless --no-sandbox --disable-gpu --no-first-run"
                              " --disable-background-networking --user-data-dir='" +
                              (work / "profile").string() +
                              "' --no-pdf-header-footer --print-to-pdf='" + pdf.string() +
                              "' 'file://" + fs::absolute(written.report).string() + "' > '" +
                              (work / "chromium.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << readText(work / "chromium.log");
  const std::string bytes = readText(pdf);
  std::size_t pages = 0;  // "/Type /Page" objects (not "/Type /Pages")
  for (std::size_t at = bytes.find("/Type /Page"); at != std::string::npos;
       at = bytes.find("/Type /Page", at + 1))
    pages += at + 11 < bytes.size() && bytes[at + 11] != 's' ? 1 : 0;
  EXPECT_EQ(pages, 1U + results["targets"].size()) << "the summary, then a page a target";
  EXPECT_NE(bytes.find("/MediaBox [0 0 594.9"), std::string::npos) << "not A4";
}

// The checks above must be able to fail: a page with a remote image and a console
// error is caught by both.
TEST_F(ReportInBrowser, DetectorsCatchAConsoleErrorAndARemoteImage) {
  const fs::path work = fs::path(BULLSEYE_TEST_OUTPUT_DIR) / "report-browser-control";
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string page =
      "<!DOCTYPE html><html><body><img src=\"http://bullseye-test.invalid/x.png\">"
      "<script>console.error('control')</script></body></html>";
  testing::writeFile(work / "control.html", page);
  EXPECT_FALSE(externalReferences(page).empty());
  const BrowserRun run = loadInChromium(work / "control.html", work / "control.png", work);
  ASSERT_EQ(run.status, 0) << run.log;
  EXPECT_FALSE(run.console.empty());
  ASSERT_EQ(run.page_requests.size(), 1u);
  EXPECT_EQ(run.page_requests[0], "http://bullseye-test.invalid/x.png");
}

}  // namespace
}  // namespace bullseye::pipeline
