#include "palette.hpp"
#include "report/scene_3d.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "scene_3d_support.hpp"

namespace bullseye::pipeline {
namespace {

using nlohmann::json;

std::string base64Decode(const std::string& text) {
  static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned value = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=')
      break;
    value = (value << 6) | static_cast<unsigned>(alphabet.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((value >> bits) & 0xff);
    }
  }
  return out;
}

template <typename T>
std::vector<T> decoded(const json& layer, const char* key) {
  const std::string bytes = base64Decode(layer[key].get<std::string>());
  std::vector<T> values(bytes.size() / sizeof(T));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(T));
  return values;
}

const json& layerNamed(const json& scene, const std::string& name) {
  for (const json& layer : scene["layers"])
    if (layer["name"] == name)
      return layer;
  throw std::runtime_error("no layer " + name);
}

TEST(Scene3d, LayersAreTheAnatomyNearThePlanRelativeToTheTarget) {
  const render::AnatomyScene anatomy = testing::sceneAnatomy();
  const render::TargetScene target = testing::sceneTarget();
  Scene3dOptions options;
  options.airway_radius_mm = 10.0;
  const json scene = scene3dJson(anatomy, target, options);
  EXPECT_EQ(scene["format"], "bullseye-scene/1");
  EXPECT_EQ(scene["coordinate_system"], "RAS");
  EXPECT_EQ(scene["origin_ras"], json::array({0.0, 0.0, 40.0}));
  std::set<std::string> names;
  for (const json& layer : scene["layers"])
    names.insert(layer["name"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"airway", "vessels", "valid_surface", "funnel", "plan"}))
      << "no lung mesh given, so no lung layer";

  // The airway layer: exactly the wall triangles with a corner within 10 mm of the
  // plan's points (every 2 mm from p_1 to the target), positions less the origin.
  const json& airway = layerNamed(scene, "airway");
  const std::vector<float> positions = decoded<float>(airway, "positions");
  const std::vector<std::uint32_t> indices = decoded<std::uint32_t>(airway, "indices");
  ASSERT_EQ(positions.size(), 3 * airway["vertex_count"].get<std::size_t>());
  ASSERT_EQ(indices.size(), 3 * airway["triangle_count"].get<std::size_t>());
  std::size_t expected = 0;
  const TriangleMesh& wall = *anatomy.airway_wall;
  for (std::size_t t = 0; t < wall.triangleCount(); ++t) {
    bool near = false;
    for (int c = 0; c < 3; ++c)
      for (const PlanSample& s : target.plan->sample(2.0))
        near = near || (wall.corner(t, c) - s.pose.position).norm() <= 10.0;
    expected += near ? 1 : 0;
  }
  EXPECT_EQ(indices.size() / 3, expected);
  for (const std::uint32_t i : indices) {
    ASSERT_LT(i, positions.size() / 3);
    EXPECT_NEAR(positions[3 * i + 2], -40.0F, 1e-5) << "the wall z = 0, 40 mm below the target";
  }
  // U: its six triangles (boundary distances 0, 0.5, ... 2.5 mm), coloured per vertex
  // with the bullseye view's map: pale at the boundary, deep at the most robust.
  const json& u = layerNamed(scene, "valid_surface");
  EXPECT_EQ(u["triangle_count"], 6U);
  const std::vector<float> colours = decoded<float>(u, "colours");
  ASSERT_EQ(colours.size(), 6U * 3U * 3U);
  for (std::size_t k = 0; k < 6; ++k) {
    const palette::Colour expected_colour = palette::robustness(0.5 * static_cast<double>(k), 2.5);
    for (std::size_t c = 0; c < 3; ++c)
      EXPECT_FLOAT_EQ(colours[9 * k + c], static_cast<float>(expected_colour[c])) << k;
  }
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_NEAR(palette::robustness(0.0, 2.5)[c], palette::kRobustnessLow[c], 1e-12);
    EXPECT_NEAR(palette::robustness(2.5, 2.5)[c], palette::kRobustnessHigh[c], 1e-12);
  }
  EXPECT_EQ(layerNamed(scene, "airway")["colour"], json(palette::kWall));
  EXPECT_EQ(layerNamed(scene, "vessels")["colour"], json(palette::kVessels));
  // The plan and the insertion point.
  EXPECT_GT(layerNamed(scene, "plan")["triangle_count"].get<int>(), 0);
  EXPECT_EQ(scene["points"]["insertion"], json::array({0.0, 0.0, -40.0}));
  EXPECT_EQ(scene["points"]["target"], json::array({0.0, 0.0, 0.0}));
}

// A triangle valid only in part is drawn by its valid pieces, lifted off the wall as
// the whole ones are.
TEST(Scene3d, TheValidPiecesOfPartialTrianglesAreInU) {
  const render::AnatomyScene anatomy = testing::sceneAnatomy();
  render::TargetScene target = testing::sceneTarget();
  const Eigen::Vector3d a(1.0, 1.0, 0.0), b(1.5, 1.0, 0.0), c(1.0, 1.5, 0.0);
  target.valid_pieces.push_back({{a, b, c}, 0.25});
  target.valid_pieces.push_back({{b, Eigen::Vector3d(1.5, 1.5, 0.0), c}, 0.5});
  const json scene = scene3dJson(anatomy, target, {});
  const json& u = layerNamed(scene, "valid_surface");
  EXPECT_EQ(u["triangle_count"], 8U) << "six whole triangles and two pieces";
  const std::vector<float> positions = decoded<float>(u, "positions");
  const std::vector<std::uint32_t> indices = decoded<std::uint32_t>(u, "indices");
  ASSERT_EQ(indices.size(), 24U);
  // The first piece's corners, less the origin (0, 0, 40), lifted 0.05 mm toward +z.
  const std::uint32_t first = indices[18];
  EXPECT_NEAR(positions[3 * first + 0], 1.0F, 1e-5);
  EXPECT_NEAR(positions[3 * first + 1], 1.0F, 1e-5);
  EXPECT_NEAR(positions[3 * first + 2], -40.0F + 0.05F, 1e-5);
}

TEST(Scene3d, WithoutAPlanOnlyTheTargetAndTheAnatomyAroundIt) {
  render::TargetScene target = testing::sceneTarget();
  target.plan.reset();
  const json scene = scene3dJson(testing::sceneAnatomy(), target);
  for (const json& layer : scene["layers"])
    EXPECT_TRUE(layer["name"] == "airway" || layer["name"] == "vessels") << layer["name"];
  EXPECT_FALSE(scene["points"].contains("insertion"));
}

}  // namespace
}  // namespace bullseye::pipeline
