#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/triangle_mesh.hpp"
#include "report/report_images.hpp"
#include "report/report_model.hpp"

namespace bullseye::pipeline {

// The self-contained HTML report of one case: CSS inline, images as data URIs, no
// script, no external URL. Every string from the model goes through the template's
// escaping {{ }}; only the report's own CSS is inserted verbatim.
std::string renderReportHtml(const nlohmann::json& model);
// Whether this build inlines three.js (libjs-three at configure time): without it the
// report has no interactive 3D view, and says so.
bool reportHas3dViewer();

// The template and the stylesheet compiled into the binary (from report_templates/).
const std::string& reportTemplate();
const std::string& reportCss();

struct ReportFolderOptions {
  ReportOptions report;
  // Folder with the renderer's index.json ("bullseye-renders/1") and its PNGs; empty
  // or absent: the report says "image not rendered" for every view.
  std::filesystem::path renders;
  // The airway wall (RAS mm) the results' triangle ids refer to, for the mesh
  // exports; null: markups and plan/funnel meshes only.
  const TriangleMesh* airway = nullptr;
  bool exports = true;  // write FOLDER/exports/
};

struct ReportFolderResult {
  std::filesystem::path report;                // FOLDER/report.html
  std::vector<std::filesystem::path> exports;  // every file written under FOLDER/exports/
};

// Writes FOLDER/report.html (and FOLDER/exports/, see exports.hpp) for a results.json
// document. FOLDER must exist; call it on a StagedOutput's dir() so the whole folder
// appears at once. Throws InputError for results that are not bullseye-results/1.
ReportFolderResult writeReportFolder(const std::filesystem::path& folder,
                                     const nlohmann::json& results,
                                     const ReportFolderOptions& options = {});

}  // namespace bullseye::pipeline
