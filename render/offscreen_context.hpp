#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace bullseye::render {

// Thrown when no off-screen OpenGL context can be made or a render fails; the CLI
// turns it into one clear line.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which EGL platform hosts the context. `Auto` prefers a hardware EGL device (an
// NVIDIA GPU, say) and falls back to Mesa's surfaceless platform (llvmpipe).
enum class EglPlatform { Auto, Surfaceless, Device };

EglPlatform parseEglPlatform(const std::string& name);  // "auto", "surfaceless", "device"
std::string toString(EglPlatform platform);

struct GlInfo {
  std::string platform;  // the EGL platform actually used
  std::string egl_vendor;
  std::string egl_version;
  std::string vendor;    // GL_VENDOR
  std::string renderer;  // GL_RENDERER
  std::string version;   // GL_VERSION
};

// A desktop OpenGL 3.2+ core context on EGL with a pbuffer surface, current on the
// calling thread for its lifetime, without any X server (DESIGN.md section 4).
// Not copyable; one per rendering thread.
class OffscreenContext {
 public:
  // Throws RenderError naming the EGL step that failed.
  static std::unique_ptr<OffscreenContext> create(int width, int height,
                                                  EglPlatform platform = EglPlatform::Auto);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  const GlInfo& info() const { return info_; }
  int width() const { return width_; }
  int height() const { return height_; }
  void makeCurrent() const;

 private:
  OffscreenContext() = default;
  struct EglHandles;
  std::unique_ptr<EglHandles> egl_;
  GlInfo info_;
  int width_ = 0;
  int height_ = 0;
};

// Versions of the rendering stack this binary was built against.
std::string vtkVersionString();

}  // namespace bullseye::render
