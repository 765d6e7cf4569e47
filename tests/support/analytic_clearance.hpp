#pragma once

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "env/clearance_field.hpp"

namespace bullseye::testing {

// Exact clearance to a set of solid spheres, for tests with known answers. Free
// space everywhere else (no domain limit).
class SphereClearance : public ClearanceField {
 public:
  struct Sphere {
    Eigen::Vector3d centre;
    double radius;
  };
  explicit SphereClearance(std::vector<Sphere> spheres, double resolution = 0.5)
      : spheres_(std::move(spheres)), resolution_(resolution) {}

  double clearance(const Eigen::Vector3d& p) const override {
    double best = 1e6;  // free space: "very far"
    for (const Sphere& s : spheres_)
      best = std::min(best, std::max(0.0, (p - s.centre).norm() - s.radius));
    return best;
  }
  double resolution() const override { return resolution_; }
  std::string name() const override { return "analytic spheres"; }

 private:
  std::vector<Sphere> spheres_;
  double resolution_;
};

}  // namespace bullseye::testing
