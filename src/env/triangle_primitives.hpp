#pragma once

#include <algorithm>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bullseye {

// Exact point/segment-vs-triangle primitives behind InsertionSurface's BVH queries.

// Parameter t in [0, 1] where segment a -> a + direction crosses triangle (v0, v1, v2)
// (Möller–Trumbore, edges and corners included), or none. A segment parallel to the
// triangle's plane and a zero-area triangle never hit.
inline std::optional<double> segmentTriangleHit(const Eigen::Vector3d& a,
                                                const Eigen::Vector3d& direction,
                                                const Eigen::Vector3d& v0,
                                                const Eigen::Vector3d& v1,
                                                const Eigen::Vector3d& v2) {
  const Eigen::Vector3d e1 = v1 - v0;
  const Eigen::Vector3d e2 = v2 - v0;
  const Eigen::Vector3d p = direction.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0)
    return std::nullopt;
  const double inverse = 1.0 / det;
  const Eigen::Vector3d s = a - v0;
  const double u = s.dot(p) * inverse;
  if (!(u >= 0.0 && u <= 1.0))
    return std::nullopt;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = direction.dot(q) * inverse;
  if (!(v >= 0.0 && u + v <= 1.0))
    return std::nullopt;
  const double t = e2.dot(q) * inverse;
  if (!(t >= 0.0 && t <= 1.0))
    return std::nullopt;
  return t;
}

// The point of segment [a, b] closest to p (a when the segment has zero length).
inline Eigen::Vector3d closestPointOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 == 0.0)
    return a;
  const double t = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + t * ab;
}

// The point of triangle (a, b, c) closest to p, by the Voronoi regions of its
// corners, edges and face (Ericson, Real-Time Collision Detection, 5.1.5). A
// (near-)degenerate triangle is treated as its three edges, whose formulas need no
// division by its area.
inline Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  if (ab.cross(ac).squaredNorm() <= 1e-20 * ab.squaredNorm() * ac.squaredNorm()) {
    const Eigen::Vector3d candidates[3] = {closestPointOnSegment(p, a, b),
                                           closestPointOnSegment(p, b, c),
                                           closestPointOnSegment(p, c, a)};
    const Eigen::Vector3d* best = &candidates[0];
    for (const Eigen::Vector3d& candidate : candidates) {
      if ((candidate - p).squaredNorm() < (*best - p).squaredNorm())
        best = &candidate;
    }
    return *best;
  }
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0)
    return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3)
    return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6)
    return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denominator = 1.0 / (va + vb + vc);
  return a + ab * (vb * denominator) + ac * (vc * denominator);
}

}  // namespace bullseye
