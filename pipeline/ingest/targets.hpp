#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "env/clearance_field.hpp"
#include "env/voxel_grid.hpp"

namespace bullseye::pipeline {

// A biopsy target, resolved from the case file.
struct Target {
  std::string name;
  Eigen::Vector3d ras = Eigen::Vector3d::Zero();
  double clearance_mm = 0.0;  // distance to the nearest obstacle voxel centre
  std::string source;         // "ras", "label <file>", "random seed N"
  std::size_t voxels = 0;     // FromLabel: the component's size
  // Why the target cannot be planned (closer to an obstacle than the needle's radius
  // plus the safety margin); empty when it can. Such a target is reported, not planned,
  // so that one target near a vessel does not cost the case its other plans.
  std::string unplannable_reason;
};

// The 26-connected components of a label map's non-zero voxels, in the order of
// their first voxel (linear index), with their RAS centroid and size.
struct LabelComponent {
  Eigen::Vector3d centroid_ras = Eigen::Vector3d::Zero();
  std::size_t voxels = 0;
};
std::vector<LabelComponent> connectedComponents26(const LabelVolume& label);

// Points sampled uniformly inside `lung` and outside the airway lumen (`airways`,
// optional) whose clearance is at least min_clearance_mm; deterministic per seed
// (std::mt19937_64). Throws InputError naming `what` when too few can be found.
std::vector<Eigen::Vector3d> sampleFreePoints(const LabelVolume& lung, const LabelVolume* airways,
                                              const ClearanceField& clearance, int count,
                                              std::uint64_t seed, double min_clearance_mm,
                                              const std::string& what);

// Checks a target against the image, the airways, the lung and the obstacles; fills
// its clearance. Throws InputError naming the target when it lies outside `image`,
// inside the airway lumen (`airways`, optional: a needle leaving the airway wall
// cannot end in a bronchus, so no plan can reach it), outside the lung or inside an
// obstacle's voxels (`obstacles`, optional, any grid, decides that exactly):
// coordinates there are a mistake of the input. A target merely closer than
// min_clearance_mm to an obstacle is a fact of the anatomy: its unplannable_reason
// says so and it is kept.
void checkTarget(Target& target, const GridGeometry& image, const LabelVolume& lung,
                 const LabelVolume* airways, const LabelVolume* obstacles,
                 const ClearanceField& clearance, double min_clearance_mm);

}  // namespace bullseye::pipeline
