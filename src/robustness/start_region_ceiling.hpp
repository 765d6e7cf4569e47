#pragma once

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "env/clearance_field.hpp"
#include "env/environment.hpp"
#include "env/insertion_limits.hpp"
#include "env/insertion_surface.hpp"
#include "geometry/needle_parameters.hpp"

namespace bullseye {

// The most any start region about a centre can promise, whatever plans certify it
// (issue 33: why a union of funnels stops near the best plan's own R in a narrow
// bronchus). A needle that enters the wall at x with heading h reaches the target t
// only if h lies within the insertion angle of the wall's normal at x and
//     angle(h, t - x) <= 1/2 asin(min(1, |t - x| / r_min)),
// since a path of curvature <= 1/r_min and length s <= pi r_min / 2 turns its tangent
// by at most s / r_min, so its chord leaves within half that of h and is at least
// r_min sin(s / r_min) long; and only if |t - x| <= l_needle. Wall whose normal faces
// away from the target by more than the insertion angle plus that turn certifies no
// plan, so neither U nor U* (nor R, R*) can hold it.
//
// The ceiling is the radius, in the plane through the centre normal to its triangle
// (eq. 2, as R's), of the largest circle whose wall reached from the centre along
// the wall inside it holds no such point and no open mesh edge (R's closed frontier):
// every R and R* about that centre is at most the ceiling. It is an upper bound by
// construction: the points tested are real wall points (four inside each triangle)
// and the reach to each is that of a real path along mesh edges, so it exceeds the
// exact bound by at most about a triangle's size.
//
// With obstacles (CeilingObstacles), wall nearer an obstacle than the needle may
// come, its radius plus the safety margin, certifies no plan either: every certified
// point is the start of a needle path that keeps that distance from every obstacle.
// Only points the clearance field proves that near count (ClearanceField::
// clearanceAtMost, an upper bound of the distance), so the ceiling stays an upper
// bound; without them it counts the wall's shape alone.
struct StartRegionCeiling {
  enum class Limit {
    FacesAway,       // a wall point from which no needle reaches the target
    NearObstacle,    // a wall point nearer an obstacle than the needle may come
    OpenEdge,        // the mesh ends
    WholeComponent,  // the centre's whole wall component may be certified: its extent
    NotApplicable    // l_needle > pi r_min / 2, the turn bound does not hold
  };
  double radius_mm = std::numeric_limits<double>::infinity();
  Limit limited_by = Limit::NotApplicable;
  // For FacesAway, NearObstacle and OpenEdge.
  Eigen::Vector3d limiting_point = Eigen::Vector3d::Zero();
  bool hasLimitingPoint() const {
    return limited_by == Limit::FacesAway || limited_by == Limit::NearObstacle ||
           limited_by == Limit::OpenEdge;
  }
};

// The obstacles a ceiling counts: none without a field.
struct CeilingObstacles {
  const ClearanceField* clearance = nullptr;
  double collision_distance_mm = 0.0;  // the needle's radius plus the safety margin

  // Whether the field proves `point` nearer an obstacle than the needle may come.
  bool blocks(const Eigen::Vector3d& point) const {
    return clearance != nullptr &&
           clearance->clearanceAtMost(point, collision_distance_mm) < collision_distance_mm;
  }
};

// The environment's obstacles, as its collision tests see them.
inline CeilingObstacles ceilingObstaclesOf(const Environment& environment) {
  return {environment.clearance.get(), environment.collisionDistance()};
}

const char* toString(StartRegionCeiling::Limit limit);

// Whether a needle entering wall of unit normal `normal` (into the parenchyma) at
// `point` can reach `target` by the bound above, with headings within the cone about
// the normal that `insertion` lets a certified heading take (normalConeDeg).
bool mayReachTargetFrom(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                        const Eigen::Vector3d& target, const NeedleParameters& needle,
                        const InsertionLimits& insertion);

// The ceiling about each of `centres` (the wall points nearest them), for `target`.
std::vector<StartRegionCeiling> startRegionCeilings(const InsertionSurface& surface,
                                                    const std::vector<Eigen::Vector3d>& centres,
                                                    const Eigen::Vector3d& target,
                                                    const NeedleParameters& needle,
                                                    const InsertionLimits& insertion,
                                                    const CeilingObstacles& obstacles = {});

// The ceiling about the wall point nearest `centre`, for `target`.
StartRegionCeiling startRegionCeiling(const InsertionSurface& surface,
                                      const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                                      const NeedleParameters& needle,
                                      const InsertionLimits& insertion,
                                      const CeilingObstacles& obstacles = {});

// The largest ceiling about any wall point from which a needle may reach `target`:
// the centroid of each such triangle of the wall as the centre. No start region
// anywhere on this wall, whatever its centre and plans, can promise more than about a
// triangle's size above it (a centre elsewhere in a triangle lies within that of its
// centroid, and the ceiling grows by at most the shift). Infinite where the turn bound
// does not hold; 0 where no wall faces the target. Costs what each centre's circle
// reaches (BENCHMARKS, "The ceiling anywhere on the wall").
struct LargestStartRegionCeiling {
  StartRegionCeiling ceiling;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int centres = 0;  // the triangles whose centroid a needle may enter at (and not blocked)
  double seconds = 0.0;
};

LargestStartRegionCeiling largestStartRegionCeiling(const InsertionSurface& surface,
                                                    const Eigen::Vector3d& target,
                                                    const NeedleParameters& needle,
                                                    const InsertionLimits& insertion,
                                                    const CeilingObstacles& obstacles = {});

}  // namespace bullseye
