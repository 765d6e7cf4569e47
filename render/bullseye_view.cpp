// View 1: the bullseye (paper Fig. 1, bottom), and its start-region variant (issue 33).

#include <algorithm>
#include <cmath>
#include <vector>

#include <vtkCamera.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "detail/vtk_offscreen_window.hpp"
#include "detail/vtk_scene_tools.hpp"
#include "geometry/angles.hpp"
#include "palette.hpp"
#include "views.hpp"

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

const Rgb kWhite = palette::kTextOnDark;
const Rgb kLightGrey = palette::kQuietTextOnDark;

// Where the view looks and how much it shows. The shorter image side shows
// +-half_extent.
struct BullseyeFrame {
  Eigen::Vector3d centre;
  Eigen::Vector3d direction;  // unit, from the lumen into the wall
  Eigen::Vector3d up;
  Eigen::Vector3d screen_right;
  double radius = 0.0;  // R; 0 without a plan
  double half_extent = 0.0;
  double parallel_scale = 0.0;  // half the image height, mm
  double half_width = 0.0;      // half the image width, mm
};

// p_1 along the insertion direction; without a plan, the airway wall closest to the
// target, looking toward the target.
BullseyeFrame frameView(const AnatomyScene& anatomy, const TargetScene& target,
                        const BullseyeViewOptions& options, int width, int height) {
  const bool has_plan = target.hasPlan();
  BullseyeFrame frame;
  frame.centre = target.insertion_point;
  frame.direction = target.insertion_direction;
  if (!has_plan) {
    frame.centre =
        anatomy.airway_wall ? closestVertex(*anatomy.airway_wall, target.target) : target.target;
    frame.direction = target.target - frame.centre;
  }
  if (frame.direction.norm() < 1e-9)
    frame.direction = Eigen::Vector3d::UnitY();
  frame.direction.normalize();
  frame.radius = has_plan ? target.robustness_radius_mm : 0.0;
  frame.half_extent = std::max(options.extent_factor * frame.radius, options.min_half_extent_mm);
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  frame.parallel_scale = aspect >= 1.0 ? frame.half_extent : frame.half_extent / aspect;
  frame.half_width = frame.parallel_scale * aspect;
  frame.up = viewUpFor(frame.direction, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
  frame.screen_right = frame.direction.cross(frame.up).normalized();
  return frame;
}

// Layer 0, lit by a headlight only so that the shading follows the camera.
vtkSmartPointer<vtkRenderer> makeSceneRenderer(const std::array<double, 3>& background) {
  auto scene = vtkSmartPointer<vtkRenderer>::New();
  scene->SetLayer(0);
  scene->SetBackground(background[0], background[1], background[2]);
  scene->AutomaticLightCreationOff();
  vtkNew<vtkLight> light_source;
  light_source->SetLightTypeToHeadlight();
  scene->AddLight(light_source);
  return scene;
}

// The wall near p_1: within the view laterally and within +-2 half extents in depth.
std::vector<int> wallTrianglesInView(const TriangleMesh& mesh, const BullseyeFrame& frame) {
  const double lateral_limit = std::hypot(frame.half_width, frame.parallel_scale) * 1.1;
  std::vector<int> kept;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d offset = mesh.centroid(t) - frame.centre;
    const double depth = offset.dot(frame.direction);
    const double lateral = (offset - depth * frame.direction).norm();
    if (lateral <= lateral_limit && depth >= -2.0 * frame.half_extent &&
        depth <= 2.0 * frame.half_extent)
      kept.push_back(static_cast<int>(t));
  }
  return kept;
}

// The wall in view, each triangle in its colour of `all` (one per mesh triangle); its
// lumen-side triangles only.
vtkSmartPointer<vtkActor> lumenSideWallActor(const TriangleMesh& mesh, const std::vector<Rgb>& all,
                                             const BullseyeViewOptions& options,
                                             const BullseyeFrame& frame) {
  const std::vector<int> kept = wallTrianglesInView(mesh, frame);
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
  return wall;
}

