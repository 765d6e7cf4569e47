#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

// The colours of every view, the report's 3D view and the exported meshes: one
// palette, so that a vessel, a plan or a robust part of U reads the same everywhere.
// RGB in [0, 1].
namespace bullseye::palette {

using Colour = std::array<double, 3>;

// The anatomy and the plan.
inline constexpr Colour kLung = {0.55, 0.58, 0.62};
inline constexpr Colour kAirway = {0.95, 0.80, 0.20};
inline constexpr Colour kVessels = {0.55, 0.04, 0.07};
inline constexpr Colour kTarget = {1.0, 0.42, 0.72};
inline constexpr Colour kPlan = {0.1, 0.75, 0.2};
inline constexpr Colour kFunnel = {0.15, 0.35, 0.9};
inline constexpr Colour kWall = {0.72, 0.72, 0.72};  // airway wall outside U

// U by each point's distance to the funnel boundary, from the boundary (pale) to the
// most robust part (deep): the bullseye map.
inline constexpr Colour kRobustnessLow = {1.0, 1.0, 0.85};
inline constexpr Colour kRobustnessMid = {0.25, 0.71, 0.77};
inline constexpr Colour kRobustnessHigh = {0.03, 0.11, 0.35};

// What the bullseye view draws over U.
inline constexpr Colour kRadiusCircle = {0.85, 0.1, 0.45};
inline constexpr Colour kHeadingRing = {0.95, 0.75, 0.2};  // R(alpha)
inline constexpr Colour kNoPlanMark = {1.0, 0.6, 0.1};

// Backgrounds and text.
inline constexpr Colour kDarkBackground = {0.06, 0.06, 0.08};
inline constexpr Colour kLightBackground = {1.0, 1.0, 1.0};
inline constexpr Colour kTextOnDark = {1.0, 1.0, 1.0};
inline constexpr Colour kQuietTextOnDark = {0.85, 0.85, 0.85};
inline constexpr Colour kSecondaryTextOnDark = {0.8, 0.8, 0.8};
inline constexpr Colour kHighlightTextOnDark = {1.0, 0.85, 0.2};
inline constexpr Colour kTextOnLight = {0.1, 0.1, 0.1};
inline constexpr Colour kQuietTextOnLight = {0.3, 0.3, 0.3};

// The R/A/S axes of the orientation marker.
inline constexpr Colour kAxisRight = {0.85, 0.15, 0.15};
inline constexpr Colour kAxisAnterior = {0.15, 0.65, 0.2};
inline constexpr Colour kAxisSuperior = {0.2, 0.3, 0.9};

// Exported markups: the points (target, p_1) and the plan's curve.
inline constexpr Colour kMarkupPoints = {1.0, 0.5, 0.0};
inline constexpr Colour kMarkupPlan = {0.1, 0.4, 1.0};

// U*'s pieces by the plan that certifies them (start region, issue 33), in turn
// (colour-blind-safe, Okabe-Ito; none of them the circles' colours).
inline constexpr std::array<Colour, 7> kRegionPlans = {{{0.0, 0.45, 0.70},
                                                        {0.90, 0.62, 0.0},
                                                        {0.0, 0.62, 0.45},
                                                        {0.80, 0.47, 0.65},
                                                        {0.34, 0.71, 0.91},
                                                        {0.84, 0.37, 0.0},
                                                        {0.94, 0.89, 0.26}}};
inline Colour regionPlan(int plan) {
  return kRegionPlans[static_cast<std::size_t>(plan < 0 ? 0 : plan) % kRegionPlans.size()];
}

// The map at t in [0, 1]: low at 0, mid at 1/2, high at 1, linear between.
inline Colour ramp(double t, const Colour& low, const Colour& mid, const Colour& high) {
  t = std::clamp(t, 0.0, 1.0);
  Colour out{};
  for (std::size_t c = 0; c < 3; ++c)
    out[c] = t < 0.5 ? low[c] + (mid[c] - low[c]) * (t / 0.5)
                     : mid[c] + (high[c] - mid[c]) * ((t - 0.5) / 0.5);
  return out;
}

// The bullseye map for a distance to the funnel boundary out of the largest in U
// (the deep end where the largest is 0).
inline Colour robustness(double distance_mm, double max_mm) {
  return ramp(max_mm > 0.0 ? distance_mm / max_mm : 1.0, kRobustnessLow, kRobustnessMid,
              kRobustnessHigh);
}

}  // namespace bullseye::palette
