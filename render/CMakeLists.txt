# bullseye_render: VTK off-screen scenes -> PNG through EGL, no X server.
# VTK rendering types stay inside this folder.

find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor
  FiltersCore FiltersSources FiltersGeneral
  IOImage
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D
  InteractionStyle)

add_library(bullseye_render STATIC
  offscreen_context.cpp
  detail/vtk_offscreen_window.cpp
  image.cpp
  test_scene.cpp
  detail/vtk_scene_tools.cpp
  bullseye_view.cpp
  overview_view.cpp
  slice_view.cpp
  chart_view.cpp
  bronchoscopy_view.cpp
)
add_library(bullseye::render ALIAS bullseye_render)
target_include_directories(bullseye_render PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(bullseye_render
  PUBLIC bullseye_core
  PRIVATE ${VTK_LIBRARIES} OpenGL::EGL OpenGL::OpenGL ${CMAKE_DL_LIBS})
# Executables must export the glewInit shim so VTK's call resolves to it before
# libGLEW's (see offscreen_context.cpp).
target_link_options(bullseye_render INTERFACE "LINKER:--export-dynamic-symbol=glewInit")
bullseye_set_warnings(bullseye_render)
vtk_module_autoinit(TARGETS bullseye_render MODULES ${VTK_LIBRARIES})