// U's valid pieces over their lumen-side triangles, culled as the wall is.
vtkSmartPointer<vtkActor> lumenSidePiecesActor(const TargetScene& target,
                                               const BullseyeViewOptions& options,
                                               double max_distance, vtkCamera& camera) {
  auto pieces = validPiecesActor(target, options.colours, max_distance, 0.7, 0.3, camera);
  if (pieces)
    pieces->GetProperty()->FrontfaceCullingOn();
  return pieces;
}

// Layer 1, drawn on top of the wall through the scene's camera.
vtkSmartPointer<vtkRenderer> makeOverlayRenderer(vtkRenderer& scene) {
  auto overlay = vtkSmartPointer<vtkRenderer>::New();
  overlay->SetLayer(1);
  overlay->SetActiveCamera(scene.GetActiveCamera());
  return overlay;
}

// A circle of `radius` around `centre` in the plane normal to `normal`.
vtkSmartPointer<vtkActor> circleActor(const Eigen::Vector3d& centre, Eigen::Vector3d normal,
                                      const BullseyeFrame& frame, double radius, double line_radius,
                                      const Rgb& colour) {
  if (normal.norm() < 1e-9)
    normal = frame.direction;
  normal.normalize();
  const Eigen::Vector3d e1 = viewUpFor(normal, frame.up, frame.screen_right);
  const Eigen::Vector3d e2 = normal.cross(e1);
  std::vector<Eigen::Vector3d> circle;
  constexpr int kSegments = 180;
  for (int k = 0; k < kSegments; ++k) {
    const double a = 2.0 * kPi * k / kSegments;
    circle.push_back(centre + radius * (std::cos(a) * e1 + std::sin(a) * e2));
  }
  return tubeActor(circle, line_radius, colour, true, true);
}

// A circle of `radius` around p_1 in the tangent plane.
vtkSmartPointer<vtkActor> robustnessCircleActor(const TargetScene& target,
                                                const BullseyeFrame& frame, double radius,
                                                double line_radius, const Rgb& colour) {
  return circleActor(frame.centre, target.insertion_normal, frame, radius, line_radius, colour);
}

// The cross at the view centre: white at p_1, orange where there is no plan.
void addCentreCross(vtkRenderer& overlay, const BullseyeFrame& frame, bool has_plan,
                    double line_radius, const Eigen::Vector3d* at = nullptr) {
  const Eigen::Vector3d& centre = at != nullptr ? *at : frame.centre;
  const Eigen::Vector3d& up = frame.up;
  const Eigen::Vector3d& screen_right = frame.screen_right;
  const double arm = frame.half_extent * 0.06;
  const Rgb cross_colour = has_plan ? kWhite : palette::kNoPlanMark;
  overlay.AddActor(tubeActor({centre - arm * screen_right, centre + arm * screen_right},
                             line_radius, cross_colour, false, true));
  overlay.AddActor(
      tubeActor({centre - arm * up, centre + arm * up}, line_radius, cross_colour, false, true));
}

// How far in front of p_1 (along the view direction, mm) the scene is cut: just in front
// of the shallowest wall the view is about (U's triangles and pieces, or U*'s), so that
// no wall between the camera and U hides it (the near side of a narrow bronchus, a fold,
// another branch); within the depth slab of wallTrianglesInView.
double cutDepth(const BullseyeFrame& frame, const std::vector<Eigen::Vector3d>& shown) {
  if (frame.radius <= 0.0)  // no plan, no U: the whole depth slab
    return -2.0 * frame.half_extent;
  double shallowest = 0.0;
  for (const Eigen::Vector3d& point : shown)
    shallowest = std::min(shallowest, (point - frame.centre).dot(frame.direction));
  const double margin = 0.05 * frame.half_extent;
  return std::max(shallowest - margin, -2.0 * frame.half_extent);
}

