#include "geometry/needle_parameters.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bullseye {

namespace {
void requirePositive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("needle.") + field +
                                " must be a positive number, got " + std::to_string(value));
  }
}
}  // namespace

void validateNeedleParameters(const NeedleParameters& needle) {
  requirePositive(needle.min_radius_mm, "r_min_mm");
  requirePositive(needle.max_length_mm, "max_length_mm");
  requirePositive(needle.diameter_mm, "diameter_mm");
}

}  // namespace bullseye
