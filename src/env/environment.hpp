#pragma once

#include <memory>

#include "env/clearance_field.hpp"
#include "env/insertion_surface.hpp"
#include "geometry/needle_parameters.hpp"

namespace bullseye {

// What a planning problem is, independent of how it is solved: the obstacles (as a
// clearance field), the insertion surface and the needle. Immutable and shared
// between planners and threads.
struct Environment {
  std::shared_ptr<const ClearanceField> clearance;
  std::shared_ptr<const InsertionSurface> surface;
  NeedleParameters needle;
  double safety_margin_mm = 0.0;  // added to the needle radius for every collision test

  // A needle centreline point collides when its clearance is below this.
  double collisionDistance() const { return needle.radius_mm() + safety_margin_mm; }
  bool isFree(const Eigen::Vector3d& p) const {
    return clearance->clearance(p) >= collisionDistance();
  }
  // Collision checks and funnel steps never step further than half a voxel.
  double checkStep() const { return 0.5 * clearance->resolution(); }
};

}  // namespace bullseye
