#pragma once

#include <vector>

#include "env/environment.hpp"
#include "geometry/plan.hpp"

namespace bullseye {

struct FunnelOptions {
  // Step along the plan between funnel discs, mm; 0 takes half the obstacle voxel
  // size (Environment::checkStep), never coarser.
  double step_mm = 0.0;
  // Straight extension before the insertion pose q_1 (paper IV-C), mm; capped by the
  // needle length the plan leaves unused, so every point it covers is reachable
  // within l_needle.
  double extension_mm = 10.0;
};

// One funnel disc: centred on the plan, perpendicular to it, of radius `radius`.
struct FunnelSample {
  double arc_length = 0.0;  // from q_1 along the plan; negative on the straight extension
  int section = 0;          // plan section index, -1 on the extension
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();  // forward (insertion -> target)
  double radius = 0.0;                                 // d, mm
  double beta = 0.0;                                   // boundary convergence angle, radians
  double clearance = 0.0;  // obstacle clearance of the centre (certified lower bound), mm
  double curvature = 0.0;  // of the plan section the disc is on, 1/mm (0 on the extension)
  bool shrunk = false;     // limited by an obstacle here (Alg. 1 lines 11-13)
};

// The funnel of a plan (Alg. 1): discs from the start of the straight extension to
// the target, in increasing arc length.
struct Funnel {
  std::vector<FunnelSample> samples;
  Plan split_plan;                     // the plan with a section split where each shrink run starts
  double extension_length = 0.0;       // as grown: ends before the first disc whose centre collides
  bool extension_blocked = false;      // the extension met an obstacle before its full length
  double min_radius_mm = 100.0;        // r_min of the needle the funnel was grown for
  double needle_length_mm = 150.0;     // l_needle
  double collision_distance_mm = 0.5;  // needle radius + safety margin
  bool plan_collides = false;  // some plan point is closer to an obstacle than the needle radius
  double min_plan_clearance = 0.0;

  // The disc at q_1 (arc length 0).
  const FunnelSample& atInsertion() const;
};

// Grows the funnel backward from the target along the plan and its straight
// extension, shrinking it wherever a disc, thickened by the needle, would not be
// certified clear: d <= Environment::coveredRadius(clearance, step) - d_needle/2 -
// safety margin, so each disc's clear ball also covers the funnel one step either
// side of it. On a shrink beta becomes the landing tilt of the new radius
// (insideLandingTilt), so the boundary upstream continues the arc that lands on the
// plan (docs/funnel.md section 2). The extension ends before its first disc whose
// centre is not clear: nothing behind an obstacle is reachable through it.
// Throws std::invalid_argument for an empty plan or a non-positive step.
Funnel computeFunnel(const Plan& plan, const Environment& environment,
                     const FunnelOptions& options = {});

}  // namespace bullseye
