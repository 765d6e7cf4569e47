#pragma once

namespace bullseye {

constexpr double kPi = 3.14159265358979323846;

// Radians inside; degrees only where a person reads or writes.
constexpr double degreesToRadians(double degrees) {
  return degrees * kPi / 180.0;
}
constexpr double radiansToDegrees(double radians) {
  return radians * 180.0 / kPi;
}

}  // namespace bullseye
