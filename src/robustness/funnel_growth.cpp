#include "robustness/funnel_growth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/angles.hpp"

namespace bullseye {

namespace {

struct Vec2 {
  double a = 0.0;  // along the forward tangent at the downstream cross-section
  double b = 0.0;  // toward the centre of the nominal bend (the slow side)
};

Vec2 operator-(Vec2 x, Vec2 y) {
  return {x.a - y.a, x.b - y.b};
}
Vec2 operator+(Vec2 x, Vec2 y) {
  return {x.a + y.a, x.b + y.b};
}
Vec2 operator*(double k, Vec2 x) {
  return {k * x.a, k * x.b};
}
double dot(Vec2 x, Vec2 y) {
  return x.a * y.a + x.b * y.b;
}
double cross(Vec2 x, Vec2 y) {
  return x.a * y.b - x.b * y.a;
}
Vec2 rotateCounterClockwise90(Vec2 x) {
  return {-x.b, x.a};
}

}  // namespace

FunnelState growFunnelBackward(const FunnelState& downstream, double curvature, double step,
                               double min_radius) {
  if (step <= 0.0)
    return downstream;
  // Frame of the bending plane at the downstream cross-section: the plan point is the
  // origin, its forward tangent +a, the bend (toward the nominal centre) +b.
  const double k = std::max(0.0, curvature);

  // The upstream plan point and its unit normal toward the bend centre.
  Vec2 plan_point;
  Vec2 plan_normal;
  Vec2 plan_tangent;
  if (k > 0.0) {
    const double angle = k * step;
    plan_point = {-std::sin(angle) / k, (1.0 - std::cos(angle)) / k};
    plan_normal = {std::sin(angle), std::cos(angle)};
    plan_tangent = {std::cos(angle), -std::sin(angle)};
  } else {
    plan_point = {-step, 0.0};
    plan_normal = {0.0, 1.0};
    plan_tangent = {1.0, 0.0};
  }

  // Boundary point and its forward tangent, turned by beta toward the plan (-b).
  const Vec2 boundary{0.0, downstream.radius};
  const Vec2 boundary_tangent{std::cos(downstream.beta), -std::sin(downstream.beta)};
  // Going forward the boundary arc bends toward +b with radius r_min.
  const Vec2 centre = boundary + min_radius * rotateCounterClockwise90(boundary_tangent);

  // Intersect the circle |x - centre| = r_min with the line plan_point + t * plan_normal;
  // the near root continues the boundary from the downstream disc.
  const Vec2 w = plan_point - centre;
  const double half_b = dot(w, plan_normal);
  const double discriminant = half_b * half_b - dot(w, w) + min_radius * min_radius;
  if (discriminant < 0.0)
    return downstream;
  const double t = -half_b - std::sqrt(discriminant);
  if (!(t >= 0.0))
    return downstream;  // the circle would cross to the outside: stop growing

  const Vec2 upstream_boundary = plan_point + t * plan_normal;
  const Vec2 radial = (1.0 / min_radius) * (upstream_boundary - centre);
  const Vec2 tangent = rotateCounterClockwise90(radial);
  // Clockwise angle from the plan tangent to the boundary tangent.
  const double beta = std::atan2(-cross(plan_tangent, tangent), dot(plan_tangent, tangent));
  if (!(beta >= 0.0) || beta >= 0.5 * kPi)
    return downstream;
  return {t, beta};
}

double landingTilt(double offset, double signed_curvature, double min_radius) {
  const double d = std::max(0.0, offset);
  const double k = signed_curvature;
  if (k > 0.0 && d > 2.0 * (1.0 / k - min_radius) + 1e-12)
    return std::numeric_limits<double>::quiet_NaN();
  const double denominator = 2.0 * min_radius * (1.0 - k * d);
  const double cosine = (2.0 * (min_radius - d) + k * d * d) / denominator;
  if (!(cosine > 0.0))
    return 0.5 * kPi;
  return std::acos(std::min(1.0, cosine));
}

double straightFunnelRadius(double s, double min_radius) {
  const double clamped = std::min(std::abs(s), min_radius);
  return min_radius - std::sqrt(min_radius * min_radius - clamped * clamped);
}

}  // namespace bullseye
