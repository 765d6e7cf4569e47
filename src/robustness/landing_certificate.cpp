#include "robustness/landing_certificate.hpp"

#include <algorithm>
#include <cmath>

namespace bullseye {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
constexpr double kArcOverChord = 1.111;  // pi/4 / sin(pi/4): a turn of at most 90 degrees
constexpr int kBisections = 10;
constexpr int kLandingTries = 24;  // horn-feasible landings tried, every other disc

Eigen::Vector3d across(const Eigen::Vector3d& v, const Eigen::Vector3d& unit) {
  return v - v.dot(unit) * unit;
}

}  // namespace

LandingCertificate::LandingCertificate(const Funnel& funnel)
    : funnel_(funnel),
      collision_distance_(funnel.collision_distance_mm),
      needle_length_(funnel.needle_length_mm),
      min_radius_(funnel.min_radius_mm),
      discs_(funnel.samples.size()) {}

LandingCertificate::Landing LandingCertificate::tryLanding(std::size_t k, std::size_t j,
                                                           double offset) const {
  Landing result;
  const FunnelSample& from = funnel_.samples[k];
  const FunnelSample& to = funnel_.samples[j];
  const Eigen::Vector3d v = from.centre - to.centre;
  const double q = across(v, from.tangent).norm();
  const double b0 = across(v, to.tangent).norm();
  const double b = b0 + offset;
  // Reach: radius >= r_min.
  if (v.squaredNorm() + offset * offset - 2.0 * offset * q < 2.0 * min_radius_ * b)
    return result;
  // Turning at most 90 degrees.
  const double cos_turn = std::clamp(from.tangent.dot(to.tangent), -1.0, 1.0);
  const double sin_turn = std::sqrt(std::max(0.0, 1.0 - cos_turn * cos_turn));
  const double a = -v.dot(to.tangent) - offset * sin_turn;
  if (!(a > 0.0) || b > a)
    return result;
  // Length.
  const double chord = v.norm() + offset;
  const double total = funnel_.samples.back().arc_length;
  if (kArcOverChord * chord + (total - to.arc_length) > needle_length_ + 1e-9)
    return result;
  // Clear, disc by disc from k to j.
  const double tilt_to_line = 2.0 * std::atan2(b, a);
  const double slope = 1.0 / std::cos(tilt_to_line);
  for (std::size_t i = k; i <= j; ++i) {
    const FunnelSample& disc = funnel_.samples[i];
    const Eigen::Vector3d w = disc.centre - to.centre;
    const double axial = std::max(0.0, -w.dot(to.tangent));
    const double dev = across(w, to.tangent).norm();
    const double horn = axial < min_radius_
                            ? min_radius_ - std::sqrt(min_radius_ * min_radius_ - axial * axial)
                            : b;
    double spacing = 0.0;
    if (i > 0)
      spacing = std::max(spacing, disc.arc_length - funnel_.samples[i - 1].arc_length);
    if (i + 1 < funnel_.samples.size())
      spacing = std::max(spacing, funnel_.samples[i + 1].arc_length - disc.arc_length);
    const double reach = std::min(b, horn) + dev + 0.5 * spacing * slope;
    if (reach + collision_distance_ > disc.clearance)
      return result;
  }
  result.ok = true;
  result.tilt = tilt_to_line + std::acos(cos_turn);
  return result;
}

bool LandingCertificate::reaches(std::size_t k, std::size_t j, double offset) const {
  const Eigen::Vector3d v = funnel_.samples[k].centre - funnel_.samples[j].centre;
  const double b = across(v, funnel_.samples[j].tangent).norm() + offset;
  const double q = across(v, funnel_.samples[k].tangent).norm();
  return v.squaredNorm() + offset * offset - 2.0 * offset * q >= 2.0 * min_radius_ * b;
}

int LandingCertificate::findLanding(std::size_t k, double offset) const {
  const std::size_t n = funnel_.samples.size();
  // Skip ahead to about where a straight plan would land (sqrt(2 r offset) on), then
  // back while the reach still holds: the first landing that reaches.
  const double ahead = 0.8 * std::sqrt(std::max(0.0, 2.0 * min_radius_ * offset - offset * offset));
  std::size_t j = k + 1;
  while (j + 1 < n && funnel_.samples[j].arc_length - funnel_.samples[k].arc_length < ahead)
    ++j;
  while (j > k + 1 && reaches(k, j - 1, offset))
    --j;
  int tried = 0;
  for (; j < n; ++j) {
    if (!reaches(k, j, offset))
      continue;
    if (tryLanding(k, j, offset).ok)
      return static_cast<int>(j);
    if (++tried >= kLandingTries)
      break;
    ++j;  // further landings are flatter: try every other disc
  }
  return -1;
}

const LandingCertificate::Disc& LandingCertificate::disc(std::size_t k) {
  Disc& d = discs_[k];
  if (d.computed)
    return d;
  d.computed = true;
  const double cap = funnel_.samples[k].radius;
  int landing = findLanding(k, cap);
  if (landing >= 0) {
    d.offset_mm = cap;
    d.landing = landing;
    describeLanding(d, k);
    return d;
  }
  // The offsets that land: an interval from 0 (the plan itself, if clear) up.
  double lo = 0.0;
  double hi = cap;
  int lo_landing = findLanding(k, 0.0);
  if (lo_landing < 0)
    return d;  // not even the centre: nothing certified here
  for (int iteration = 0; iteration < kBisections; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    const int at = findLanding(k, mid);
    if (at >= 0) {
      lo = mid;
      lo_landing = at;
    } else {
      hi = mid;
    }
  }
  d.offset_mm = lo;
  d.landing = lo_landing;
  describeLanding(d, k);
  return d;
}

void LandingCertificate::describeLanding(Disc& d, std::size_t k) const {
  if (d.landing < 0)
    return;
  const FunnelSample& from = funnel_.samples[k];
  const FunnelSample& to = funnel_.samples[static_cast<std::size_t>(d.landing)];
  const Eigen::Vector3d v = from.centre - to.centre;
  const double cos_turn = std::clamp(from.tangent.dot(to.tangent), -1.0, 1.0);
  d.line_offset = across(v, to.tangent).norm();
  d.axial = -v.dot(to.tangent);
  d.sin_turn = std::sqrt(std::max(0.0, 1.0 - cos_turn * cos_turn));
  d.turn = std::acos(cos_turn);
}

double LandingCertificate::tiltBound(std::size_t k, double offset) {
  const Disc& d = disc(k);
  if (d.landing < 0 || offset > d.offset_mm)
    return kHalfPi;
  // As tryLanding's: the landing of the certified offset serves every smaller one.
  const double b = d.line_offset + std::max(0.0, offset);
  const double a = d.axial - std::max(0.0, offset) * d.sin_turn;
  return 2.0 * std::atan2(b, a) + d.turn;
}

}  // namespace bullseye
