#pragma once

namespace bullseye {

// Hardware limits of the steerable needle. Defaults are the paper's (section V).
struct NeedleParameters {
  double min_radius_mm = 100.0;  // r_min: tightest reachable radius of curvature
  double max_length_mm = 150.0;  // l_needle: maximum insertion length
  double diameter_mm = 1.0;      // d_needle

  double radius_mm() const { return 0.5 * diameter_mm; }
};

// Throws std::invalid_argument naming the field when a value is not usable.
void validateNeedleParameters(const NeedleParameters& needle);

}  // namespace bullseye
