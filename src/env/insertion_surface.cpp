#include "env/insertion_surface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "env/triangle_primitives.hpp"

namespace bullseye {

namespace {

constexpr int kLeafSize = 4;
// Median splits keep the tree balanced: depth <= log2(2^31 / kLeafSize) + 1 < 64.
constexpr int kMaxDepth = 64;

void requireFinite(const Eigen::Vector3d& v, const char* what) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string(what) + " (" + std::to_string(v.x()) + ", " +
                                std::to_string(v.y()) + ", " + std::to_string(v.z()) +
                                ") is not finite");
  }
}

double squaredDistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi) {
  double total = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double outside = std::max({lo[a] - p[a], 0.0, p[a] - hi[a]});
    total += outside * outside;
  }
  return total;
}

}  // namespace

// A bounding-volume hierarchy over the triangles: AABB nodes in one flat array in
// depth-first order (a node's left child follows it), built by median splits of the
// triangle centroids along the longest axis of their bounds.
struct InsertionSurface::Bvh {
  struct Node {
    Eigen::Vector3d lo;
    Eigen::Vector3d hi;
    int first = 0;  // leaf: first slot; inner node: index of the right child
    int count = 0;  // leaf: number of triangles (> 0); inner node: 0
  };
  std::vector<Node> nodes;
  std::vector<int> triangle_of_slot;
  std::vector<std::array<Eigen::Vector3d, 3>> corners;  // per slot, for locality
  Eigen::Vector3d lo;                                   // bounds of the whole surface, unpadded
  Eigen::Vector3d hi;

  explicit Bvh(const TriangleMesh& mesh) {
    const int count = static_cast<int>(mesh.triangleCount());
    std::vector<Eigen::Vector3d> centroids(mesh.triangleCount());
    lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      centroids[t] = mesh.centroid(t);
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(mesh.corner(t, k));
        hi = hi.cwiseMax(mesh.corner(t, k));
      }
    }
    // Boxes grow by a margin far above rounding so that the slab test never drops a
    // triangle lying exactly in a box face.
    padding_ = 1e-9 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
    triangle_of_slot.resize(mesh.triangleCount());
    for (int t = 0; t < count; ++t)
      triangle_of_slot[static_cast<std::size_t>(t)] = t;
    nodes.reserve(2 * mesh.triangleCount() / kLeafSize + 1);
    build(mesh, centroids, 0, count);
    corners.resize(mesh.triangleCount());
    for (std::size_t s = 0; s < corners.size(); ++s) {
      const auto t = static_cast<std::size_t>(triangle_of_slot[s]);
      corners[s] = {mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)};
    }
  }

 private:
  double padding_ = 0.0;

  int build(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& centroids, int begin,
            int end) {
    const int index = static_cast<int>(nodes.size());
    nodes.emplace_back();
    Eigen::Vector3d box_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d box_hi = -box_lo;
    Eigen::Vector3d centre_lo = box_lo;
    Eigen::Vector3d centre_hi = box_hi;
    for (int s = begin; s < end; ++s) {
      const auto t = static_cast<std::size_t>(triangle_of_slot[static_cast<std::size_t>(s)]);
      for (int k = 0; k < 3; ++k) {
        box_lo = box_lo.cwiseMin(mesh.corner(t, k));
        box_hi = box_hi.cwiseMax(mesh.corner(t, k));
      }
      centre_lo = centre_lo.cwiseMin(centroids[t]);
      centre_hi = centre_hi.cwiseMax(centroids[t]);
    }
    nodes[static_cast<std::size_t>(index)].lo = box_lo.array() - padding_;
    nodes[static_cast<std::size_t>(index)].hi = box_hi.array() + padding_;
    if (end - begin <= kLeafSize) {
      nodes[static_cast<std::size_t>(index)].first = begin;
      nodes[static_cast<std::size_t>(index)].count = end - begin;
      return index;
    }
    int axis = 0;
    (centre_hi - centre_lo).maxCoeff(&axis);
    const int middle = begin + (end - begin) / 2;
    // Ties broken by triangle index: the tree, and so every query, is reproducible.
    std::nth_element(triangle_of_slot.begin() + begin, triangle_of_slot.begin() + middle,
                     triangle_of_slot.begin() + end, [&](int x, int y) {
                       const double cx = centroids[static_cast<std::size_t>(x)][axis];
                       const double cy = centroids[static_cast<std::size_t>(y)][axis];
                       return cx < cy || (cx == cy && x < y);
                     });
    build(mesh, centroids, begin, middle);
    const int right = build(mesh, centroids, middle, end);
    nodes[static_cast<std::size_t>(index)].first = right;
    return index;
  }
};

