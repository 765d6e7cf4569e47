// View 1: the bullseye (paper Fig. 1, bottom).

#include <algorithm>
#include <cmath>
#include <vector>

#include <vtkCamera.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "views.hpp"
#include "vtk_offscreen_window.hpp"
#include "vtk_scene_tools.hpp"

namespace bullseye::render {

using namespace detail;

namespace {

// The largest of 1, 2, 5 x 10^k mm not above `limit`.
double niceLength(double limit) {
  double best = 0.1;
  for (double decade = 0.1; decade <= 1000.0; decade *= 10.0) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m * decade <= limit)
        best = m * decade;
    }
  }
  return best;
}

}  // namespace

RgbImage renderBullseye(const OffscreenContext& context, const AnatomyScene& anatomy,
                        const TargetScene& target, const BullseyeViewOptions& options) {
  const int width = context.width();
  const int height = context.height();
  const bool has_plan = target.hasPlan();
  const Rgb white = {1.0, 1.0, 1.0};
  const Rgb light = {0.85, 0.85, 0.85};

  // Where to look: p_1 along the insertion direction; without a plan, the airway
  // wall closest to the target, looking toward the target.
  Eigen::Vector3d centre = target.insertion_point;
  Eigen::Vector3d direction = target.insertion_direction;
  if (!has_plan) {
    centre =
        anatomy.airway_wall ? closestVertex(*anatomy.airway_wall, target.target) : target.target;
    direction = target.target - centre;
  }
  if (direction.norm() < 1e-9)
    direction = Eigen::Vector3d::UnitY();
  direction.normalize();
  const double radius = has_plan ? target.robustness_radius_mm : 0.0;
  const double half_extent = std::max(options.extent_factor * radius, options.min_half_extent_mm);
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  // The shorter image side shows +-half_extent.
  const double parallel_scale = aspect >= 1.0 ? half_extent : half_extent / aspect;
  const double half_width = parallel_scale * aspect;
  const Eigen::Vector3d up =
      viewUpFor(direction, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());

  vtkNew<vtkRenderer> scene;
  scene->SetLayer(0);
  scene->SetBackground(options.background[0], options.background[1], options.background[2]);
  scene->AutomaticLightCreationOff();
  vtkNew<vtkLight> light_source;
  light_source->SetLightTypeToHeadlight();
  scene->AddLight(light_source);

  // The wall near p_1: within the view laterally and within +-2 half extents in
  // depth; the facing (lumen-side) triangles only, see below.
  const double max_distance = maxBoundaryDistance(target);
  if (anatomy.airway_wall && !anatomy.airway_wall->triangles.empty()) {
    const TriangleMesh& mesh = *anatomy.airway_wall;
    const double lateral_limit = std::hypot(half_width, parallel_scale) * 1.1;
    std::vector<int> kept;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3d offset = mesh.centroid(t) - centre;
      const double depth = offset.dot(direction);
      const double lateral = (offset - depth * direction).norm();
      if (lateral <= lateral_limit && depth >= -2.0 * half_extent && depth <= 2.0 * half_extent)
        kept.push_back(static_cast<int>(t));
    }
    const std::vector<Rgb> all =
        wallColours(mesh, target, options.colours, max_distance, options.wall_colour);
    std::vector<Rgb> colours;
    colours.reserve(kept.size());
    for (int t : kept)
      colours.push_back(all[static_cast<std::size_t>(t)]);
    auto poly = toPolyData(mesh, &kept);
    setCellColours(*poly, colours);
    auto wall = surfaceActor(poly, options.wall_colour, 1.0, 0.7, 0.3);
    // Seen from the lumen the wall shows its back (normals point into the
    // parenchyma); walls facing the camera belong to the far side of the lumen or to
    // other branches, which the bronchoscope cannot see: cull them.
    wall->GetProperty()->FrontfaceCullingOn();
    scene->AddActor(wall);
  }

  // Overlays on top of the wall: circle of radius R in the tangent plane, cross at p_1.
  vtkNew<vtkRenderer> overlay;
  overlay->SetLayer(1);
  overlay->SetActiveCamera(scene->GetActiveCamera());
  const double line_radius = half_extent * 0.006;
  const Eigen::Vector3d screen_right = direction.cross(up).normalized();
  if (has_plan && radius > 0.0) {
    Eigen::Vector3d n = target.insertion_normal;
    if (n.norm() < 1e-9)
      n = direction;
    n.normalize();
    const Eigen::Vector3d e1 = viewUpFor(n, up, screen_right);
    const Eigen::Vector3d e2 = n.cross(e1);
    std::vector<Eigen::Vector3d> circle;
    constexpr int kSegments = 180;
    for (int k = 0; k < kSegments; ++k) {
      const double a = 2.0 * M_PI * k / kSegments;
      circle.push_back(centre + radius * (std::cos(a) * e1 + std::sin(a) * e2));
    }
    overlay->AddActor(tubeActor(circle, line_radius * 1.2, options.circle_colour, true, true));
  }
  const double arm = half_extent * 0.06;
  const Rgb cross_colour = has_plan ? white : Rgb{1.0, 0.6, 0.1};
  overlay->AddActor(tubeActor({centre - arm * screen_right, centre + arm * screen_right},
                              line_radius, cross_colour, false, true));
  overlay->AddActor(
      tubeActor({centre - arm * up, centre + arm * up}, line_radius, cross_colour, false, true));

  vtkCamera* camera = scene->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
  const Eigen::Vector3d eye = centre - 4.0 * half_extent * direction;
  camera->SetPosition(eye.x(), eye.y(), eye.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  camera->SetParallelScale(parallel_scale);
  camera->SetClippingRange(0.5 * half_extent, 8.0 * half_extent);

  // 2D annotations.
  const int big = fontPx(height, 0.036);
  const int small = fontPx(height, 0.021);
  std::string caption = target.name;
  if (has_plan)
    caption += "    R = " + formatMm(radius) + " mm";
  else
    caption += "    no plan found" + (target.status.empty() ? "" : " (" + target.status + ")");
  overlay->AddActor2D(textActor(caption, 0.03, 0.97, big, white, Anchor::TopLeft, true));
  overlay->AddActor2D(
      textActor(has_plan ? "Bullseye: airway wall seen from the lumen along the insertion direction"
                         : "Airway wall nearest the target, seen from the lumen toward the target",
                0.03, 0.97 - 1.5 * big / static_cast<double>(height), small, light));
  if (has_plan) {
    overlay->AddActor2D(
        textActor("circle: radius R around p1 (+) in the tangent plane\n"
                  "colour: distance to the funnel boundary, darker = more robust;"
                  " grey: outside U",
                  0.03, 0.015, small, light, Anchor::BottomLeft));
    auto lut = bullseyeLookupTable(options.colours, max_distance);
    overlay->AddActor2D(bullseyeScalarBar(lut, height, white));
    overlay->AddActor2D(
        textActor("distance to\nfunnel edge", 0.86, 0.8, small, white, Anchor::BottomLeft));
  }
  // Patient directions of the image edges.
  const int letters = fontPx(height, 0.028);
  overlay->AddActor2D(
      textActor(directionLetters(up), 0.5, 0.985, letters, light, Anchor::TopCentre, true));
  overlay->AddActor2D(
      textActor(directionLetters(-up), 0.5, 0.13, letters, light, Anchor::BottomCentre, true));
  overlay->AddActor2D(textActor(directionLetters(-screen_right), 0.01, 0.5, letters, light,
                                Anchor::BottomLeft, true));
  overlay->AddActor2D(textActor(directionLetters(screen_right), 0.845, 0.5, letters, light,
                                Anchor::BottomRight, true));

  // Scale bar, bottom left, above the legend line.
  const double px_per_mm = height / (2.0 * parallel_scale);
  const double bar_mm = niceLength(0.3 * 2.0 * half_width);
  const double x0 = 0.04 * width;
  const double y0 = 0.085 * height;
  const double thickness = std::max(2.0, 0.008 * height);
  overlay->AddActor2D(rectangle2D(x0, y0, x0 + bar_mm * px_per_mm, y0 + thickness, white));
  overlay->AddActor2D(textActor(
      formatMm(bar_mm, bar_mm < 1.0 ? 1 : 0) + " mm", (x0 + 0.5 * bar_mm * px_per_mm) / width,
      (y0 + thickness + 4.0) / height, small, white, Anchor::BottomCentre));

  auto window = makeRenderWindow(context);
  window->SetNumberOfLayers(2);
  window->AddRenderer(scene);
  window->AddRenderer(overlay);
  return renderToImage(*window);
}

}  // namespace bullseye::render
