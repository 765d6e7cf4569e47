#pragma once

#include "image.hpp"
#include "offscreen_context.hpp"

namespace bullseye::render {

// The known scene that proves headless rendering works: a lit sphere of
// kTestSceneObjectColour in front of a kTestSceneBackground background, centred.
constexpr unsigned char kTestSceneBackground[3] = {26, 51, 77};
constexpr unsigned char kTestSceneObjectColour[3] = {230, 180, 40};

RgbImage renderTestScene(const OffscreenContext& context);

}  // namespace bullseye::render