// The corners of the wall a view is about (besides its centre): U's triangles and pieces, and with
// `with_union` U*'s too.
std::vector<Eigen::Vector3d> shownWall(const AnatomyScene& anatomy, const TargetScene& target,
                                       bool with_union) {
  std::vector<Eigen::Vector3d> corners;
  const auto add_triangles = [&](const std::vector<int>& triangles) {
    if (!anatomy.airway_wall)
      return;
    const TriangleMesh& wall = *anatomy.airway_wall;
    for (int t : triangles) {
      if (t < 0 || static_cast<std::size_t>(t) >= wall.triangles.size())
        continue;
      for (int corner = 0; corner < 3; ++corner)
        corners.push_back(wall.corner(static_cast<std::size_t>(t), corner));
    }
  };
  add_triangles(target.valid_triangles);
  for (const TargetScene::ValidPiece& piece : target.valid_pieces)
    corners.insert(corners.end(), piece.corners.begin(), piece.corners.end());
  if (with_union && target.start_region) {
    add_triangles(target.start_region->triangles);
    for (const TargetScene::StartRegion::Piece& piece : target.start_region->pieces)
      corners.insert(corners.end(), piece.corners.begin(), piece.corners.end());
  }
  return corners;
}

// Parallel projection from the lumen side, the near plane `cut_depth` in front of p_1
// (negative: toward the camera), the far one at the wall's depth slab.
void placeCamera(vtkCamera& camera, const BullseyeFrame& frame, double cut_depth) {
  const Eigen::Vector3d& centre = frame.centre;
  camera.ParallelProjectionOn();
  camera.SetFocalPoint(centre.x(), centre.y(), centre.z());
  const double eye_distance = 4.0 * frame.half_extent;
  const Eigen::Vector3d eye = centre - eye_distance * frame.direction;
  camera.SetPosition(eye.x(), eye.y(), eye.z());
  camera.SetViewUp(frame.up.x(), frame.up.y(), frame.up.z());
  camera.SetParallelScale(frame.parallel_scale);
  camera.SetClippingRange(eye_distance + cut_depth, 8.0 * frame.half_extent);
}

// Title and subtitle; with a plan, the legend line and the colour bar.
void addCaptions(vtkRenderer& overlay, const TargetScene& target,
                 const BullseyeViewOptions& options, double radius, double max_distance,
                 int height) {
  const bool has_plan = target.hasPlan();
  const int big = fontPx(height, 0.036);
  const int small = fontPx(height, 0.021);
  std::string caption = target.name;
  if (has_plan)
    caption += "    R = " + formatMm(radius) + " mm";
  else
    caption += "    no plan found" + (target.status.empty() ? "" : " (" + target.status + ")");
  overlay.AddActor2D(textActor(caption, 0.03, 0.97, big, kWhite, Anchor::TopLeft, true));
  overlay.AddActor2D(
      textActor(has_plan ? "Bullseye: airway wall seen from the lumen along the insertion direction"
                         : "Airway wall nearest the target, seen from the lumen toward the target",
                0.03, 0.97 - 1.5 * big / static_cast<double>(height), small, kLightGrey));
  if (has_plan) {
    std::string legend = "circle: radius R around p1 (+) in the tangent plane\n";
    if (!target.heading_rings.empty()) {
      legend += "thin rings, for heading errors:";
      for (const TargetScene::HeadingRing& ring : target.heading_rings) {
        const double degrees = ring.heading_error_deg;
        legend += std::string(&ring == &target.heading_rings.front() ? " " : ", ") + "R(" +
                  formatMm(degrees, degrees == std::round(degrees) ? 0 : 1) +
                  " deg) = " + formatMm(ring.radius_mm) + " mm";
      }
      legend += "\n";
    }
    legend += "colour: distance to the funnel boundary, darker = more robust; grey: outside U";
    overlay.AddActor2D(textActor(legend, 0.03, 0.015, small, kLightGrey, Anchor::BottomLeft));
    auto lut = bullseyeLookupTable(options.colours, max_distance);
    overlay.AddActor2D(bullseyeScalarBar(lut, height, kWhite));
    overlay.AddActor2D(
        textActor("distance to\nfunnel edge", 0.86, 0.8, small, kWhite, Anchor::BottomLeft));
  }
}