InsertionSurface::InsertionSurface(TriangleMesh mesh) : mesh_(std::move(mesh)) {
  if (mesh_.triangles.empty()) {
    throw std::invalid_argument("insertion surface mesh has no triangles (" +
                                std::to_string(mesh_.vertices.size()) + " vertices)");
  }
  mesh_.validate();
  if (!(mesh_.totalArea() > 0.0)) {
    throw std::invalid_argument("insertion surface mesh has zero area: all " +
                                std::to_string(mesh_.triangleCount()) +
                                " triangles are degenerate");
  }
  normals_.reserve(mesh_.triangleCount());
  for (std::size_t t = 0; t < mesh_.triangleCount(); ++t)
    normals_.push_back(mesh_.normal(t));
  adjacency_ = std::make_unique<MeshAdjacency>(mesh_);
  bvh_ = std::make_unique<Bvh>(mesh_);
}

InsertionSurface::~InsertionSurface() = default;
InsertionSurface::InsertionSurface(InsertionSurface&&) noexcept = default;
InsertionSurface& InsertionSurface::operator=(InsertionSurface&&) noexcept = default;

double InsertionSurface::lumenWidth(const Eigen::Vector3d& wall_point, double max_mm) const {
  const ClosestPoint on_wall = closestPoint(wall_point);
  const Eigen::Vector3d inward = -normal(on_wall.triangle);
  // Start just inside the lumen, so the ray does not hit the wall it leaves.
  constexpr double kLeave = 1e-6;
  const auto hit = firstHit(on_wall.point + kLeave * inward, on_wall.point + max_mm * inward);
  return hit ? (hit->point - on_wall.point).norm() : std::numeric_limits<double>::infinity();
}

std::optional<InsertionSurface::SegmentHit> InsertionSurface::firstHit(
    const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  requireFinite(a, "segment start");
  requireFinite(b, "segment end");
  const Eigen::Vector3d direction = b - a;
  const Eigen::Vector3d inverse = direction.cwiseInverse();
  double best_t = std::numeric_limits<double>::infinity();
  int best_slot = -1;
  int best_triangle = std::numeric_limits<int>::max();

  int stack[kMaxDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Bvh::Node& node = bvh_->nodes[static_cast<std::size_t>(stack[--top])];
    // Slab test on [0, min(1, best_t)]; a NaN (segment start exactly on a face of a
    // flat axis) fails no comparison, so the test errs toward visiting the node.
    double enter = 0.0;
    double exit = std::min(1.0, best_t);
    for (int axis = 0; axis < 3; ++axis) {
      double t0 = (node.lo[axis] - a[axis]) * inverse[axis];
      double t1 = (node.hi[axis] - a[axis]) * inverse[axis];
      if (t0 > t1)
        std::swap(t0, t1);
      if (t0 > enter)
        enter = t0;
      if (t1 < exit)
        exit = t1;
    }
    if (enter > exit)
      continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = static_cast<int>(&node - bvh_->nodes.data()) + 1;
      continue;
    }
    for (int s = node.first; s < node.first + node.count; ++s) {
      const auto& c = bvh_->corners[static_cast<std::size_t>(s)];
      const std::optional<double> t = segmentTriangleHit(a, direction, c[0], c[1], c[2]);
      if (!t)
        continue;
      const int triangle = bvh_->triangle_of_slot[static_cast<std::size_t>(s)];
      if (*t < best_t || (*t == best_t && triangle < best_triangle)) {
        best_t = *t;
        best_slot = s;
        best_triangle = triangle;
      }
    }
  }
  if (best_slot < 0)
    return std::nullopt;
  SegmentHit hit;
  hit.triangle = best_triangle;
  hit.t = best_t;
  hit.point = a + best_t * direction;
  return hit;
}

