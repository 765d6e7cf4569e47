#pragma once

#include <vector>

#include <Eigen/Core>

#include "env/environment.hpp"

namespace bullseye {

// How much robustness the airway wall can offer, before any planning (issue 15).
// The potential of a wall triangle is an estimate from above of the R a plan that
// starts on it can reach: the funnel's disc at the start must stay clear of the
// obstacles, so its radius is at most the clearance there less the needle's radius
// and the safety margin; and U lies on the bronchus around the start, so R is taken
// as at most the airway's width there (InsertionSurface::lumenWidth). Neither is a
// proof: the disc's projection on an oblique wall is an ellipse wider than the disc,
// so R can exceed the potential (BENCHMARKS.md measures R / potential at the best
// starts). Evaluated at the triangle's centroid; never negative.
double trianglePotential(const Environment& environment, int triangle);

// The same at any wall point (a plan's insertion point p_1).
double pointPotential(const Environment& environment, const Eigen::Vector3d& wall_point);

// Every triangle's potential (inspect's distribution, potential goal sampling), on
// `threads` threads (0 = all cores); the same for any thread count.
std::vector<double> wallPotential(const Environment& environment, int threads = 0);

// A target's ceiling: the best potential over the wall it can reach, where a
// triangle is reachable when its centroid lies within the needle's length of the
// target (a straight plan from the target, whose heading is free, reaches exactly
// those points in free space). triangle -1 and 0 mm when none is reachable.
struct TargetCeiling {
  double ceiling_mm = 0.0;
  int triangle = -1;
};
TargetCeiling targetCeiling(const Environment& environment, const Eigen::Vector3d& target);

}  // namespace bullseye
