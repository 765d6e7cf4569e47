#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "env/environment.hpp"
#include "geometry/plan.hpp"
#include "support/analytic_clearance.hpp"

namespace bullseye::testing {

// An environment of analytic obstacles (spheres, none by default) and one wall mesh.
inline Environment environmentWith(TriangleMesh mesh,
                                   std::vector<SphereClearance::Sphere> spheres = {}) {
  Environment env;
  env.clearance = std::make_shared<SphereClearance>(std::move(spheres));
  env.surface = std::make_shared<InsertionSurface>(std::move(mesh));
  return env;
}

// A straight plan along +z from `start` (its wall end) into the body.
inline Plan straightFrom(const Eigen::Vector3d& start, double length) {
  Plan plan;
  plan.append(Arc{Pose(Eigen::Matrix3d::Identity(), start), kStraight, length, 0.0});
  return plan;
}

}  // namespace bullseye::testing
