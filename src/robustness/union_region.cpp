#include "robustness/union_region.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bullseye {

namespace {

ValidInsertionSurface startAt(const InsertionSurface& surface, const Eigen::Vector3d& centre) {
  ValidInsertionSurface start;
  start.insertion_point = centre;
  const InsertionSurface::ClosestPoint closest = surface.closestPoint(centre);
  start.start_triangle = closest.triangle;
  start.start_offset_mm = closest.distance;
  if (closest.triangle >= 0)
    start.insertion_normal = surface.normal(closest.triangle);
  return start;
}

// A member's own U with every piece named as that member.
ValidInsertionSurface namedAs(const ValidInsertionSurface& own, int member) {
  ValidInsertionSurface named = own;
  named.triangle_members.assign(named.valid_triangles.size(), member);
  for (SurfacePiece& piece : named.valid_pieces)
    piece.member = member;
  return named;
}

}  // namespace

UnionRegion unionRegionAbout(const std::vector<RegionMember>& members,
                             const InsertionSurface& surface, const Eigen::Vector3d& centre,
                             int centre_member, const ValidSurfaceOptions& options) {
  if (members.empty())
    throw std::invalid_argument("a union region needs at least one member plan");
  std::vector<WallCertifier> certifiers;
  certifiers.reserve(members.size());
  for (const RegionMember& member : members)
    certifiers.push_back(member.certifier);
  UnionRegion region;
  region.centre_member = centre_member;
  region.surface = searchCertifiedWall(certifiers, surface, startAt(surface, centre), options);
  region.radius = computeRobustnessRadius(region.surface, surface);
  if (centre_member >= 0) {
    const RegionMember& own = members.at(static_cast<std::size_t>(centre_member));
    if (own.surface != nullptr && own.radius_mm > region.radius.radius_mm) {
      region.surface = namedAs(*own.surface, centre_member);
      // Its R, not its U's own frontier: R(alpha) is also bounded by R(alpha') below.
      region.radius = computeRobustnessRadius(region.surface, surface);
      region.radius.radius_mm = own.radius_mm;
      region.member_own = true;
    }
  }
  return region;
}

UnionRegion mostRobustUnionRegion(const std::vector<RegionMember>& members,
                                  const InsertionSurface& surface, int centres,
                                  const ValidSurfaceOptions& options) {
  if (members.empty())
    throw std::invalid_argument("a union region needs at least one member plan");
  UnionRegion best;
  const int count = std::clamp(centres, 1, static_cast<int>(members.size()));
  for (int m = 0; m < count; ++m) {
    const RegionMember& member = members[static_cast<std::size_t>(m)];
    if (member.surface == nullptr || member.surface->start_triangle < 0)
      continue;
    UnionRegion candidate =
        unionRegionAbout(members, surface, member.surface->insertion_point, m, options);
    if (best.centre_member < 0 || candidate.radius.radius_mm > best.radius.radius_mm)
      best = std::move(candidate);
  }
  return best;
}

namespace {

bool pieceHolds(const SurfacePiece& piece, const Eigen::Vector3d& point) {
  const auto& [a, b, c] = piece.corners;
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d n = ab.cross(ac);
  const double twice_area = n.norm();
  if (!(twice_area > 0.0))
    return false;
  const Eigen::Vector3d unit = n / twice_area;
  const Eigen::Vector3d ap = point - a;
  if (std::abs(ap.dot(unit)) > 1e-9)
    return false;
  const double v = ap.cross(ac).dot(unit) / twice_area;
  const double w = ab.cross(ap).dot(unit) / twice_area;
  constexpr double kSlack = -1e-9;
  return v >= kSlack && w >= kSlack && 1.0 - v - w >= kSlack;
}

}  // namespace

int namedMember(const ValidInsertionSurface& region, int triangle, const Eigen::Vector3d& point) {
  for (std::size_t i = 0; i < region.valid_triangles.size(); ++i)
    if (region.valid_triangles[i] == triangle)
      return i < region.triangle_members.size() ? region.triangle_members[i] : 0;
  for (const SurfacePiece& piece : region.valid_pieces)
    if (piece.triangle == triangle && pieceHolds(piece, point))
      return piece.member;
  return -1;
}

std::vector<int> membersUsed(const ValidInsertionSurface& region) {
  std::vector<int> used(region.triangle_members.begin(), region.triangle_members.end());
  for (const SurfacePiece& piece : region.valid_pieces)
    used.push_back(piece.member);
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  return used;
}

}  // namespace bullseye
