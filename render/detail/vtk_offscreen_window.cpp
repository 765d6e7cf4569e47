#include "detail/vtk_offscreen_window.hpp"

#include <vtkCommand.h>
#include <vtkNew.h>
#include <vtkUnsignedCharArray.h>

#include <string>

namespace bullseye::render {

vtkSmartPointer<vtkGenericOpenGLRenderWindow> makeRenderWindow(const OffscreenContext& context) {
  context.makeCurrent();
  auto window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  window->SetSize(context.width(), context.height());
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);  // deterministic pixels across drivers
  window->SetReadyForRendering(true);
  window->SetIsCurrent(true);
  window->SetForceMaximumHardwareLineWidth(1.0F);
  window->SetUseOffScreenBuffers(true);
  return window;
}

namespace {
// Collects VTK's error messages so a failed render becomes one RenderError.
class ErrorCollector : public vtkCommand {
 public:
  static ErrorCollector* New() { return new ErrorCollector; }
  void Execute(vtkObject*, unsigned long, void* call_data) override {
    if (call_data != nullptr && message.empty())
      message = static_cast<const char*>(call_data);
  }
  std::string message;
};
}  // namespace

RgbImage renderToImage(vtkGenericOpenGLRenderWindow& window) {
  vtkNew<ErrorCollector> errors;
  const unsigned long tag = window.AddObserver(vtkCommand::ErrorEvent, errors);
  window.Render();
  window.RemoveObserver(tag);
  if (!errors->message.empty()) {
    throw RenderError("VTK could not render off-screen: " + errors->message);
  }
  const int* size = window.GetSize();
  const int width = size[0];
  const int height = size[1];
  vtkNew<vtkUnsignedCharArray> data;
  // Read the render buffer VTK drew into (front: after its final blit).
  if (window.GetPixelData(0, 0, width - 1, height - 1, 0, data, 0) != 1) {
    throw RenderError("reading back the rendered pixels failed");
  }
  RgbImage image;
  image.width = width;
  image.height = height;
  image.pixels.resize(static_cast<std::size_t>(width * height * 3));
  const std::uint8_t* in = data->GetPointer(0);
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y) {
    std::copy_n(
        in + static_cast<std::size_t>(height - 1 - y) * row, row,
        image.pixels.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * row));
  }
  return image;
}

}  // namespace bullseye::render
