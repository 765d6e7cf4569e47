// Scores one straight plan through a flat airway wall in free space with the
// installed funnel metric, and checks R against its closed form: with no obstacle the
// funnel's radius at distance L back from the target is d(L) = r_min - sqrt(r_min^2 -
// L^2), so R = d(L) within one triangle's tolerance (docs/funnel.md).
#include <cmath>
#include <cstdio>
#include <memory>

#include <bullseye/env/distance_field.hpp>
#include <bullseye/env/environment.hpp>
#include <bullseye/geometry/mesh_refinement.hpp>
#include <bullseye/robustness/plan_evaluation.hpp>
#include <bullseye/version.hpp>

int main() {
  using namespace bullseye;
  GridGeometry grid;
  grid.size = Eigen::Vector3i(61, 61, 61);
  grid.origin = Eigen::Vector3d(-30.0, -30.0, -5.0);
  LabelVolume free_space(grid);

  TriangleMesh wall;
  wall.vertices = {{-25, -25, 0}, {25, -25, 0}, {25, 25, 0}, {-25, 25, 0}};
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};

  Environment environment;
  environment.clearance =
      std::make_shared<DistanceFieldClearance>(euclideanDistanceTransform(free_space));
  environment.surface = std::make_shared<InsertionSurface>(subdivideLongEdges(wall, 1.0));

  const double length = 50.25;
  Plan plan;
  plan.append(
      Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), kStraight, length, 0.0});
  const PlanEvaluation evaluation = evaluatePlan(plan, environment);

  const double r_min = environment.needle.min_radius_mm;
  const double expected = r_min - std::sqrt(r_min * r_min - length * length);
  const double r = evaluation.radius.radius_mm;
  std::printf("bullseye %s (%s): R = %.3f mm, d(L) = %.3f mm\n", softwareVersion().c_str(),
              softwareCommit().c_str(), r, expected);
  return r >= expected - 0.5 && r <= expected + 0.1 ? 0 : 1;
}
