#pragma once

// Strict golden-image comparison for the render tests (DESIGN.md section 4): a pixel
// differs when any channel differs by more than `channel_tolerance`; an image matches
// when at most `max_differing_fraction` of its pixels differ. No shift forgiveness.

#include <cstdlib>
#include <filesystem>
#include <string>

#include "image.hpp"

namespace bullseye::render::testing {

struct GoldenTolerance {
  int channel_tolerance = 16;
  double max_differing_fraction = 0.005;
};

struct ImageComparison {
  bool same_size = false;
  std::size_t differing = 0;
  std::size_t total = 0;
  int max_channel_difference = 0;
  double fraction() const { return total == 0 ? 1.0 : static_cast<double>(differing) / total; }
  bool matches(const GoldenTolerance& t) const {
    return same_size && fraction() <= t.max_differing_fraction;
  }
  std::string describe() const;
};

// `diff` (optional) gets a picture: black where equal, red where a pixel differs,
// scaled grey for differences within tolerance.
ImageComparison compareImages(const RgbImage& expected, const RgbImage& actual,
                              const GoldenTolerance& tolerance = {}, RgbImage* diff = nullptr);

// The baseline tests/golden/<name>.png.
std::filesystem::path goldenPath(const std::string& name);
// Where failing tests leave <name>.actual.png and <name>.diff.png.
std::filesystem::path goldenOutputDir();
bool updatingGoldens();  // BULLSEYE_UPDATE_GOLDEN=1

// Compares `actual` with the baseline; on a mismatch writes the actual and diff
// images and returns a message naming them. With BULLSEYE_UPDATE_GOLDEN=1 the
// baseline is rewritten instead and the result is "".
std::string checkGolden(const std::string& name, const RgbImage& actual,
                        const GoldenTolerance& tolerance = {});

}  // namespace bullseye::render::testing
