#pragma once

#include <cstddef>
#include <vector>

#include "robustness/funnel.hpp"

namespace bullseye {

// The certificate behind every point of U: a single arc of radius >= r_min that
// leaves the point and joins the plan tangentially at a funnel disc centre p_j
// (the landing), then the plan to the target. docs/funnel.md section 3 derives the
// bounds; every one errs on the safe side.
//
// For a point y = c_k + delta e of disc k (e a unit vector across the plan at c_k):
//  - reach: the arc through y tangent to the plan's heading t_j at p_j has radius
//    |y - p_j|^2 / (2 b), b = distance of y from the line (p_j, t_j). With
//    v = c_k - p_j, q = |v across t_k| and b0 = distance of c_k from that line:
//    |y - p_j|^2 >= |v|^2 + delta^2 - 2 delta q and b <= b0 + delta, so the radius is
//    >= r_min when |v|^2 + delta^2 - 2 delta q >= 2 r_min (b0 + delta);
//  - turning: with a = (p_j - c_k).t_j - delta |sin angle(t_k, t_j)| (at most y's
//    distance along the line) and b <= a, the arc turns by 2 atan(b / a) <= 90
//    degrees, so its distance from the line falls monotonically from b to 0 and, at
//    axial distance s from p_j, is at most min(b, r_min - sqrt(r_min^2 - s^2));
//  - clear: for every disc i between k and j, at axial distance a_i = (p_j - c_i).t_j
//    and distance dev_i of c_i from the line, the arc passes within
//    min(b, r_min - sqrt(r_min^2 - a_i^2)) + dev_i of c_i, and every arc point lies
//    within half a disc spacing (along the line) of some a_i, i.e. within that arc
//    length more; this plus the needle radius and safety margin must fit inside the
//    certified clearance at c_i;
//  - length: the arc is at most 1.111 x its chord (a turn of at most 90 degrees), and
//    with the plan from p_j it must fit in l_needle;
//  - heading: the arc starts tilted from t_j by 2 atan(b / a), so from t_k by at most
//    that plus angle(t_k, t_j).
// A disc is certified up to the largest offset (found by bisection, at most its
// funnel radius) for which some landing passes every test; offsets below share its
// landing. Lazily computed per disc; not thread-safe (one per evaluation).
class LandingCertificate {
 public:
  struct Disc {
    bool computed = false;
    double offset_mm = 0.0;  // every point of the disc's plane this close to c_k is certified
    int landing = -1;        // disc index j of the landing for that offset
    // The landing's geometry, for tiltBound: the distance b0 of c_k from the landing
    // line, the axial distance a0 of c_k from p_j, the turn between the tangents.
    double line_offset = 0.0;
    double axial = 0.0;
    double sin_turn = 0.0;
    double turn = 0.0;
  };

  explicit LandingCertificate(const Funnel& funnel);

  const Disc& disc(std::size_t k);
  // The largest tilt from disc k's tangent of the certificate's heading for a point at
  // `offset` <= disc(k).offset_mm, radians.
  double tiltBound(std::size_t k, double offset);

  const Funnel& funnel() const { return funnel_; }

 private:
  struct Landing {
    bool ok = false;
    double tilt = 0.0;
  };
  Landing tryLanding(std::size_t k, std::size_t j, double offset) const;
  int findLanding(std::size_t k, double offset) const;
  bool reaches(std::size_t k, std::size_t j, double offset) const;
  void describeLanding(Disc& d, std::size_t k) const;

  const Funnel& funnel_;
  double collision_distance_;
  double needle_length_;
  double min_radius_;
  std::vector<Disc> discs_;
};

}  // namespace bullseye
