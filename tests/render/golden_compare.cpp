#include "render/golden_compare.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace bullseye::render::testing {

std::string ImageComparison::describe() const {
  std::ostringstream out;
  if (!same_size) {
    out << "image sizes differ";
    return out.str();
  }
  out << differing << " of " << total << " pixels differ (" << 100.0 * fraction()
      << "%), largest channel difference " << max_channel_difference;
  return out.str();
}

ImageComparison compareImages(const RgbImage& expected, const RgbImage& actual,
                              const GoldenTolerance& tolerance, RgbImage* diff) {
  ImageComparison result;
  result.same_size = expected.width == actual.width && expected.height == actual.height &&
                     expected.pixels.size() == actual.pixels.size();
  if (!result.same_size)
    return result;
  result.total = static_cast<std::size_t>(expected.width) * expected.height;
  if (diff != nullptr) {
    diff->width = expected.width;
    diff->height = expected.height;
    diff->pixels.assign(expected.pixels.size(), 0);
  }
  for (std::size_t p = 0; p < result.total; ++p) {
    int worst = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const int d = std::abs(static_cast<int>(expected.pixels[p * 3 + c]) -
                             static_cast<int>(actual.pixels[p * 3 + c]));
      worst = std::max(worst, d);
    }
    result.max_channel_difference = std::max(result.max_channel_difference, worst);
    const bool differs = worst > tolerance.channel_tolerance;
    result.differing += differs ? 1 : 0;
    if (diff != nullptr) {
      if (differs) {
        diff->pixels[p * 3] = 255;
      } else {
        const auto g = static_cast<std::uint8_t>(std::min(255, worst * 8));
        diff->pixels[p * 3] = diff->pixels[p * 3 + 1] = diff->pixels[p * 3 + 2] = g;
      }
    }
  }
  return result;
}

std::filesystem::path goldenPath(const std::string& name) {
  return std::filesystem::path(BULLSEYE_SOURCE_DIR) / "tests" / "golden" / (name + ".png");
}

std::filesystem::path goldenOutputDir() {
  return std::filesystem::path(BULLSEYE_TEST_OUTPUT_DIR) / "golden";
}

bool updatingGoldens() {
  const char* flag = std::getenv("BULLSEYE_UPDATE_GOLDEN");
  return flag != nullptr && std::string(flag) == "1";
}

std::string checkGolden(const std::string& name, const RgbImage& actual,
                        const GoldenTolerance& tolerance) {
  const std::filesystem::path baseline = goldenPath(name);
  if (updatingGoldens()) {
    std::filesystem::create_directories(baseline.parent_path());
    writePng(actual, baseline);
    return "";
  }
  std::filesystem::create_directories(goldenOutputDir());
  const std::filesystem::path actual_file = goldenOutputDir() / (name + ".actual.png");
  const std::filesystem::path diff_file = goldenOutputDir() / (name + ".diff.png");
  if (!std::filesystem::exists(baseline)) {
    writePng(actual, actual_file);
    return "no baseline " + baseline.string() + " (run scripts/update-golden); the image is " +
           actual_file.string();
  }
  const RgbImage expected = readPng(baseline);
  RgbImage diff;
  const ImageComparison comparison = compareImages(expected, actual, tolerance, &diff);
  if (comparison.matches(tolerance))
    return "";
  writePng(actual, actual_file);
  if (comparison.same_size)
    writePng(diff, diff_file);
  return name + ": " + comparison.describe() + "; baseline " + baseline.string() + ", actual " +
         actual_file.string() + (comparison.same_size ? ", diff " + diff_file.string() : "");
}

}  // namespace bullseye::render::testing
