#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "image.hpp"
#include "offscreen_context.hpp"
#include "test_scene.hpp"

namespace bullseye::render {
namespace {

class Offscreen : public ::testing::Test {
 protected:
  void SetUp() override {
    // The point is rendering with no X server at all.
    unsetenv("DISPLAY");
    context_ = OffscreenContext::create(200, 160);
  }
  std::unique_ptr<OffscreenContext> context_;
};

TEST_F(Offscreen, ContextReportsARealOpenGl) {
  const GlInfo& gl = context_->info();
  EXPECT_FALSE(gl.renderer.empty());
  EXPECT_NE(gl.renderer, "unknown");
  // A 3.2+ core context: the version string starts with the major number.
  ASSERT_FALSE(gl.version.empty());
  EXPECT_GE(gl.version[0], '3');
}

TEST_F(Offscreen, TestSceneHasBackgroundAtCornersAndObjectAtCentre) {
  const RgbImage image = renderTestScene(*context_);
  ASSERT_EQ(image.width, 200);
  ASSERT_EQ(image.height, 160);
  for (auto [x, y] : {std::pair{0, 0}, {199, 0}, {0, 159}, {199, 159}}) {
    EXPECT_LE(channelDifference(image.at(x, y), kTestSceneBackground), 4) << x << "," << y;
  }
  EXPECT_LE(channelDifference(image.at(100, 80), kTestSceneObjectColour), 8);
  // The sphere is round and centred: equal extent left and right of the centre.
  int left = 0;
  int right = 0;
  for (int x = 0; x < 100; ++x)
    left += channelDifference(image.at(x, 80), kTestSceneBackground) > 4;
  for (int x = 100; x < 200; ++x)
    right += channelDifference(image.at(x, 80), kTestSceneBackground) > 4;
  EXPECT_GT(left, 10);
  EXPECT_NEAR(left, right, 2);
}

TEST_F(Offscreen, RenderingIsDeterministic) {
  const RgbImage a = renderTestScene(*context_);
  const RgbImage b = renderTestScene(*context_);
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST_F(Offscreen, PngRoundTrip) {
  const RgbImage image = renderTestScene(*context_);
  const std::filesystem::path dir = BULLSEYE_TEST_OUTPUT_DIR;
  std::filesystem::create_directories(dir);
  const auto file = dir / "offscreen_roundtrip.png";
  writePng(image, file);
  const RgbImage back = readPng(file);
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.pixels, image.pixels);
}

TEST(OffscreenErrors, BadSizeAndPlatformAreClearErrors) {
  EXPECT_THROW(OffscreenContext::create(0, 10), RenderError);
  EXPECT_THROW(parseEglPlatform("glx"), RenderError);
  EXPECT_THROW(readPng("/nonexistent/file.png"), RenderError);
}

}  // namespace
}  // namespace bullseye::render
