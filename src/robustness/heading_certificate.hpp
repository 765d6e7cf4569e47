#pragma once

#include <cstddef>
#include <vector>

#include "robustness/landing_certificate.hpp"

namespace bullseye {

// The certificate behind U(alpha), the points from which a heading error up to alpha
// is still safe (docs/funnel.md section 8). A point y of disc k is certified for the
// tolerance alpha when some plan point p_J (the target, or a point of the landing
// grid, every millimetre of the plan) has:
//  - the certified heading h_J(y): the tangent at y of the arc through y that is
//    tangent to the plan's heading t_J at p_J (the landing certificate's arc);
//  - every heading h within alpha of h_J(y) reaches p_J by the single arc from (y, h),
//    with radius >= r_min, inside the discs' clear balls and within l_needle with the
//    rest of the path;
//  - that arc arrives within alpha of t_J (the arrival is h reflected about the chord,
//    an isometry that maps h_J(y) to t_J), which the plan's heading tolerance at p_J
//    covers: tau_J >= alpha, tau at the target unbounded (its heading is free).
// tau_J comes from the same single arcs between plan points (planTolerance). Every
// bound is monotone in the offset, so offsets below a certified one share its
// landing. Lazily computed per disc; not thread-safe (one per evaluation).
class HeadingCertificate {
 public:
  struct Disc {
    bool computed = false;
    double offset_mm = 0.0;  // at most the landing certificate's offset of the disc
    int landing = -1;        // J, a disc index
    double line_offset = 0.0;
    double axial = 0.0;
    double sin_turn = 0.0;
    double turn = 0.0;
  };

  // `tolerance_rad` > 0; `landing` is the same funnel's certificate for alpha = 0.
  HeadingCertificate(LandingCertificate& landing, double tolerance_rad);

  double tolerance() const { return tolerance_; }
  const Disc& disc(std::size_t k);
  // The largest angle between disc k's tangent and a heading within the tolerance of
  // the certified heading, for a point at `offset` <= disc(k).offset_mm, radians.
  double headingSpread(std::size_t k, double offset);
  // h_J(y) for a point y in disc k's plane within disc(k).offset_mm; requires a landing.
  Eigen::Vector3d certifiedHeading(std::size_t k, const Eigen::Vector3d& y);
  // The certified heading for a wall point anywhere: that of the disc it lies at, or
  // of the nearest disc beside it with a landing; the disc's tangent where none has
  // one. `hint` is the last disc found (start at 0), for points met in order.
  Eigen::Vector3d certifiedHeadingNear(const Eigen::Vector3d& point, std::size_t& hint);
  // tau_j: every heading within it of the plan's at disc centre j has a path to the
  // target by single arcs between plan points (the plan itself at 0), radians.
  double planTolerance(std::size_t j);
  // The plan points (disc indices) that path passes through after j, the target last;
  // empty where tau_j is 0 (the plan itself).
  std::vector<std::size_t> chainFrom(std::size_t j);

  const Funnel& funnel() const { return landing_.funnel(); }
  LandingCertificate& landing() { return landing_; }

 private:
  struct Chain {
    bool computed = false;
    double tolerance = 0.0;
    double length = 0.0;  // upper bound of the path from p_j to the target
    int next = -1;        // the next plan point of that path; -1 for the plan itself
  };
  const Chain& chain(std::size_t j);
  bool entryPasses(std::size_t k, std::size_t j, double offset);
  int findEntry(std::size_t k, double offset);
  // Every point of an arc from within `slack` of c_k (the slack shrinking to 0 along
  // the chord) to c_j, whose chord is at most `chord` long and whose tangent leaves
  // it by at most `phi`, lies in the clear balls of discs k..j.
  bool arcClear(std::size_t k, std::size_t j, double slack, double chord, double phi) const;
  std::vector<std::size_t> candidatesAfter(std::size_t k) const;

  LandingCertificate& landing_;
  double tolerance_;
  double min_radius_;
  double needle_length_;
  double collision_distance_;
  double spacing_;
  std::vector<std::size_t> grid_;  // landing grid, increasing disc index, the target last
  std::vector<Disc> discs_;
  std::vector<Chain> chains_;
};

}  // namespace bullseye
