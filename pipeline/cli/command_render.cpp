#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "report/render_results.hpp"

namespace bullseye::cli {

namespace {

struct RenderCommandOptions {
  std::string result;
  std::string out;
  std::string views = "bullseye,region,overview,slices,chart";
  std::string size = "1024x1024";
  std::string platform = "auto";
  std::string case_file;
  bool force = false;
  CacheFlags cache;
};

void parseSize(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  try {
    if (x == std::string::npos)
      throw std::invalid_argument(text);
    std::size_t used_w = 0;
    std::size_t used_h = 0;
    width = std::stoi(text.substr(0, x), &used_w);
    height = std::stoi(text.substr(x + 1), &used_h);
    if (used_w != x || used_h != text.size() - x - 1)
      throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw InputError("--size: expected WIDTHxHEIGHT in pixels (e.g. 1024x1024), got '" + text +
                     "'");
  }
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw InputError("--size: " + text + " is outside 16..8192 pixels");
}

void runRender(const RenderCommandOptions& o) {
  const nlohmann::json results = pipeline::readJsonFile(o.result);
  pipeline::RenderOptions options;
  options.views = pipeline::parseRenderViews(o.views);
  parseSize(o.size, options.width, options.height);
  options.platform = render::parseEglPlatform(o.platform);
  options.inputs.case_file = o.case_file;
  options.force = o.force;
  options.inputs.environment = o.cache.options();
  const nlohmann::json index = pipeline::renderResults(results, options, o.out, o.result);
  for (const auto& problem : index["cache_problems"])
    std::cerr << "bullseye: warning: environment cache: " << problem.get<std::string>() << '\n';
  std::size_t files = 0;
  for (const auto& target : index["targets"])
    files += target["views"].size();
  std::cout << "Rendered " << files << " view(s) of " << index["targets"].size() << " target(s) at "
            << options.width << "x" << options.height << " to " << o.out << " ("
            << index["gl_renderer"].get<std::string>() << ")\n";
  for (const auto& [name, ms] : index["milliseconds"].items())
    std::cout << "  " << name << ": " << static_cast<long>(ms.get<double>()) << " ms\n";
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto o = std::make_shared<RenderCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render a result's planning views to PNG (bullseye, 3D overview, CT slices, chart)");
  cmd->add_option("result", o->result, "Result file (results.json, bullseye-results/1)")
      ->required();
  cmd->add_option("--out", o->out, "Output folder (PNGs and index.json)")->required();
  cmd->add_flag("--force", o->force,
                "If --out holds files bullseye did not write, move them aside instead of "
                "refusing");
  cmd->add_option("--views", o->views,
                  "Comma-separated views: bullseye,region,overview,slices,chart")
      ->capture_default_str();
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT in pixels")->capture_default_str();
  o->cache.add(*cmd);
  cmd->add_option("--egl-platform", o->platform, "auto, surfaceless or device")
      ->capture_default_str();
  cmd->add_option("--case", o->case_file,
                  "Case file (default: the case_file recorded in the result)");
  cmd->callback([o] { runRender(*o); });
}

}  // namespace bullseye::cli
