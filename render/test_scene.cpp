#include "test_scene.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>

#include "detail/vtk_offscreen_window.hpp"

namespace bullseye::render {

RgbImage renderTestScene(const OffscreenContext& context) {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(64);
  sphere->SetPhiResolution(64);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(kTestSceneObjectColour[0] / 255.0,
                                 kTestSceneObjectColour[1] / 255.0,
                                 kTestSceneObjectColour[2] / 255.0);
  // Full ambient, no diffuse or specular: the centre pixel has exactly the
  // object's colour, while the edge still shows the sphere was rasterised.
  actor->GetProperty()->SetAmbient(0.6);
  actor->GetProperty()->SetDiffuse(0.4);
  actor->GetProperty()->SetSpecular(0.0);

  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  renderer->SetBackground(kTestSceneBackground[0] / 255.0, kTestSceneBackground[1] / 255.0,
                          kTestSceneBackground[2] / 255.0);
  renderer->AutomaticLightCreationOff();
  vtkNew<vtkLight> headlight;
  headlight->SetLightTypeToHeadlight();
  headlight->SetIntensity(1.0);
  renderer->AddLight(headlight);
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetPosition(0.0, 0.0, 6.0);
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetViewAngle(30.0);

  auto window = makeRenderWindow(context);
  window->AddRenderer(renderer);
  return renderToImage(*window);
}

}  // namespace bullseye::render
