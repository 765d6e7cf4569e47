#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "formats/versions.hpp"
#include "image.hpp"
#include "offscreen_context.hpp"
#include "test_scene.hpp"
#include "version.hpp"

namespace bullseye::cli {

namespace {

struct DoctorOptions {
  std::string out = "bullseye-doctor.png";
  std::string platform = "auto";
  int size = 256;
};

void runDoctor(const DoctorOptions& options) {
  std::cout << "bullseye " << softwareVersion() << " (" << softwareCommit() << ")\n";
  for (const auto& [name, version] : pipeline::libraryVersions()) {
    std::cout << "  " << name << ' ' << version << '\n';
  }
  const auto start = std::chrono::steady_clock::now();
  const auto context = render::OffscreenContext::create(options.size, options.size,
                                                        render::parseEglPlatform(options.platform));
  const render::GlInfo& gl = context->info();
  std::cout << "EGL platform: " << gl.platform << " (" << gl.egl_vendor << ", EGL "
            << gl.egl_version << ")\n"
            << "GL vendor:    " << gl.vendor << '\n'
            << "GL renderer:  " << gl.renderer << '\n'
            << "GL version:   " << gl.version << '\n';

  const render::RgbImage image = render::renderTestScene(*context);
  const auto centre = image.at(image.width / 2, image.height / 2);
  const auto corner = image.at(0, 0);
  const bool object_seen = render::channelDifference(centre, render::kTestSceneObjectColour) <= 8;
  const bool background_seen = render::channelDifference(corner, render::kTestSceneBackground) <= 8;

  // Written beside the destination, then renamed: never a half-written PNG.
  const std::filesystem::path out(options.out);
  if (out.has_parent_path())
    std::filesystem::create_directories(out.parent_path());
  const std::filesystem::path partial = out.string() + ".partial";
  render::writePng(image, partial);
  std::filesystem::rename(partial, out);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  if (!object_seen || !background_seen) {
    throw render::RenderError("the test scene rendered wrongly (centre " +
                              std::to_string(centre[0]) + "," + std::to_string(centre[1]) + "," +
                              std::to_string(centre[2]) + "); see " + out.string());
  }
  std::cout << "Rendered a " << image.width << "x" << image.height << " test scene to "
            << out.string() << " in " << static_cast<int>(ms) << " ms: headless rendering works.\n";
}

}  // namespace

void addDoctorCommand(CLI::App& app) {
  auto options = std::make_shared<DoctorOptions>();
  CLI::App* doctor = app.add_subcommand(
      "doctor", "Check headless rendering (EGL, no X server) and print library versions");
  doctor->add_option("--out", options->out, "PNG file for the test scene")->capture_default_str();
  doctor->add_option("--egl-platform", options->platform, "auto, surfaceless or device")
      ->capture_default_str();
  doctor->add_option("--size", options->size, "Test image width and height in pixels")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  doctor->callback([options] { runDoctor(*options); });
}

}  // namespace bullseye::cli
