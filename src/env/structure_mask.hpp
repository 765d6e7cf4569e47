#pragma once

#include <cstdint>

#include "env/voxel_grid.hpp"

namespace bullseye {

// What each voxel of the planning domain is, one bit per structure. The obstacles
// are some of the bits (obstacleBits); the others (the airway lumen, fissures that are
// not obstacles) are kept to report what a path passes near and through (issue 16).
namespace structure {
constexpr std::uint8_t kVessel = 1;         // vessel obstacles (thinner ones removed if asked)
constexpr std::uint8_t kOutsideLung = 2;    // the pleura and beyond: outside the lung mask
constexpr std::uint8_t kFissure = 4;        // segmented fissures, obstacles or not
constexpr std::uint8_t kExtraObstacle = 8;  // the case's extra obstacles
constexpr std::uint8_t kAirway = 16;        // the airway lumen (never an obstacle)
// Lung on the domain's outermost layer: where the lung reaches the image's edge, what
// lies beyond was not imaged. Not an obstacle bit (the planner's clearance already
// treats the outside of its domain as an obstacle); the pleura's distance counts it.
constexpr std::uint8_t kImageEdge = 32;
// The pleura as the path's risks measure it: outside the lung, or not imaged.
constexpr std::uint8_t kPleura = kOutsideLung | kImageEdge;
}  // namespace structure

// The bits that are obstacles for a case.
constexpr std::uint8_t obstacleBits(bool fissures_are_obstacles) {
  return static_cast<std::uint8_t>(structure::kVessel | structure::kOutsideLung |
                                   structure::kExtraObstacle |
                                   (fissures_are_obstacles ? structure::kFissure : 0));
}

// 1 where a voxel has any of `bits`, 0 elsewhere, on the same grid.
LabelVolume structureMask(const LabelVolume& structures, std::uint8_t bits);

}  // namespace bullseye
