#include "offscreen_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <dlfcn.h>

#include <cstring>
#include <sstream>
#include <vector>

#include <vtkVersion.h>

// VTK calls glewInit() once the context is current. Debian's GLEW is built for GLX,
// so with no X display its GLX half returns GLEW_ERROR_NO_GLX_DISPLAY after the GL
// entry points have already been loaded, and VTK gives up. This definition is found
// before libGLEW's (the executable exports it, see render/CMakeLists.txt), calls the
// real one and forgives exactly that error.
namespace {
constexpr unsigned int kGlewOk = 0;
constexpr unsigned int kGlewErrorNoGlxDisplay = 4;
}  // namespace

extern "C" __attribute__((visibility("default"))) unsigned int glewInit() {
  using GlewInitFn = unsigned int (*)();
  static const auto real = reinterpret_cast<GlewInitFn>(dlsym(RTLD_NEXT, "glewInit"));
  if (real == nullptr)
    return kGlewOk + 1;  // GLEW_ERROR_NO_GL_VERSION: no GLEW to run
  const unsigned int result = real();
  return result == kGlewErrorNoGlxDisplay ? kGlewOk : result;
}

namespace bullseye::render {

struct OffscreenContext::EglHandles {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;
};

EglPlatform parseEglPlatform(const std::string& name) {
  if (name == "auto")
    return EglPlatform::Auto;
  if (name == "surfaceless")
    return EglPlatform::Surfaceless;
  if (name == "device")
    return EglPlatform::Device;
  throw RenderError("unknown EGL platform '" + name + "' (expected auto, surfaceless or device)");
}

std::string toString(EglPlatform platform) {
  switch (platform) {
    case EglPlatform::Auto:
      return "auto";
    case EglPlatform::Surfaceless:
      return "surfaceless";
    case EglPlatform::Device:
      return "device";
  }
  return "unknown";
}

namespace {

std::string eglErrorName(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default: {
      std::ostringstream s;
      s << "EGL error 0x" << std::hex << code;
      return s.str();
    }
  }
}

[[noreturn]] void failEgl(const std::string& step) {
  throw RenderError("cannot create an off-screen OpenGL context: " + step + " failed (" +
                    eglErrorName(eglGetError()) + ")");
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr)
    return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + 1, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends)
      return true;
  }
  return false;
}

template <typename Fn>
Fn eglProc(const char* name) {
  return reinterpret_cast<Fn>(eglGetProcAddress(name));
}

// The first EGL device that is not Mesa's software rasteriser, or nullptr.
EGLDisplay hardwareDeviceDisplay(bool require) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_EXT_device_enumeration") &&
      !hasExtension(client, "EGL_EXT_device_base")) {
    if (require)
      throw RenderError("EGL device platform: EGL_EXT_device_enumeration is missing");
    return EGL_NO_DISPLAY;
  }
  auto query_devices = eglProc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto query_device_string = eglProc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  auto get_platform_display = eglProc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!query_devices || !query_device_string || !get_platform_display) {
    if (require)
      throw RenderError("EGL device platform: device functions are unavailable");
    return EGL_NO_DISPLAY;
  }
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count) || count <= 0) {
    if (require)
      throw RenderError("EGL device platform: no EGL devices found");
    return EGL_NO_DISPLAY;
  }
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
  query_devices(count, devices.data(), &count);
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = query_device_string(devices[static_cast<std::size_t>(i)], EGL_EXTENSIONS);
    const bool software = hasExtension(ext, "EGL_MESA_device_software");
    if (software && !require)
      continue;
    EGLDisplay display = get_platform_display(EGL_PLATFORM_DEVICE_EXT,
                                              devices[static_cast<std::size_t>(i)], nullptr);
    if (display != EGL_NO_DISPLAY)
      return display;
  }
  if (require)
    throw RenderError("EGL device platform: no device gave a display");
  return EGL_NO_DISPLAY;
}

EGLDisplay surfacelessDisplay() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_MESA_platform_surfaceless")) {
    throw RenderError(
        "cannot create an off-screen OpenGL context: EGL has no surfaceless platform "
        "(install Mesa's libegl-mesa0 and libgl1-mesa-dri)");
  }
  auto get_platform_display = eglProc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!get_platform_display)
    failEgl("eglGetProcAddress(eglGetPlatformDisplayEXT)");
  EGLDisplay display =
      get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY)
    failEgl("eglGetPlatformDisplayEXT(surfaceless)");
  return display;
}

