#include "report/convergence_chart.hpp"

#include "image.hpp"
#include "offscreen_context.hpp"
#include "views.hpp"

namespace bullseye::pipeline {

void writeConvergenceChart(const std::vector<ConvergenceSeries>& series, const std::string& title,
                           const std::string& x_title, const std::filesystem::path& png) {
  render::TargetScene scene;
  scene.name = png.parent_path().filename().string();
  for (const ConvergenceSeries& s : series)
    scene.history.push_back(render::HistorySeries{s.name, s.points});
  const auto context = render::OffscreenContext::create(1200, 800);
  render::ChartViewOptions options;
  options.title = title;
  options.x_title = x_title;
  options.show_result = false;
  render::writePng(render::renderConvergence(*context, scene, options), png);
}

}  // namespace bullseye::pipeline