// Patient directions of the image edges; the top one below the captions, which can run
// past the middle (the start region's title).
void addDirectionLetters(vtkRenderer& overlay, const BullseyeFrame& frame, int height) {
  const Eigen::Vector3d& up = frame.up;
  const Eigen::Vector3d& screen_right = frame.screen_right;
  const int letters = fontPx(height, 0.028);
  overlay.AddActor2D(
      textActor(directionLetters(up), 0.5, 0.88, letters, kLightGrey, Anchor::TopCentre, true));
  overlay.AddActor2D(
      textActor(directionLetters(-up), 0.5, 0.13, letters, kLightGrey, Anchor::BottomCentre, true));
  overlay.AddActor2D(textActor(directionLetters(-screen_right), 0.01, 0.5, letters, kLightGrey,
                               Anchor::BottomLeft, true));
  overlay.AddActor2D(textActor(directionLetters(screen_right), 0.845, 0.5, letters, kLightGrey,
                               Anchor::BottomRight, true));
}

// Bottom left, above the legend line.
void addScaleBar(vtkRenderer& overlay, const BullseyeFrame& frame, int width, int height) {
  const int small = fontPx(height, 0.021);
  const double px_per_mm = height / (2.0 * frame.parallel_scale);
  const double bar_mm = niceLength(0.3 * 2.0 * frame.half_width);
  const double x0 = 0.04 * width;
  const double y0 = 0.085 * height;
  const double thickness = std::max(2.0, 0.008 * height);
  overlay.AddActor2D(rectangle2D(x0, y0, x0 + bar_mm * px_per_mm, y0 + thickness, kWhite));
  overlay.AddActor2D(textActor(
      formatMm(bar_mm, bar_mm < 1.0 ? 1 : 0) + " mm", (x0 + 0.5 * bar_mm * px_per_mm) / width,
      (y0 + thickness + 4.0) / height, small, kWhite, Anchor::BottomCentre));
}

// U* over the lumen-side wall: each of its triangles and pieces in its plan's colour.
void addStartRegionWall(vtkRenderer& scene, const TriangleMesh& mesh,
                        const TargetScene::StartRegion& region, const BullseyeViewOptions& options,
                        const BullseyeFrame& frame) {
  std::vector<Rgb> all(mesh.triangles.size(), options.wall_colour);
  for (std::size_t k = 0; k < region.triangles.size(); ++k) {
    const auto t = static_cast<std::size_t>(region.triangles[k]);
    if (t < all.size())
      all[t] = palette::regionPlan(region.triangle_plans[k]);
  }
  scene.AddActor(lumenSideWallActor(mesh, all, options, frame));
  std::vector<std::array<Eigen::Vector3d, 3>> pieces;
  std::vector<Rgb> piece_colours;
  for (const TargetScene::StartRegion::Piece& piece : region.pieces) {
    pieces.push_back(piece.corners);
    piece_colours.push_back(palette::regionPlan(piece.plan));
  }
  if (auto actor =
          liftedTrianglesActor(pieces, piece_colours, 0.7, 0.3, *scene.GetActiveCamera())) {
    actor->GetProperty()->FrontfaceCullingOn();
    scene.AddActor(actor);
  }
}

void addStartRegionCaptions(vtkRenderer& overlay, const TargetScene& target, int height) {
  const int big = fontPx(height, 0.036);
  const int small = fontPx(height, 0.021);
  const auto& region = target.start_region;
  std::string caption = target.name;
  if (region)
    caption += "    R* = " + formatMm(region->radius_mm) +
               " mm    (R = " + formatMm(target.robustness_radius_mm) + " mm)";
  else
    caption += target.hasPlan() ? "    no start region of many plans" : "    no plan found";
  overlay.AddActor2D(textActor(caption, 0.03, 0.97, big, kWhite, Anchor::TopLeft, true));
  overlay.AddActor2D(textActor(
      "Start region of many plans: airway wall seen from the lumen along the insertion direction",
      0.03, 0.97 - 1.5 * big / static_cast<double>(height), small, kLightGrey));
  if (!region)
    return;
  const std::string legend =
      "thick circle: R* around c (+): some plan certifies all wall inside\n"
      "white circle: R of the best plan around its p1\n"
      "colour: the plan that certifies the wall (" +
      std::to_string(region->plans) + " plans); grey: outside U*";
  overlay.AddActor2D(textActor(legend, 0.03, 0.015, small, kLightGrey, Anchor::BottomLeft));
}

