// View 2: the 3D overview (paper Fig. 6).

#include <algorithm>
#include <cmath>
#include <vector>

#include <vtkCamera.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextProperty.h>

#include "detail/vtk_offscreen_window.hpp"
#include "detail/vtk_scene_tools.hpp"
#include "geometry/angles.hpp"
#include "palette.hpp"
#include "views.hpp"

namespace bullseye::render {

using namespace detail;

namespace {

const Rgb kLungColour = palette::kLung;
const Rgb kAirwayColour = palette::kAirway;
const Rgb kVesselColour = palette::kVessels;
const Rgb kTargetColour = palette::kTarget;
const Rgb kPlanColour = palette::kPlan;
const Rgb kFunnelColour = palette::kFunnel;

struct CameraBasis {
  Eigen::Vector3d direction;  // of projection, eye -> focal point
  Eigen::Vector3d up;
  Eigen::Vector3d right;
};

// Three labelled RAS axes in a corner renderer whose camera turns with the main one.
vtkSmartPointer<vtkRenderer> orientationMarker(const CameraBasis& basis, int width, int height) {
  auto corner = vtkSmartPointer<vtkRenderer>::New();
  corner->SetLayer(1);
  const double side = 0.2 * std::min(width, height);
  corner->SetViewport(0.0, 0.0, side / width, side / height);
  corner->AutomaticLightCreationOff();
  vtkNew<vtkLight> light;
  light->SetLightTypeToHeadlight();
  corner->AddLight(light);
  const double scale = 1.6;
  const struct {
    Eigen::Vector3d axis;
    Rgb colour;
    const char* label;
  } axes[3] = {{Eigen::Vector3d::UnitX(), palette::kAxisRight, "R"},
               {Eigen::Vector3d::UnitY(), palette::kAxisAnterior, "A"},
               {Eigen::Vector3d::UnitZ(), palette::kAxisSuperior, "S"}};
  const int font = fontPx(height, 0.03);
  for (const auto& a : axes) {
    corner->AddActor(tubeActor({Eigen::Vector3d::Zero(), a.axis}, 0.07, a.colour));
    const Eigen::Vector3d tip = 1.3 * a.axis;
    const double x = 0.5 + tip.dot(basis.right) / (2.0 * scale);
    const double y = 0.5 + tip.dot(basis.up) / (2.0 * scale);
    corner->AddActor2D(textActor(a.label, x, y, font, a.colour, Anchor::Centre, true));
  }
  vtkCamera* camera = corner->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  const Eigen::Vector3d eye = -5.0 * basis.direction;
  camera->SetPosition(eye.x(), eye.y(), eye.z());
  camera->SetViewUp(basis.up.x(), basis.up.y(), basis.up.z());
  camera->SetParallelScale(scale);
  camera->SetClippingRange(1.0, 10.0);
  return corner;
}

}  // namespace

RgbImage renderOverview(const OffscreenContext& context, const AnatomyScene& anatomy,
                        const TargetScene& target, const OverviewViewOptions& options) {
  const int width = context.width();
  const int height = context.height();
  const bool has_plan = target.hasPlan();

  vtkNew<vtkRenderer> scene;
  scene->SetLayer(0);
  scene->SetBackground(options.background[0], options.background[1], options.background[2]);
  scene->AutomaticLightCreationOff();
  vtkNew<vtkLight> headlight;
  headlight->SetLightTypeToHeadlight();
  scene->AddLight(headlight);

  const double max_distance = maxBoundaryDistance(target);
  if (anatomy.airway_wall && !anatomy.airway_wall->triangles.empty()) {
    auto poly = toPolyData(*anatomy.airway_wall);
    setCellColours(*poly, wallColours(*anatomy.airway_wall, target, options.colours, max_distance,
                                      kAirwayColour));
    scene->AddActor(surfaceActor(poly, kAirwayColour, 1.0, 0.35, 0.65));
  }
  if (anatomy.vessels && !anatomy.vessels->triangles.empty())
    scene->AddActor(surfaceActor(toPolyData(*anatomy.vessels), kVesselColour, 1.0, 0.3, 0.7));
  if (anatomy.lung && !anatomy.lung->triangles.empty()) {
    auto lung =
        surfaceActor(toPolyData(*anatomy.lung), kLungColour, options.lung_opacity, 0.5, 0.5);
    scene->AddActor(lung);
  }
  scene->AddActor(sphereActor(target.target, options.target_radius_mm, kTargetColour));

  // What the camera frames: the plan, its funnel and the target.
  std::vector<Eigen::Vector3d> framed = {target.target};
  double frame_pad = options.target_radius_mm;
  if (has_plan) {
    const std::vector<Eigen::Vector3d> line = planPolyline(*target.plan, 1.0);
    framed.insert(framed.end(), line.begin(), line.end());
    scene->AddActor(tubeActor(line, options.plan_tube_radius_mm, kPlanColour));
    for (const FunnelDisc& d : target.funnel)
      frame_pad = std::max(frame_pad, d.radius_mm);
    if (target.funnel.size() >= 2) {
      auto funnel = surfaceActor(funnelSurface(target.funnel), kFunnelColour,
                                 options.funnel_opacity, 0.4, 0.6);
      scene->AddActor(funnel);
    }
  }
  Eigen::Vector3d lo = framed.front();
  Eigen::Vector3d hi = framed.front();
  for (const Eigen::Vector3d& p : framed) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d focal = 0.5 * (lo + hi);
  double bound = 0.0;
  for (const Eigen::Vector3d& p : framed)
    bound = std::max(bound, (p - focal).norm());
  const double frame_radius =
      std::max(options.context_factor * (bound + frame_pad),
               has_plan ? options.min_frame_radius_mm : options.no_plan_frame_radius_mm);

  // Looking from the patient's front (anterior), turned so the plan lies across the view.
  const Eigen::Vector3d chord =
      has_plan ? Eigen::Vector3d(target.target - target.insertion_point) : Eigen::Vector3d::UnitZ();
  // From the front (anterior) across the plan, tilted toward the target's side so U,
  // which faces the target, is seen on the airway wall.
  const Eigen::Vector3d across =
      chord.norm() > 1e-6 ? viewUpFor(chord, Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX())
                          : Eigen::Vector3d::UnitY();
  const double tilt = has_plan ? degreesToRadians(options.tilt_toward_target_deg) : 0.0;
  const Eigen::Vector3d toward_eye =
      (std::cos(tilt) * across + std::sin(tilt) * chord.normalized()).normalized();
  CameraBasis basis;
  basis.direction = -toward_eye;
  basis.up = viewUpFor(basis.direction, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
  basis.right = basis.direction.cross(basis.up).normalized();
  const double view_angle_deg = 30.0;
  const double aspect = static_cast<double>(width) / height;
  const double half_angle = degreesToRadians(0.5 * view_angle_deg);
  double distance = frame_radius / std::sin(half_angle);
  if (aspect < 1.0)
    distance /= aspect;
  vtkCamera* camera = scene->GetActiveCamera();
  camera->SetViewAngle(view_angle_deg);
  camera->SetFocalPoint(focal.x(), focal.y(), focal.z());
  const Eigen::Vector3d eye = focal + distance * toward_eye;
  camera->SetPosition(eye.x(), eye.y(), eye.z());
  camera->SetViewUp(basis.up.x(), basis.up.y(), basis.up.z());
  // Anatomy between the eye and the framed sphere would hide the plan: clip it.
  camera->SetClippingRange(std::max(1.0, distance - 1.2 * frame_radius),
                           distance + 6.0 * frame_radius);
  if (anatomy.airway_wall && !anatomy.airway_wall->triangles.empty()) {
    if (auto pieces = validPiecesActor(target, options.colours, max_distance, 0.35, 0.65, *camera))
      scene->AddActor(pieces);
  }

  vtkNew<vtkRenderer> overlay;
  overlay->SetLayer(1);
  overlay->InteractiveOff();
  const Rgb dark = palette::kTextOnLight;
  const Rgb grey = palette::kQuietTextOnLight;
  const int big = fontPx(height, 0.036);
  const int small = fontPx(height, 0.021);
  std::string caption = target.name;
  if (has_plan)
    caption += "    R = " + formatMm(target.robustness_radius_mm) + " mm";
  else
    caption += "    no plan found" + (target.status.empty() ? "" : " (" + target.status + ")");
  auto boxed = [](vtkSmartPointer<vtkTextActor> text) {
    text->GetTextProperty()->SetBackgroundColor(1.0, 1.0, 1.0);
    text->GetTextProperty()->SetBackgroundOpacity(0.75);
    return text;
  };
  overlay->AddActor2D(boxed(textActor(caption, 0.03, 0.97, big, dark, Anchor::TopLeft, true)));
  const std::string legend =
      has_plan ? "lung (grey), airways (yellow), vessels (red), target (pink),\n"
                 "plan (green), funnel (blue), valid insertion surface U (bullseye colours)"
               : "lung (grey), airways (yellow), vessels (red), target (pink)";
  overlay->AddActor2D(
      boxed(textActor(legend, 0.03, 0.97 - 1.5 * big / static_cast<double>(height), small, grey)));
  overlay->AddActor2D(boxed(textActor("3D overview, view from " + directionLetters(toward_eye),
                                      0.97, 0.02, small, grey, Anchor::BottomRight)));

  auto window = makeRenderWindow(context);
  window->SetNumberOfLayers(2);
  window->AddRenderer(scene);
  window->AddRenderer(overlay);
  window->AddRenderer(orientationMarker(basis, width, height));
  return renderToImage(*window);
}

}  // namespace bullseye::render
