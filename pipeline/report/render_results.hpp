#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "offscreen_context.hpp"
#include "report/render_inputs.hpp"
#include "views.hpp"

namespace bullseye::pipeline {

// Renders the planning views of every target of a result to PNG files
// `<target>_<view>.png` plus `index.json` ("bullseye-renders/1"):
//   {"format": "bullseye-renders/1", "size": [w, h],
//    "targets": [{"name": ..., "views": {"bullseye": "nodule-1_bullseye.png", ...}}],
//    "milliseconds": {"load": .., "context": .., "bullseye": .., ..., "total": ..}}
// The folder is written all-or-nothing (StagedOutput): it appears complete or not at all.

// View names, in the order they are rendered.
const std::vector<std::string>& renderViewNames();  // bullseye, overview, slices, chart
// "bullseye,chart" -> {"bullseye", "chart"}; throws InputError for an unknown view.
std::vector<std::string> parseRenderViews(const std::string& list);

struct RenderOptions {
  std::vector<std::string> views = renderViewNames();
  int width = 1024;
  int height = 1024;
  render::EglPlatform platform = render::EglPlatform::Auto;
  RenderInputOptions inputs;
  render::BullseyeViewOptions bullseye;
  render::OverviewViewOptions overview;
  render::SliceViewOptions slices;
  render::BronchoscopyViewOptions bronchoscopy;
  render::ChartViewOptions chart;
  bool force = false;  // move a foreign destination aside (StagedOutput) instead of refusing
};

// Loads the inputs (loadRenderInputs) and renders them into `dir`; returns the index.
// Throws InputError for a bad result or case, render::RenderError when no GL context
// can be made.
nlohmann::json renderResults(const nlohmann::json& results, const RenderOptions& options,
                             const std::filesystem::path& dir,
                             const std::string& source = "results.json");
// The same for inputs already in memory.
nlohmann::json renderInputs(const RenderInputs& inputs, const RenderOptions& options,
                            const std::filesystem::path& dir);

}  // namespace bullseye::pipeline
