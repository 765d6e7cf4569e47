#pragma once

#include <vector>

#include "geometry/arc.hpp"
#include "geometry/needle_parameters.hpp"

namespace bullseye {

// A pose along a plan together with its arc length from the insertion pose.
struct PlanSample {
  double arc_length = 0.0;
  int section = 0;
  Pose pose;
};

// Tolerances for checking a plan; continuity is on position and heading only,
// because the twist about the heading between sections is absorbed by gamma.
struct PlanTolerances {
  double position_mm = 1e-3;
  double heading_rad = 1e-4;
  double radius_mm = 1e-9;
  double length_mm = 1e-6;
};

// A needle plan Pi = [rho_1 .. rho_n] ordered from the insertion pose q_1 to the
// section that ends at the target.
class Plan {
 public:
  Plan() = default;
  explicit Plan(std::vector<Arc> sections) : sections_(std::move(sections)) {}

  const std::vector<Arc>& sections() const { return sections_; }
  bool empty() const { return sections_.empty(); }
  void append(const Arc& section) { sections_.push_back(section); }

  double totalLength() const;
  Pose insertionPose() const;  // q_1 before its gamma rotation
  Pose endPose() const;        // the tip at the end of the last section
  Eigen::Vector3d target() const { return endPose().position; }

  // Locates arc length s (clamped to [0, totalLength]) in its section.
  PlanSample sampleAt(double s) const;
  Pose poseAt(double s) const { return sampleAt(s).pose; }

  // Poses every `step` mm from the insertion pose, plus every section joint and the
  // end, in increasing arc length. step must be positive.
  std::vector<PlanSample> sample(double step) const;

  // The part of the plan from arc length s (clamped) to the end, starting at the
  // pose there; the section containing s is shortened.
  Plan tail(double s) const;

  // The plan traversed from its end back to its start with the heading reversed.
  // reversed().reversed() reproduces the plan exactly.
  Plan reversed() const;

  // Throws std::invalid_argument naming the section and the violated limit:
  // radius below r_min, negative or non-finite length, a break between sections,
  // or a total length above the needle's maximum.
  void validate(const NeedleParameters& needle, const PlanTolerances& tol = {}) const;

 private:
  std::vector<Arc> sections_;
};

}  // namespace bullseye