InsertionSurface::ClosestPoint InsertionSurface::closestPoint(const Eigen::Vector3d& p) const {
  requireFinite(p, "query point");
  double best_distance2 = std::numeric_limits<double>::infinity();
  ClosestPoint best;
  best.triangle = std::numeric_limits<int>::max();

  // Each entry carries its box's squared distance, computed once when pushed.
  struct Pending {
    int node;
    double distance2;
  };
  Pending stack[kMaxDepth];
  int top = 0;
  stack[top++] = {0, squaredDistanceToBox(p, bvh_->nodes[0].lo, bvh_->nodes[0].hi)};
  while (top > 0) {
    const Pending pending = stack[--top];
    // Only strictly farther boxes are pruned: an equally near triangle with a lower
    // index must still be seen for the tie-break.
    if (pending.distance2 > best_distance2)
      continue;
    const int index = pending.node;
    const Bvh::Node& node = bvh_->nodes[static_cast<std::size_t>(index)];
    if (node.count == 0) {
      // Nearer child on top of the stack, so the bound tightens early.
      const int left = index + 1;
      const int right = node.first;
      const auto& l = bvh_->nodes[static_cast<std::size_t>(left)];
      const auto& r = bvh_->nodes[static_cast<std::size_t>(right)];
      const Pending near_left{left, squaredDistanceToBox(p, l.lo, l.hi)};
      const Pending near_right{right, squaredDistanceToBox(p, r.lo, r.hi)};
      const bool left_nearer = near_left.distance2 <= near_right.distance2;
      const Pending& nearer = left_nearer ? near_left : near_right;
      const Pending& farther = left_nearer ? near_right : near_left;
      if (farther.distance2 <= best_distance2)
        stack[top++] = farther;
      if (nearer.distance2 <= best_distance2)
        stack[top++] = nearer;
      continue;
    }
    for (int s = node.first; s < node.first + node.count; ++s) {
      const auto& c = bvh_->corners[static_cast<std::size_t>(s)];
      const Eigen::Vector3d q = closestPointOnTriangle(p, c[0], c[1], c[2]);
      const double d2 = (q - p).squaredNorm();
      const int triangle = bvh_->triangle_of_slot[static_cast<std::size_t>(s)];
      if (d2 < best_distance2 || (d2 == best_distance2 && triangle < best.triangle)) {
        best_distance2 = d2;
        best.triangle = triangle;
        best.point = q;
      }
    }
  }
  best.distance = std::sqrt(best_distance2);
  return best;
}

std::vector<int> InsertionSurface::trianglesWithin(const Eigen::Vector3d& p, double radius) const {
  requireFinite(p, "query point");
  if (!(radius >= 0.0) || !std::isfinite(radius)) {
    throw std::invalid_argument("search radius must be finite and >= 0 mm, got " +
                                std::to_string(radius));
  }
  const double radius2 = radius * radius;
  std::vector<int> found;
  int stack[kMaxDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int index = stack[--top];
    const Bvh::Node& node = bvh_->nodes[static_cast<std::size_t>(index)];
    if (squaredDistanceToBox(p, node.lo, node.hi) > radius2)
      continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = index + 1;
      continue;
    }
    for (int s = node.first; s < node.first + node.count; ++s) {
      const auto& c = bvh_->corners[static_cast<std::size_t>(s)];
      // A ball is convex: with all three corners inside, so is the whole triangle.
      const bool corners_inside = (c[0] - p).squaredNorm() <= radius2 &&
                                  (c[1] - p).squaredNorm() <= radius2 &&
                                  (c[2] - p).squaredNorm() <= radius2;
      if (corners_inside ||
          (closestPointOnTriangle(p, c[0], c[1], c[2]) - p).squaredNorm() <= radius2) {
        found.push_back(bvh_->triangle_of_slot[static_cast<std::size_t>(s)]);
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

Eigen::Vector3d InsertionSurface::boundsMin() const {
  return bvh_->lo;
}
Eigen::Vector3d InsertionSurface::boundsMax() const {
  return bvh_->hi;
}

}  // namespace bullseye
