#pragma once

// Internal to render/: binds VTK to an OffscreenContext. VTK types never leave render/.

#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkSmartPointer.h>

#include "image.hpp"
#include "offscreen_context.hpp"

namespace bullseye::render {

// A VTK render window drawing into the context's current EGL surface. The
// context must outlive the window.
vtkSmartPointer<vtkGenericOpenGLRenderWindow> makeRenderWindow(const OffscreenContext& context);

// Renders the window and reads back its pixels. Throws RenderError when VTK could
// not initialise OpenGL on the context.
RgbImage renderToImage(vtkGenericOpenGLRenderWindow& window);

}  // namespace bullseye::render
