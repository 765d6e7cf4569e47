#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "env/clearance_field.hpp"
#include "env/insertion_limits.hpp"
#include "env/insertion_surface.hpp"
#include "geometry/plan.hpp"
#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

struct GuaranteeCheckOptions {
  int samples = 200;      // points of U, uniform by area
  int rim_samples = 100;  // more, on the triangles of U next to its frontier
  std::uint64_t seed = 1;
  double join_step_mm = 0.25;  // spacing of the candidate points where a witness joins the plan
  // Joins may also be on the straight line before q_1 (the funnel's extension), up to
  // this far back and never past the needle length the plan leaves.
  double extension_mm = 10.0;
  // Witnesses enter the wall within insertion.max_insertion_angle_deg of its normal;
  // the certified heading itself must lie within insertion.aiming_max_angle_deg (the
  // aiming device's cone).
  InsertionLimits insertion;
  double safety_margin_mm = 0.0;
  // Heading errors (U(alpha)): with heading_error_deg > 0, each sampled point also
  // needs a witness from each of `headings` headings within that angle of
  // certified_heading(point) (half of them on the cone's boundary), and counts as
  // witnessed only when every one has.
  double heading_error_deg = 0.0;
  int headings = 8;
  std::function<Eigen::Vector3d(const Eigen::Vector3d& point)> certified_heading;
};

struct WitnessSample {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the surface, RAS mm
  int triangle = -1;
  bool on_rim = false;  // drawn from U's rim (a triangle next to its frontier)
  bool found = false;
  Plan witness;  // insertion at `point` -> target, when found
  double min_clearance_mm = 0.0;
  // Why candidate joins were rejected, for a sample without a witness.
  struct Rejections {
    int behind_or_too_tight = 0;  // no arc of radius >= r_min reaches the join point
    int too_long = 0;
    int insertion_angle = 0;  // the arc would start too oblique to the surface
    int collision = 0;
    int pursuit_failed = 0;  // steering from the plan-parallel heading did not reach the target
  } rejected;
  int headings_checked = 0;  // with a heading error: perturbed headings tried
  int headings_witnessed = 0;
};

struct GuaranteeReport {
  int sampled = 0;  // all samples, the rim's included
  int witnessed = 0;
  int rim_sampled = 0;
  int rim_witnessed = 0;
  double worst_witness_clearance_mm = 0.0;  // smallest clearance along any found witness
  std::vector<WitnessSample> samples;

  double fraction() const { return sampled > 0 ? static_cast<double>(witnessed) / sampled : 0.0; }
};

// The triangles of U next to its frontier: with a neighbour outside U, or an open edge.
std::vector<int> rimTriangles(const ValidInsertionSurface& valid, const InsertionSurface& surface);

// The funnel's guarantee, checked without the funnel code: from points sampled on U
// (by area, then again on its rim, where an over-promise shows first),
// construct a witness plan to the target, with an insertion direction the aiming
// device can set (within the angle of the surface normal), arcs of radius >= r_min,
// within the needle's length, clearing every obstacle of `oracle` by the needle
// radius (checked every half voxel, each check covering half a step either side:
// the planner's slab rule, clearanceCoveringReach). Two constructions are tried: the needle
// entered parallel to the plan at the nearest plan point and steered toward points
// ahead on the plan, finishing with one exact arc into the target; then single arcs
// that join the plan tangentially and follow it to the target. `oracle` should be independent of
// the field the funnel used (e.g. a brute-force or k-d tree field). With a heading
// error, from each perturbed heading: the needle steered from it as above, then
// single arcs from it to plan points every join step, steered on from there.
GuaranteeReport checkGuarantee(const Plan& nominal, const ValidInsertionSurface& valid,
                               const InsertionSurface& surface, const ClearanceField& oracle,
                               const NeedleParameters& needle,
                               const GuaranteeCheckOptions& options = {});

// The same witness search from given start points (point and triangle filled in; the
// rest is overwritten), e.g. points of the circle R promises (radius_claim.hpp).
GuaranteeReport checkWitnesses(const Plan& nominal, std::vector<WitnessSample> samples,
                               const InsertionSurface& surface, const ClearanceField& oracle,
                               const NeedleParameters& needle,
                               const GuaranteeCheckOptions& options = {});

// The Monte-Carlo baseline of the follow-up paper (Hoelscher et al., T-RO 2025) for
// U(alpha) and R(alpha): the breadth-first search over the wall from the triangle
// holding p_1 that U's is, each triangle judged at its centroid by sampling: without
// a heading error it passes when checkGuarantee's witness search finds a path from
// it; with one, when every one of `headings` headings within alpha of the reference
// heading (half on the cone's boundary) inside the insertion angle has a witness from
// fromHeading's search, against `oracle`. The region is the passing triangles; its
// radius the projected distance from p_1 of the nearest failing centroid (or open
// edge's triangle), its extent if none fails. The reference heading is the tangent
// at the point of the arc that ends tangent to the plan at the target
// (arcToTargetHeading): the certified heading wherever the certificate lands on the
// target (straight plans in free space). An estimate: optimistic where the headings
// tried miss a bad one or a triangle fails off its centroid, pessimistic where the
// witness search misses a path.
struct HeadingMonteCarloOptions {
  int headings = 16;
  double max_radius_mm = 30.0;  // triangles beyond it are not expanded
  std::uint64_t seed = 1;
};
struct HeadingMonteCarloResult {
  double radius_mm = 0.0;
  double area_mm2 = 0.0;
  long points = 0;    // triangles judged
  long headings = 0;  // headings tried (one per triangle without a heading error)
  double seconds = 0.0;
};
HeadingMonteCarloResult estimateHeadingRegion(
    const Plan& nominal, const ValidInsertionSurface& valid, const InsertionSurface& surface,
    const ClearanceField& oracle, const NeedleParameters& needle, double heading_error_deg,
    const GuaranteeCheckOptions& witness_options, const HeadingMonteCarloOptions& options = {});

// The tangent at `point` of the arc from it that ends tangent to the plan at its target.
Eigen::Vector3d arcToTargetHeading(const Plan& nominal, const Eigen::Vector3d& point);

}  // namespace bullseye
