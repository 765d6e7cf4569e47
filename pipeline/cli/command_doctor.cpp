#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "cli/versions.hpp"
#include "report/render_check.hpp"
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
  for (const auto& [name, version] : libraryVersions()) {
    std::cout << "  " << name << ' ' << version << '\n';
  }
  const std::filesystem::path out(options.out);
  const pipeline::RenderCheck check = pipeline::checkHeadlessRendering(
      options.size, render::parseEglPlatform(options.platform), out);
  const render::GlInfo& gl = check.gl;
  std::cout << "EGL platform: " << gl.platform << " (" << gl.egl_vendor << ", EGL "
            << gl.egl_version << ")\n"
            << "GL vendor:    " << gl.vendor << '\n'
            << "GL renderer:  " << gl.renderer << '\n'
            << "GL version:   " << gl.version << '\n';
  if (!check.object_seen || !check.background_seen) {
    throw render::RenderError("the test scene rendered wrongly (centre " +
                              std::to_string(check.centre[0]) + "," +
                              std::to_string(check.centre[1]) + "," +
                              std::to_string(check.centre[2]) + "); see " + out.string());
  }
  std::cout << "Rendered a " << check.width << "x" << check.height << " test scene to "
            << out.string() << " in " << static_cast<int>(check.milliseconds)
            << " ms: headless rendering works.\n";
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