std::string glString(GLenum name) {
  const auto* s = reinterpret_cast<const char*>(glGetString(name));
  return s != nullptr ? std::string(s) : std::string("unknown");
}

}  // namespace

std::unique_ptr<OffscreenContext> OffscreenContext::create(int width, int height,
                                                           EglPlatform platform) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw RenderError("image size " + std::to_string(width) + "x" + std::to_string(height) +
                      " is out of range (1..16384)");
  }
  std::unique_ptr<OffscreenContext> ctx(new OffscreenContext());
  ctx->egl_ = std::make_unique<EglHandles>();
  ctx->width_ = width;
  ctx->height_ = height;
  EglHandles& egl = *ctx->egl_;

  if (platform == EglPlatform::Device) {
    egl.display = hardwareDeviceDisplay(true);
    ctx->info_.platform = "device";
  } else if (platform == EglPlatform::Auto) {
    egl.display = hardwareDeviceDisplay(false);
    ctx->info_.platform = "device";
  }
  EGLint major = 0;
  EGLint minor = 0;
  if (egl.display != EGL_NO_DISPLAY && !eglInitialize(egl.display, &major, &minor)) {
    if (platform == EglPlatform::Device)
      failEgl("eglInitialize(device)");
    egl.display = EGL_NO_DISPLAY;  // auto: fall back to surfaceless
  }
  if (egl.display == EGL_NO_DISPLAY) {
    egl.display = surfacelessDisplay();
    ctx->info_.platform = "surfaceless";
    if (!eglInitialize(egl.display, &major, &minor))
      failEgl("eglInitialize(surfaceless)");
  }
  ctx->info_.egl_vendor = eglQueryString(egl.display, EGL_VENDOR);
  ctx->info_.egl_version = eglQueryString(egl.display, EGL_VERSION);

  const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                      EGL_PBUFFER_BIT,
                                      EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT,
                                      EGL_RED_SIZE,
                                      8,
                                      EGL_GREEN_SIZE,
                                      8,
                                      EGL_BLUE_SIZE,
                                      8,
                                      EGL_ALPHA_SIZE,
                                      8,
                                      EGL_DEPTH_SIZE,
                                      24,
                                      EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(egl.display, config_attributes, &config, 1, &configs) || configs < 1) {
    failEgl("eglChooseConfig(pbuffer, desktop OpenGL, RGBA8, depth 24)");
  }
  if (!eglBindAPI(EGL_OPENGL_API))
    failEgl("eglBindAPI(EGL_OPENGL_API)");

  const EGLint surface_attributes[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
  egl.surface = eglCreatePbufferSurface(egl.display, config, surface_attributes);
  if (egl.surface == EGL_NO_SURFACE)
    failEgl("eglCreatePbufferSurface");

  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       2,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  egl.context = eglCreateContext(egl.display, config, EGL_NO_CONTEXT, context_attributes);
  if (egl.context == EGL_NO_CONTEXT)
    failEgl("eglCreateContext(OpenGL 3.2 core)");
  ctx->makeCurrent();

  ctx->info_.vendor = glString(GL_VENDOR);
  ctx->info_.renderer = glString(GL_RENDERER);
  ctx->info_.version = glString(GL_VERSION);
  return ctx;
}

void OffscreenContext::makeCurrent() const {
  if (!eglMakeCurrent(egl_->display, egl_->surface, egl_->surface, egl_->context)) {
    failEgl("eglMakeCurrent");
  }
}

OffscreenContext::~OffscreenContext() {
  if (!egl_ || egl_->display == EGL_NO_DISPLAY)
    return;
  eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (egl_->context != EGL_NO_CONTEXT)
    eglDestroyContext(egl_->display, egl_->context);
  if (egl_->surface != EGL_NO_SURFACE)
    eglDestroySurface(egl_->display, egl_->surface);
  // No eglTerminate: the display is shared by every context of the process.
}

std::string vtkVersionString() {
  return vtkVersion::GetVTKVersion();
}

}  // namespace bullseye::render
