#include "robustness/heading_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "robustness/valid_insertion_surface.hpp"

namespace bullseye {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
// Arcs whose tangent leaves the chord by more than this are not used: the sideways
// bound tan(phi) grows without limit toward a half turn.
constexpr double kMaxChordAngle = 1.04719755119659774615;  // 60 degrees
constexpr double kGridMm = 1.0;                            // landing grid spacing along the plan
constexpr std::size_t kMaxCandidates = 32;
constexpr int kBisections = 10;
constexpr int kToleranceBisections = 8;

Eigen::Vector3d across(const Eigen::Vector3d& v, const Eigen::Vector3d& unit) {
  return v - v.dot(unit) * unit;
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The length of an arc with chord c whose tangent leaves the chord by phi.
double arcLength(double chord, double phi) {
  return phi > 1e-9 ? chord * phi / std::sin(phi) : chord;
}

// The tangent at the far end of an arc that starts with `heading` along `chord` (unit):
// `heading` reflected about the chord.
Eigen::Vector3d arrivalHeading(const Eigen::Vector3d& heading, const Eigen::Vector3d& chord) {
  return 2.0 * heading.dot(chord) * chord - heading;
}

}  // namespace

HeadingCertificate::HeadingCertificate(LandingCertificate& landing, double tolerance_rad)
    : landing_(landing),
      tolerance_(tolerance_rad),
      min_radius_(landing.funnel().min_radius_mm),
      needle_length_(landing.funnel().needle_length_mm),
      collision_distance_(landing.funnel().collision_distance_mm),
      spacing_(0.0),
      discs_(landing.funnel().samples.size()),
      chains_(landing.funnel().samples.size()) {
  if (!(tolerance_rad > 0.0) || !(tolerance_rad < kHalfPi))
    throw std::invalid_argument("heading tolerance must be in (0, 90) degrees");
  const std::vector<FunnelSample>& samples = funnel().samples;
  for (std::size_t i = 1; i < samples.size(); ++i)
    spacing_ = std::max(spacing_, samples[i].arc_length - samples[i - 1].arc_length);
  if (!(spacing_ > 0.0))
    spacing_ = 0.25;
  if (samples.empty())
    return;
  grid_.push_back(samples.size() - 1);
  for (std::size_t i = samples.size() - 1; i-- > 0;)
    if (samples[grid_.back()].arc_length - samples[i].arc_length >= kGridMm)
      grid_.push_back(i);
  std::reverse(grid_.begin(), grid_.end());
}

std::vector<std::size_t> HeadingCertificate::candidatesAfter(std::size_t k) const {
  // The target first (its heading is free), then from far to near: flatter arcs first.
  const auto first = std::upper_bound(grid_.begin(), grid_.end(), k);
  const auto ahead = static_cast<std::size_t>(grid_.end() - first);
  std::vector<std::size_t> candidates;
  if (ahead == 0)
    return candidates;
  const std::size_t stride = (ahead + kMaxCandidates - 1) / kMaxCandidates;
  for (std::size_t back = 0; back < ahead; back += stride)
    candidates.push_back(grid_[grid_.size() - 1 - back]);
  return candidates;
}

bool HeadingCertificate::arcClear(std::size_t k, std::size_t j, double slack, double chord,
                                  double phi) const {
  const std::vector<FunnelSample>& samples = funnel().samples;
  const Eigen::Vector3d from = samples[k].centre;
  const Eigen::Vector3d to = samples[j].centre;
  const auto pieces = static_cast<long>(std::max(1.0, std::ceil(chord / spacing_)));
  const double half_piece = 0.5 / static_cast<double>(pieces);
  // A circular arc of at most a half turn lies between its chord and its end tangents:
  // within min(sagitta, distance along the chord from the nearer end * tan(phi)).
  const double sagitta = 0.5 * chord * std::tan(0.5 * phi);
  const double slope = std::tan(phi);
  std::size_t nearest = k;
  for (long s = 0; s <= pieces; ++s) {
    const double lambda = static_cast<double>(s) / static_cast<double>(pieces);
    const Eigen::Vector3d z = from + lambda * (to - from);
    while (nearest < j && (z - samples[nearest + 1].centre).squaredNorm() <=
                              (z - samples[nearest].centre).squaredNorm())
      ++nearest;
    const double lateral = std::min(1.0, 1.0 - lambda + half_piece) * slack;
    const double sideways =
        std::min(sagitta, chord * slope * (std::min(lambda, 1.0 - lambda) + half_piece));
    const double need = lateral + sideways + chord * half_piece + collision_distance_;
    bool covered = false;
    for (std::size_t m = nearest > k ? nearest - 1 : k; m <= std::min(j, nearest + 1) && !covered;
         ++m)
      covered = (z - samples[m].centre).norm() + need <= samples[m].clearance;
    if (!covered)
      return false;
  }
  return true;
}

const HeadingCertificate::Chain& HeadingCertificate::chain(std::size_t j) {
  Chain& c = chains_[j];
  if (c.computed)
    return c;
  c.computed = true;
  const std::vector<FunnelSample>& samples = funnel().samples;
  const std::size_t target = samples.size() - 1;
  const double total = samples.back().arc_length;
  c.length = total - samples[j].arc_length;  // the plan itself, at tolerance 0
  if (j == target) {
    c.tolerance = kHalfPi;  // the target's heading is free
    c.length = 0.0;
    return c;
  }
  const FunnelSample& from = samples[j];
  for (const std::size_t next_index : candidatesAfter(j)) {
    const Chain& next = chain(next_index);
    const FunnelSample& to = samples[next_index];
    const Eigen::Vector3d v = to.centre - from.centre;
    const double chord = v.norm();
    if (!(chord > 0.0))
      continue;
    const Eigen::Vector3d u = v / chord;
    const double off_chord = angleBetween(from.tangent, u);
    // Radius chord / (2 sin phi) >= r_min for phi = theta + off_chord.
    const double reach = std::asin(std::min(1.0, chord / (2.0 * min_radius_)));
    double upper = std::min(reach, kMaxChordAngle) - off_chord;
    if (next_index != target)
      upper = std::min(upper,
                       next.tolerance - angleBetween(arrivalHeading(from.tangent, u), to.tangent));
    if (!(upper > c.tolerance))
      continue;
    const auto passes = [&](double theta) {
      const double phi = theta + off_chord;
      return arcLength(chord, phi) + next.length <= needle_length_ + 1e-9 &&
             arcClear(j, next_index, 0.0, chord, phi);
    };
    double lo = c.tolerance;
    if (!passes(lo))
      continue;
    if (passes(upper)) {
      lo = upper;
    } else {
      double hi = upper;
      for (int i = 0; i < kToleranceBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        (passes(mid) ? lo : hi) = mid;
      }
    }
    if (lo > c.tolerance) {
      c.tolerance = lo;
      c.length = arcLength(chord, lo + off_chord) + next.length;
      c.next = static_cast<int>(next_index);
    }
  }
  return c;
}

double HeadingCertificate::planTolerance(std::size_t j) {
  return chain(j).tolerance;
}

std::vector<std::size_t> HeadingCertificate::chainFrom(std::size_t j) {
  std::vector<std::size_t> points;
  for (int at = chain(j).next; at >= 0; at = chain(static_cast<std::size_t>(at)).next)
    points.push_back(static_cast<std::size_t>(at));
  return points;
}

bool HeadingCertificate::entryPasses(std::size_t k, std::size_t j, double offset) {
  const std::vector<FunnelSample>& samples = funnel().samples;
  const FunnelSample& from = samples[k];
  const FunnelSample& to = samples[j];
  const Eigen::Vector3d v = from.centre - to.centre;
  const double cos_turn = std::clamp(from.tangent.dot(to.tangent), -1.0, 1.0);
  const double sin_turn = std::sqrt(std::max(0.0, 1.0 - cos_turn * cos_turn));
  // y's distance from the line (p_j, t_j) is at most b, its distance along it at least a.
  const double b = across(v, to.tangent).norm() + offset;
  const double a = -v.dot(to.tangent) - offset * sin_turn;
  if (!(a > 0.0) || b > a)
    return false;
  // Reach: the arc from y with a heading h within alpha of h_j(y) has radius
  // c / (2 sin phi), phi = angle(h, chord) <= psi + alpha, sin psi = b_y / c, cos psi =
  // a_y / c; it is >= r_min when (a_y - r sin alpha)^2 + (b_y - r cos alpha)^2 >= r^2,
  // which is worst at (a, b) while a >= r sin alpha and b <= r cos alpha.
  const double r = min_radius_;
  const double centre_a = r * std::sin(tolerance_);
  const double centre_b = r * std::cos(tolerance_);
  if (a < centre_a || b > centre_b)
    return false;
  if ((a - centre_a) * (a - centre_a) + (b - centre_b) * (b - centre_b) < r * r)
    return false;
  const double phi = std::atan2(b, a) + tolerance_;
  if (phi > kMaxChordAngle)
    return false;
  const double chord = v.norm() + offset;
  double rest = 0.0;
  if (j + 1 != samples.size()) {
    const Chain& next = chain(j);
    if (next.tolerance < tolerance_)
      return false;  // the arc arrives up to alpha off t_j
    rest = next.length;
  }
  if (arcLength(chord, phi) + rest > needle_length_ + 1e-9)
    return false;
  return arcClear(k, j, offset, chord, phi);
}

int HeadingCertificate::findEntry(std::size_t k, double offset) {
  for (const std::size_t j : candidatesAfter(k))
    if (entryPasses(k, j, offset))
      return static_cast<int>(j);
  return -1;
}

const HeadingCertificate::Disc& HeadingCertificate::disc(std::size_t k) {
  Disc& d = discs_[k];
  if (d.computed)
    return d;
  d.computed = true;
  const LandingCertificate::Disc& base = landing_.disc(k);
  if (base.landing < 0)
    return d;
  double lo = base.offset_mm;
  int found = findEntry(k, lo);
  if (found < 0) {
    double hi = lo;
    lo = 0.0;
    found = findEntry(k, 0.0);
    if (found < 0)
      return d;
    for (int iteration = 0; iteration < kBisections; ++iteration) {
      const double mid = 0.5 * (lo + hi);
      const int at = findEntry(k, mid);
      if (at >= 0) {
        lo = mid;
        found = at;
      } else {
        hi = mid;
      }
    }
  }
  d.offset_mm = lo;
  d.landing = found;
  const FunnelSample& from = funnel().samples[k];
  const FunnelSample& to = funnel().samples[static_cast<std::size_t>(found)];
  const Eigen::Vector3d v = from.centre - to.centre;
  const double cos_turn = std::clamp(from.tangent.dot(to.tangent), -1.0, 1.0);
  d.line_offset = across(v, to.tangent).norm();
  d.axial = -v.dot(to.tangent);
  d.sin_turn = std::sqrt(std::max(0.0, 1.0 - cos_turn * cos_turn));
  d.turn = std::acos(cos_turn);
  return d;
}

double HeadingCertificate::headingSpread(std::size_t k, double offset) {
  const Disc& d = disc(k);
  if (d.landing < 0 || offset > d.offset_mm)
    return kHalfPi;
  const double b = d.line_offset + std::max(0.0, offset);
  const double a = d.axial - std::max(0.0, offset) * d.sin_turn;
  return d.turn + 2.0 * std::atan2(b, a) + tolerance_;
}

Eigen::Vector3d HeadingCertificate::certifiedHeading(std::size_t k, const Eigen::Vector3d& y) {
  const Disc& d = disc(k);
  if (d.landing < 0)
    throw std::logic_error("certifiedHeading: disc has no heading-robust landing");
  const FunnelSample& to = funnel().samples[static_cast<std::size_t>(d.landing)];
  const Eigen::Vector3d chord = (to.centre - y).normalized();
  return arrivalHeading(to.tangent, chord).normalized();
}

Eigen::Vector3d HeadingCertificate::certifiedHeadingNear(const Eigen::Vector3d& point,
                                                         std::size_t& hint) {
  const std::vector<FunnelSample>& samples = funnel().samples;
  hint = locateInFunnel(funnel(), point, hint).sample;
  for (std::size_t step = 0; step < samples.size(); ++step) {
    for (const std::size_t k : {hint + step, hint >= step ? hint - step : hint})
      if (k < samples.size() && disc(k).landing >= 0)
        return certifiedHeading(k, point);
  }
  return samples[hint].tangent;
}

}  // namespace bullseye
