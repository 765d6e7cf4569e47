#pragma once

#include <memory>

#include "scene.hpp"
#include "support/test_meshes.hpp"

namespace bullseye::pipeline::testing {

// A wall (the plane z = 0, 60 x 60 mm), a "vessel" sheet at x = 8 and a straight
// plan from the wall's centre up to the target (0, 0, 40), with a funnel and a few
// triangles of U: a known scene for the 3D view.
inline render::AnatomyScene sceneAnatomy() {
  render::AnatomyScene anatomy;
  anatomy.airway_wall = std::make_shared<TriangleMesh>(bullseye::testing::flatWall(30.0, 2.0));
  TriangleMesh vessel = bullseye::testing::flatWall(10.0, 2.0);
  for (Eigen::Vector3d& v : vessel.vertices)
    v = Eigen::Vector3d(8.0, v.x(), 20.0 + v.y());
  anatomy.vessels = std::make_shared<TriangleMesh>(std::move(vessel));
  return anatomy;
}

inline render::TargetScene sceneTarget() {
  render::TargetScene t;
  t.name = "best";
  t.target = Eigen::Vector3d(0.0, 0.0, 40.0);
  t.status = "found";
  Plan plan;
  plan.append(Arc{Pose(), kStraight, 40.0, 0.0});
  t.plan = plan;
  t.robustness_radius_mm = 3.0;
  t.insertion_point = Eigen::Vector3d::Zero();
  for (int k = 0; k <= 40; ++k)
    t.funnel.push_back({Eigen::Vector3d(0.0, 0.0, k), Eigen::Vector3d::UnitZ(), 3.0 - 0.06 * k});
  for (int k = 0; k < 6; ++k) {
    t.valid_triangles.push_back(900 + k);
    t.boundary_distance_mm.push_back(0.5 * k);
  }
  return t;
}

}  // namespace bullseye::pipeline::testing
