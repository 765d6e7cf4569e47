#include "report/report.hpp"

#include <kainjow/mustache.hpp>

#include <stdexcept>

#include "formats/exports.hpp"
#include "formats/staged_output.hpp"
#include "report_scripts_embedded.hpp"
#include "report_templates_embedded.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;
namespace mustache = kainjow::mustache;

namespace {

// Model JSON -> mustache data. Numbers should already be strings in the model; any
// that are not are printed as JSON.
mustache::data toMustache(const json& j) {
  switch (j.type()) {
    case json::value_t::object: {
      mustache::data out{mustache::data::type::object};
      for (const auto& [key, value] : j.items())
        out.set(key, toMustache(value));
      return out;
    }
    case json::value_t::array: {
      mustache::data out{mustache::data::type::list};
      for (const json& value : j)
        out.push_back(toMustache(value));
      return out;
    }
    case json::value_t::string:
      return mustache::data{j.get<std::string>()};
    case json::value_t::boolean:
      return mustache::data{j.get<bool>() ? mustache::data::type::bool_true
                                          : mustache::data::type::bool_false};
    case json::value_t::null:
      return mustache::data{mustache::data::type::bool_false};
    default:
      return mustache::data{j.dump()};
  }
}

std::string joined(const char* const* pieces) {
  std::string text;
  for (; *pieces != nullptr; ++pieces)
    text += *pieces;
  return text;
}

bool threeJsAvailable() {
  return embedded::kThreeJs[0] != nullptr && embedded::kOrbitControlsJs[0] != nullptr;
}

}  // namespace

bool reportHas3dViewer() {
  return threeJsAvailable();
}

const std::string& reportTemplate() {
  static const std::string text = embedded::kReportTemplate;
  return text;
}

const std::string& reportCss() {
  static const std::string text = embedded::kReportCss;
  return text;
}

std::string renderReportHtml(const json& model) {
  mustache::mustache tmpl{reportTemplate()};
  if (!tmpl.is_valid())
    throw std::logic_error("report template: " + tmpl.error_message());
  mustache::data data = toMustache(model);
  data.set("report_css", reportCss());
  // The 3D viewer's scripts, once, when a target has a 3D view and this build has
  // three.js (libjs-three); inlined, so the report needs no network.
  if (model.value("has_scenes", false) && threeJsAvailable()) {
    data.set("three_js", joined(embedded::kThreeJs));
    data.set("orbit_controls_js", joined(embedded::kOrbitControlsJs));
    data.set("viewer_js", joined(embedded::kViewerJs));
    data.set("has_viewer_scripts", mustache::data::type::bool_true);
  }
  const std::string html = tmpl.render(data);
  if (!tmpl.is_valid())
    throw std::logic_error("report template: " + tmpl.error_message());
  return html;
}

ReportFolderResult writeReportFolder(const fs::path& folder, const json& results,
                                     const ReportFolderOptions& options) {
  ReportFolderResult out;
  const ReportImages images = loadReportImages(options.renders);
  const json model = buildReportModel(results, images, options.report);
  out.report = folder / "report.html";
  writeFileAtomically(out.report, renderReportHtml(model));
  if (options.exports)
    out.exports = writeExports(folder / "exports", results, options.airway);
  return out;
}

}  // namespace bullseye::pipeline