// The scene with the overlay drawn on top of it.
RgbImage renderLayers(const OffscreenContext& context, vtkRenderer& scene, vtkRenderer& overlay) {
  auto window = makeRenderWindow(context);
  window->SetNumberOfLayers(2);
  window->AddRenderer(&scene);
  window->AddRenderer(&overlay);
  return renderToImage(*window);
}

}  // namespace

RgbImage renderStartRegion(const OffscreenContext& context, const AnatomyScene& anatomy,
                           const TargetScene& target, const BullseyeViewOptions& options) {
  const int width = context.width();
  const int height = context.height();
  const bool has_plan = target.hasPlan();
  const auto& region = target.start_region;
  // Framed as the bullseye, wide enough for the larger of R and R*.
  TargetScene framed = target;
  if (region)
    framed.robustness_radius_mm = std::max(target.robustness_radius_mm, region->radius_mm);
  const BullseyeFrame frame = frameView(anatomy, framed, options, width, height);

  const auto scene = makeSceneRenderer(options.background);
  placeCamera(*scene->GetActiveCamera(), frame, cutDepth(frame, shownWall(anatomy, target, true)));
  if (anatomy.airway_wall && !anatomy.airway_wall->triangles.empty()) {
    TargetScene::StartRegion none;
    addStartRegionWall(*scene, *anatomy.airway_wall, region ? *region : none, options, frame);
  }
  const auto overlay = makeOverlayRenderer(*scene);
  const double line_radius = frame.half_extent * 0.006;
  if (has_plan && target.robustness_radius_mm > 0.0)
    overlay->AddActor(robustnessCircleActor(target, frame, target.robustness_radius_mm,
                                            0.6 * line_radius, palette::kTextOnDark));
  if (has_plan && region && region->radius_mm > 0.0)
    overlay->AddActor(circleActor(region->centre, region->normal, frame, region->radius_mm,
                                  1.4 * line_radius, options.circle_colour));
  addCentreCross(*overlay, frame, has_plan, line_radius,
                 has_plan && region ? &region->centre : nullptr);
  addStartRegionCaptions(*overlay, target, height);
  addDirectionLetters(*overlay, frame, height);
  addScaleBar(*overlay, frame, width, height);

  return renderLayers(context, *scene, *overlay);
}

RgbImage renderBullseye(const OffscreenContext& context, const AnatomyScene& anatomy,
                        const TargetScene& target, const BullseyeViewOptions& options) {
  const int width = context.width();
  const int height = context.height();
  const bool has_plan = target.hasPlan();
  const BullseyeFrame frame = frameView(anatomy, target, options, width, height);

  const auto scene = makeSceneRenderer(options.background);
  const double max_distance = maxBoundaryDistance(target);
  placeCamera(*scene->GetActiveCamera(), frame, cutDepth(frame, shownWall(anatomy, target, false)));
  if (anatomy.airway_wall && !anatomy.airway_wall->triangles.empty()) {
    const TriangleMesh& wall = *anatomy.airway_wall;
    scene->AddActor(lumenSideWallActor(
        wall, wallColours(wall, target, options.colours, max_distance, options.wall_colour),
        options, frame));
    if (auto pieces =
            lumenSidePiecesActor(target, options, max_distance, *scene->GetActiveCamera()))
      scene->AddActor(pieces);
  }

  const auto overlay = makeOverlayRenderer(*scene);
  const double line_radius = frame.half_extent * 0.006;
  if (has_plan && frame.radius > 0.0)
    overlay->AddActor(robustnessCircleActor(target, frame, frame.radius, 1.2 * line_radius,
                                            options.circle_colour));
  if (has_plan) {
    for (const TargetScene::HeadingRing& ring : target.heading_rings)
      if (ring.radius_mm > 0.0)
        overlay->AddActor(robustnessCircleActor(target, frame, ring.radius_mm, 0.7 * line_radius,
                                                options.ring_colour));
  }
  addCentreCross(*overlay, frame, has_plan, line_radius);

  addCaptions(*overlay, target, options, frame.radius, max_distance, height);
  addDirectionLetters(*overlay, frame, height);
  addScaleBar(*overlay, frame, width, height);

  return renderLayers(context, *scene, *overlay);
}

}  // namespace bullseye::render
