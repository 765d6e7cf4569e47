#pragma once

#include <array>
#include <string>

#include "image.hpp"
#include "offscreen_context.hpp"
#include "palette.hpp"
#include "scene.hpp"

namespace bullseye::render {

// The four planning views. Each renders at the context's size, draws into a fresh
// VTK window on it, and is deterministic: the camera comes from the data only, no
// multisampling, so two renders of one scene give identical pixels. Every view of a
// target without a plan shows the anatomy around the target and "no plan found".
// Throws RenderError when the GL context cannot render.

// Sequential bullseye colour map: distance to the funnel boundary 0 (pale yellow,
// the edge of U) to `max` (dark blue, most robust).
struct BullseyeColourMap {
  std::array<double, 3> low = palette::kRobustnessLow;    // at 0 mm
  std::array<double, 3> mid = palette::kRobustnessMid;    // at half the range
  std::array<double, 3> high = palette::kRobustnessHigh;  // at the largest distance
  std::array<double, 3> colour(double distance_mm, double max_mm) const;
};

// 1. The airway wall around p_1 seen along the insertion direction from the lumen,
// as the bronchoscope sees it (parallel projection, up = superior projected).
struct BullseyeViewOptions {
  BullseyeColourMap colours;
  double extent_factor = 3.5;  // half the shown width = max(factor * R, min_half_extent)
  double min_half_extent_mm = 10.0;
  std::array<double, 3> wall_colour = palette::kWall;
  std::array<double, 3> circle_colour = palette::kRadiusCircle;
  std::array<double, 3> ring_colour = palette::kHeadingRing;  // R(alpha), heading errors
  std::array<double, 3> background = palette::kDarkBackground;
};
RgbImage renderBullseye(const OffscreenContext& context, const AnatomyScene& anatomy,
                        const TargetScene& target, const BullseyeViewOptions& options = {});
// 1b. The start region of many plans, framed as the bullseye: U* over the wall, each
// part in the colour of the plan that certifies it (palette::regionPlan), the circle
// of R* about its centre c and, thin, R's about p_1. Without a start region (no plan,
// the sampling evaluator) the wall alone and a caption saying so.
RgbImage renderStartRegion(const OffscreenContext& context, const AnatomyScene& anatomy,
                           const TargetScene& target, const BullseyeViewOptions& options = {});

// 2. 3D overview (paper Fig. 6): translucent lung, airways, vessels, target, plan,
// funnel and U; perspective camera framing plan and target; R/A/S marker.
struct OverviewViewOptions {
  BullseyeColourMap colours;
  double lung_opacity = 0.12;
  double funnel_opacity = 0.35;
  double context_factor = 1.6;           // framed radius = factor * radius of plan + target
  double tilt_toward_target_deg = 35.0;  // view direction off the plan's normal plane
  double min_frame_radius_mm = 25.0;
  double no_plan_frame_radius_mm = 60.0;  // around the target when there is no plan
  double plan_tube_radius_mm = 0.6;
  double target_radius_mm = 2.5;
  std::array<double, 3> background = palette::kLightBackground;
};
RgbImage renderOverview(const OffscreenContext& context, const AnatomyScene& anatomy,
                        const TargetScene& target, const OverviewViewOptions& options = {});

// 3. Axial, coronal and sagittal slices through the target, side by side, resampled
// in RAS. Radiological convention: patient right on the image left (axial, coronal),
// anterior on the left (sagittal); each panel edge carries its direction letter.
struct SliceViewOptions {
  double window_hu = 1500.0;
  double level_hu = -600.0;
  double min_field_of_view_mm = 100.0;  // side of each square panel, mm
  double plan_margin_factor = 1.4;      // field of view >= factor * plan extent
};
RgbImage renderSlices(const OffscreenContext& context, const AnatomyScene& anatomy,
                      const TargetScene& target, const SliceViewOptions& options = {});

// 5. Virtual bronchoscopy (issue 34): from inside the airway, a panel at each fork of
// the scope's route (the latest max_panels - 1 of them) and one at the exit point,
// in route order left to right, top to bottom. Each looks along the route with a
// perspective camera, the wall in the airway colour with U in bullseye colours, the way
// on as a thin green line; the exit panel looks at p_1 and shows the needle's heading
// as an arrow ending there. Without a route (or a plan) one panel says so.
struct BronchoscopyViewOptions {
  BullseyeColourMap colours;
  int max_panels = 9;
  double view_angle_deg = 80.0;
  double behind_fork_mm = 6.0;         // the camera stands this far back along the route ...
  double ahead_mm = 6.0;               // ... looking at the centreline this far past the fork
  double behind_exit_mm = 12.0;        // at the exit: back from its node, looking at p_1
  double route_tube_radius_mm = 0.12;  // the way on, from route_gap_mm past the fork
  double route_gap_mm = 1.5;
  double arrow_length_mm = 4.0;  // the needle's heading at the exit
  double arrow_radius_mm = 0.25;
  std::array<double, 3> background = palette::kDarkBackground;
};
RgbImage renderBronchoscopy(const OffscreenContext& context, const AnatomyScene& anatomy,
                            const TargetScene& target, const BronchoscopyViewOptions& options = {});

// 4. Best R over time (seconds, mm), one line per history series.
struct ChartViewOptions {
  std::string title = "Convergence: best robustness radius R";
  bool show_result = true;  // append the target's final R (or "no plan found") to the title
  std::string x_title = "time (s)";
};
RgbImage renderConvergence(const OffscreenContext& context, const TargetScene& target,
                           const ChartViewOptions& options = {});

}  // namespace bullseye::render
