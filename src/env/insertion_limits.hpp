#pragma once

#include <algorithm>

namespace bullseye {

// How steeply the needle may enter the airway wall, in degrees from the wall's normal:
// one value, set from the plan options (planner.max_insertion_angle_deg and
// planner.aiming_max_angle_deg), that planning, scoring and checking all read.
struct InsertionLimits {
  // Any heading entering the wall, the certified one or one a heading error perturbs
  // (paper IV-C: 90 degrees, any heading into the wall).
  double max_insertion_angle_deg = 90.0;
  // The aiming device sets headings within this cone about the normal: the certified
  // heading must lie in it (docs/funnel.md section 8).
  double aiming_max_angle_deg = 90.0;

  // The cone the certified (nominal) heading must lie in.
  double nominalDeg() const { return std::min(max_insertion_angle_deg, aiming_max_angle_deg); }
  // Both at the nominal cone: for a needle that enters with the certified heading itself.
  InsertionLimits nominalOnly() const { return {nominalDeg(), nominalDeg()}; }
  // For headings a heading error perturbs: each within max_insertion_angle_deg, about
  // a certified heading in the nominal cone.
  InsertionLimits perturbed() const { return {max_insertion_angle_deg, nominalDeg()}; }
};

}  // namespace bullseye
