#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace bullseye::pipeline {

// One line of the convergence chart: best R (mm) over time (s), increasing time.
struct ConvergenceSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;
};

// The experiment's convergence chart (1200 x 800 PNG) written to `png`.
// Throws render::RenderError when no OpenGL context can be made, OutputError when
// the file cannot be written.
void writeConvergenceChart(const std::vector<ConvergenceSeries>& series, const std::string& title,
                           const std::string& x_title, const std::filesystem::path& png);

}  // namespace bullseye::pipeline
