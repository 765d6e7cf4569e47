#include "report/render_check.hpp"

#include <chrono>

#include "image.hpp"
#include "test_scene.hpp"

namespace bullseye::pipeline {

RenderCheck checkHeadlessRendering(int size, render::EglPlatform platform,
                                   const std::filesystem::path& png) {
  const auto start = std::chrono::steady_clock::now();
  const auto context = render::OffscreenContext::create(size, size, platform);
  RenderCheck check;
  check.gl = context->info();
  const render::RgbImage image = render::renderTestScene(*context);
  check.width = image.width;
  check.height = image.height;
  check.centre = image.at(image.width / 2, image.height / 2);
  check.object_seen = render::channelDifference(check.centre, render::kTestSceneObjectColour) <= 8;
  check.background_seen =
      render::channelDifference(image.at(0, 0), render::kTestSceneBackground) <= 8;
  if (png.has_parent_path())
    std::filesystem::create_directories(png.parent_path());
  render::writePng(image, png);
  check.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return check;
}

}  // namespace bullseye::pipeline
