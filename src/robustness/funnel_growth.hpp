#pragma once

namespace bullseye {

// The funnel's cross-section state at one point of a plan (paper IV-A): d is the
// radius of the funnel disc, beta the angle by which the funnel boundary's forward
// tangent converges onto the plan (0 at the target and after every shrink).
struct FunnelState {
  double radius = 0.0;  // d, mm
  double beta = 0.0;    // radians, >= 0
};

// Grows the funnel backward by arc length `step` along a plan section of curvature
// `curvature` (1/r_i, 0 for straight), for a needle of minimum radius `min_radius`.
//
// The slowest-growing direction is in the section's plane on the inside of the bend,
// where the correcting arc bends the same way as the nominal one. There the funnel
// boundary is an arc of radius r_min through the boundary point f_{i+1} (at distance
// d from the plan, tangent converging by beta); the new radius is where that circle
// meets the plan's normal line at the new cross-section, and the new beta is the
// angle between the two tangents there. docs/funnel.md derives it.
//
// When the boundary circle no longer meets the cross-section (the funnel would open
// beyond a quarter turn of the r_min circle) the state is kept unchanged, which is
// conservative: the disc stops growing.
FunnelState growFunnelBackward(const FunnelState& downstream, double curvature, double step,
                               double min_radius);

// Closed form for a straight plan and beta = 0 at the target: the funnel radius at
// distance s back from the target, r_min - sqrt(r_min^2 - s^2) for s <= r_min.
double straightFunnelRadius(double s, double min_radius);

}  // namespace bullseye
