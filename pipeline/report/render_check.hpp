#pragma once

#include <array>
#include <cstdint>
#include <filesystem>

#include "offscreen_context.hpp"

namespace bullseye::pipeline {

// What `bullseye doctor` learns about headless rendering.
struct RenderCheck {
  render::GlInfo gl;
  int width = 0;
  int height = 0;
  std::array<std::uint8_t, 3> centre{};  // the pixel that must show the test object
  bool object_seen = false;
  bool background_seen = false;
  double milliseconds = 0.0;  // context, render and PNG together
};

// Renders the known test scene (render/test_scene.hpp) at size x size through EGL
// and writes it to `png`, whole or not at all. Throws render::RenderError when no
// context can be made; a wrong picture is reported in the result, not thrown, so
// that the caller can still point at the PNG.
RenderCheck checkHeadlessRendering(int size, render::EglPlatform platform,
                                   const std::filesystem::path& png);

}  // namespace bullseye::pipeline
