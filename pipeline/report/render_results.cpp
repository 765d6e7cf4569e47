#include "report/render_results.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <sstream>

#include "errors.hpp"
#include "formats/file_names.hpp"
#include "formats/staged_output.hpp"
#include "image.hpp"
#include "report/scene_3d.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

const std::vector<std::string>& renderViewNames() {
  static const std::vector<std::string> names = {"bullseye", "region",       "overview",
                                                 "slices",   "bronchoscopy", "chart"};
  return names;
}

std::vector<std::string> parseRenderViews(const std::string& list) {
  std::vector<std::string> views;
  std::stringstream stream(list);
  std::string view;
  while (std::getline(stream, view, ',')) {
    if (view.empty())
      continue;
    const auto& known = renderViewNames();
    if (std::find(known.begin(), known.end(), view) == known.end())
      throw InputError("--views: unknown view '" + view +
                       "' (expected bullseye, region, overview, slices, bronchoscopy or chart)");
    if (std::find(views.begin(), views.end(), view) == views.end())
      views.push_back(view);
  }
  if (views.empty())
    throw InputError("--views: no view given");
  return views;
}

json renderInputs(const RenderInputs& inputs, const RenderOptions& options,
                  const std::filesystem::path& dir) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw InputError("render size " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " is outside 16..8192 pixels");
  const auto start = Clock::now();
  std::map<std::string, double> ms;
  ms["load"] = inputs.load_seconds * 1000.0;
  const auto context_start = Clock::now();
  const auto context =
      render::OffscreenContext::create(options.width, options.height, options.platform);
  ms["context"] = millisecondsSince(context_start);

  StagedOutput staged(dir, "render", options.force);
  json targets = json::array();
  std::vector<std::string> names;
  for (const render::TargetScene& target : inputs.targets)
    names.push_back(target.name);
  const std::vector<std::string> stems = uniqueFileStems(names);
  for (std::size_t t = 0; t < inputs.targets.size(); ++t) {
    const render::TargetScene& target = inputs.targets[t];
    const std::string& stem = stems[t];
    json views = json::object();
    for (const std::string& view : options.views) {
      const auto view_start = Clock::now();
      render::RgbImage image;
      if (view == "bullseye")
        image = render::renderBullseye(*context, inputs.anatomy, target, options.bullseye);
      else if (view == "region")
        image = render::renderStartRegion(*context, inputs.anatomy, target, options.bullseye);
      else if (view == "overview")
        image = render::renderOverview(*context, inputs.anatomy, target, options.overview);
      else if (view == "slices")
        image = render::renderSlices(*context, inputs.anatomy, target, options.slices);
      else if (view == "bronchoscopy")
        image = render::renderBronchoscopy(*context, inputs.anatomy, target, options.bronchoscopy);
      else if (view == "chart")
        image = render::renderConvergence(*context, target, options.chart);
      else
        throw InputError("unknown view '" + view + "'");
      const std::string file = stem + "_" + view + ".png";
      render::writePng(image, staged.dir() / file);
      ms[view] += millisecondsSince(view_start);
      views[view] = file;
    }
    // The interactive 3D view's data, for the report (scene_3d.hpp).
    const std::string scene_file = stem + "_3d.json";
    writeFileAtomically(staged.dir() / scene_file, scene3dJson(inputs.anatomy, target).dump());
    targets.push_back({{"name", target.name}, {"views", views}, {"scene_3d", scene_file}});
  }
  ms["total"] = millisecondsSince(start) + ms["load"];
  json index = {
      {"format", "bullseye-renders/1"},          {"size", {options.width, options.height}},
      {"gl_renderer", context->info().renderer}, {"targets", targets},
      {"cache_problems", inputs.cache_problems}, {"milliseconds", ms}};
  writeFileAtomically(staged.dir() / "index.json", index.dump(2) + "\n");
  staged.commit();
  return index;
}

json renderResults(const json& results, const RenderOptions& options,
                   const std::filesystem::path& dir, const std::string& source) {
  RenderOptions effective = options;
  const bool needs_volumes =
      std::find(options.views.begin(), options.views.end(), "slices") != options.views.end();
  const bool needs_meshes =
      std::find(options.views.begin(), options.views.end(), "overview") != options.views.end();
  effective.inputs.load_volumes = options.inputs.load_volumes && needs_volumes;
  effective.inputs.build_meshes = options.inputs.build_meshes && needs_meshes;
  const RenderInputs inputs = loadRenderInputs(results, effective.inputs, source);
  return renderInputs(inputs, effective, dir);
}

}  // namespace bullseye::pipeline
