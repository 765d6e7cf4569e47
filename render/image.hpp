#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace bullseye::render {

// An 8-bit RGB image, rows from the top, as written to PNG.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 3

  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                           static_cast<std::size_t>(x)) *
                          3;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
};

// Largest per-channel difference between a pixel and a colour.
inline int channelDifference(const std::array<std::uint8_t, 3>& pixel, const unsigned char* rgb) {
  int worst = 0;
  for (std::size_t c = 0; c < 3; ++c) {
    const int d = static_cast<int>(pixel[c]) - static_cast<int>(rgb[c]);
    worst = std::max(worst, d < 0 ? -d : d);
  }
  return worst;
}

// Throws RenderError naming the file when it cannot be written or read.
void writePng(const RgbImage& image, const std::filesystem::path& file);
RgbImage readPng(const std::filesystem::path& file);

}  // namespace bullseye::render
