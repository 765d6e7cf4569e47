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

// The tilt toward the plan, radians, of the arc of radius r_min that joins a plan
// section tangentially from `offset` mm away in a direction where the section's
// curvature component is `signed_curvature` (positive: the plan bends toward the
// point). cos(tilt) = (2 (r_min - offset) + kappa offset^2) / (2 r_min (1 - kappa offset)):
// 1 - offset / r_min when straight; internal tangency (the inside of the bend) for
// kappa > 0, defined up to offset = 2 (1/kappa - r_min), NaN beyond; external
// tangency for kappa < 0, the most tilt of any direction. pi/2 once the cosine
// reaches 0.
double landingTilt(double offset, double signed_curvature, double min_radius);

// Closed form for a straight plan and beta = 0 at the target: the funnel radius at
// distance s back from the target, r_min - sqrt(r_min^2 - s^2) for s <= r_min.
double straightFunnelRadius(double s, double min_radius);

}  // namespace bullseye
