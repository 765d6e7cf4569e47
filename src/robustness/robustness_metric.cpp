#include "robustness/robustness_metric.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bullseye {

Eigen::Vector3d projectOntoInsertionPlane(const Eigen::Vector3d& g, const Eigen::Vector3d& p1,
                                          const Eigen::Vector3d& n1) {
  return g - (g - p1).dot(n1) * n1;
}

namespace {

double projectedSegmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& p1, const Eigen::Vector3d& n1) {
  const Eigen::Vector3d pa = projectOntoInsertionPlane(a, p1, n1);
  const Eigen::Vector3d pb = projectOntoInsertionPlane(b, p1, n1);
  const Eigen::Vector3d ab = pb - pa;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p1 - pa).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (pa + t * ab - p1).norm();
}

struct Piece {
  std::array<Eigen::Vector3d, 3> corners;
  Eigen::Vector3d centroid;
  double enclosing = 0.0;
  double bound = 0.0;  // lower bound of the projected distance of any of its points to p_1
};

Piece makePiece(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& p1, const Eigen::Vector3d& n1) {
  Piece piece{{a, b, c}, (a + b + c) / 3.0, 0.0, 0.0};
  for (const Eigen::Vector3d& corner : piece.corners)
    piece.enclosing = std::max(piece.enclosing, (corner - piece.centroid).norm());
  piece.bound = (projectOntoInsertionPlane(piece.centroid, p1, n1) - p1).norm() - piece.enclosing;
  return piece;
}

// Lowers `best` to the projected distance of the nearest invalid point of the piece
// (conservatively, to refine_to_mm), skipping whatever cannot go below `best`.
struct FrontierRefiner {
  LandingCertificate& certificate;
  const ValidSurfaceOptions& surface_options;
  const RadiusOptions& options;
  const Eigen::Vector3d& p1;
  const Eigen::Vector3d& n1;
  Eigen::Vector3d normal;
  double triangle_area = 0.0;
  std::size_t hint = 0;
  HeadingCertificate* heading = nullptr;

  void refine(const Piece& piece, int depth, double& best) {
    if (piece.bound >= best)
      return;
    const double area = triangle_area * std::pow(0.25, depth);
    const PatchTest test = classifyPatch(certificate, piece.centroid, piece.enclosing, normal, area,
                                         hint, surface_options, heading);
    hint = test.where.sample;
    if (test.valid())
      return;
    if (piece.enclosing <= options.refine_to_mm || depth >= options.max_depth ||
        !(triangle_area > 0.0)) {
      best = std::min(best, piece.bound);
      return;
    }
    const auto& [a, b, c] = piece.corners;
    const Eigen::Vector3d ab = 0.5 * (a + b);
    const Eigen::Vector3d bc = 0.5 * (b + c);
    const Eigen::Vector3d ca = 0.5 * (c + a);
    std::array<Piece, 4> children = {makePiece(a, ab, ca, p1, n1), makePiece(ab, b, bc, p1, n1),
                                     makePiece(ca, bc, c, p1, n1), makePiece(ab, bc, ca, p1, n1)};
    std::sort(children.begin(), children.end(),
              [](const Piece& x, const Piece& y) { return x.bound < y.bound; });
    for (const Piece& child : children)
      refine(child, depth + 1, best);
  }
};

}  // namespace

RobustnessRadius computeRobustnessRadius(const ValidInsertionSurface& valid,
                                         const InsertionSurface& surface,
                                         LandingCertificate& certificate,
                                         const ValidSurfaceOptions& surface_options,
                                         const RadiusOptions& options,
                                         HeadingCertificate* heading) {
  RobustnessRadius result;
  if (valid.valid_triangles.empty()) {
    result.limited_by = RadiusLimit::EmptySurface;
    return result;
  }
  const TriangleMesh& mesh = surface.mesh();
  const Eigen::Vector3d& p1 = valid.insertion_point;
  const Eigen::Vector3d& n1 = valid.insertion_normal;
  double radius = std::numeric_limits<double>::infinity();
  for (const auto& edge : valid.open_edges) {
    const double w =
        projectedSegmentDistance(mesh.vertices[static_cast<std::size_t>(edge[0])],
                                 mesh.vertices[static_cast<std::size_t>(edge[1])], p1, n1);
    if (w < radius) {
      radius = w;
      result.limited_by = RadiusLimit::OpenEdge;
      result.limiting_triangle = -1;
    }
  }
  // Rejected triangles, nearest first bound first, each refined while it can lower R.
  std::vector<std::pair<Piece, int>> frontier;
  frontier.reserve(valid.rejected_triangles.size());
  for (int triangle : valid.rejected_triangles) {
    const auto t = static_cast<std::size_t>(triangle);
    frontier.emplace_back(
        makePiece(mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2), p1, n1), triangle);
  }
  std::sort(frontier.begin(), frontier.end(), [](const auto& x, const auto& y) {
    return x.first.bound < y.first.bound || (x.first.bound == y.first.bound && x.second < y.second);
  });
  const Funnel& funnel = certificate.funnel();
  const std::size_t start_disc =
      static_cast<std::size_t>(&funnel.atInsertion() - funnel.samples.data());
  for (const auto& [piece, triangle] : frontier) {
    if (piece.bound >= radius)
      break;
    FrontierRefiner refiner{certificate,
                            surface_options,
                            options,
                            p1,
                            n1,
                            surface.normal(triangle),
                            mesh.area(static_cast<std::size_t>(triangle)),
                            start_disc,
                            heading};
    double best = radius;
    refiner.refine(piece, 0, best);
    if (best < radius) {
      radius = best;
      result.limited_by = RadiusLimit::RejectedTriangle;
      result.limiting_triangle = triangle;
    }
  }
  if (result.limited_by == RadiusLimit::None) {
    double extent = 0.0;
    for (int triangle : valid.valid_triangles) {
      const auto t = static_cast<std::size_t>(triangle);
      extent = std::max(extent, (projectOntoInsertionPlane(mesh.centroid(t), p1, n1) - p1).norm() +
                                    mesh.enclosingRadius(t));
    }
    result.limited_by = RadiusLimit::WholeComponentValid;
    radius = extent;
  }
  result.radius_mm = std::max(0.0, radius);
  return result;
}

}  // namespace bullseye
