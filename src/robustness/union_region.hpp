#pragma once

#include <vector>

#include "env/insertion_surface.hpp"
#include "robustness/robustness_metric.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

// One plan of a union: its certificates, and its own U and R (or U(alpha) and
// R(alpha) when `heading` is set), from findValidInsertionSurface with the same options;
// U and R are asked only of a member named as the centre (null: none to fall back on).
struct RegionMember {
  WallCertifier certifier;
  const ValidInsertionSurface* surface = nullptr;
  double radius_mm = 0.0;
};

// The start region of many plans (issue 33): U* is the wall from which some member's
// funnel certifies the target reachable, searched closed from a centre c as U is from
// p_1 (each piece names its member, an index into the members), and R* its radius:
// every wall point within R* of c in the plane through c normal to the wall there,
// reached from c along the wall inside that circle, is certified by the member
// U* names for it. After the hand-off the robot re-plans from wherever the needle
// is, so any member's certificate serves.
struct UnionRegion {
  int centre_member = -1;  // whose p_1 is c; -1 for another centre
  ValidInsertionSurface surface;
  RobustnessRadius radius;
  // True when the search about a member's p_1 found less than that member's own R
  // (its frontier can count invalid wall the member's own search never reached):
  // U* and R* are then that member's own, a claim its search proved.
  bool member_own = false;
};

// U* and R* about the wall point nearest `centre`. A member whose p_1 is `centre`
// may be named as `centre_member`: R* is then never below its own R.
// Throws std::invalid_argument without members.
UnionRegion unionRegionAbout(const std::vector<RegionMember>& members,
                             const InsertionSurface& surface, const Eigen::Vector3d& centre,
                             int centre_member, const ValidSurfaceOptions& options = {});

// The largest R* about the p_1 of the first `centres` members (ties: the earlier),
// so never below any of those members' own R. Deterministic.
UnionRegion mostRobustUnionRegion(const std::vector<RegionMember>& members,
                                  const InsertionSurface& surface, int centres,
                                  const ValidSurfaceOptions& options = {});

// The member U* names for a wall point of `triangle`: that of the triangle when it is
// valid whole, else of the valid piece holding the point (within 1e-9 mm of its
// plane, barycentric coordinates >= -1e-9); -1 when U* holds no such piece.
int namedMember(const ValidInsertionSurface& region, int triangle, const Eigen::Vector3d& point);

// The members U* names, in order.
std::vector<int> membersUsed(const ValidInsertionSurface& region);

}  // namespace bullseye
