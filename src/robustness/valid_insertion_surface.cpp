#include "robustness/valid_insertion_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>
#include <stdexcept>

#include "geometry/angles.hpp"
#include "robustness/insertion_plane.hpp"

namespace bullseye {

namespace {

double squaredDistanceToSample(const Funnel& funnel, std::size_t i, const Eigen::Vector3d& p) {
  return (funnel.samples[i].centre - p).squaredNorm();
}

}  // namespace

FunnelLocation locateInFunnel(const Funnel& funnel, const Eigen::Vector3d& point,
                              std::size_t hint) {
  const std::size_t n = funnel.samples.size();
  std::size_t best = std::min(hint, n - 1);
  double best_d2 = squaredDistanceToSample(funnel, best, point);
  // Local descent: discs are half a voxel apart on a curve of radius >= r_min, so the
  // distance to a point a few mm away has a single minimum near it.
  for (bool moved = true; moved;) {
    moved = false;
    for (const std::size_t candidate :
         {best > 0 ? best - 1 : best, best + 1 < n ? best + 1 : best}) {
      const double d2 = squaredDistanceToSample(funnel, candidate, point);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = candidate;
        moved = true;
      }
    }
  }
  // Refine on the segment to the better neighbour: the point's foot on the centreline.
  const FunnelSample& s = funnel.samples[best];
  const double along = (point - s.centre).dot(s.tangent);
  std::size_t other = best;
  if (along > 0.0 && best + 1 < n)
    other = best + 1;
  if (along < 0.0 && best > 0)
    other = best - 1;
  FunnelLocation where;
  where.sample = best;
  where.radius_mm = std::min(s.radius, funnel.samples[other].radius);
  if (other == best) {
    // At an end of the funnel: inside only if the point is in the end disc's plane
    // or on the funnel's side of it.
    const bool beyond = (best == 0 && along < -1e-9) || (best + 1 == n && along > 1e-9);
    where.inside_length = !beyond;
    where.offset_mm = std::sqrt(best_d2);
    return where;
  }
  const Eigen::Vector3d a = s.centre;
  const Eigen::Vector3d b = funnel.samples[other].centre;
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  where.offset_mm = (point - (a + t * ab)).norm();
  where.inside_length = true;
  return where;
}

PatchTest classifyPatch(LandingCertificate& certificate, const Eigen::Vector3d& centroid,
                        double enclosing_radius, const Eigen::Vector3d& normal, double area,
                        std::size_t hint, const ValidSurfaceOptions& options,
                        HeadingCertificate* heading, int triangle) {
  const Funnel& funnel = certificate.funnel();
  PatchTest test;
  test.where = locateInFunnel(funnel, centroid, hint);
  const double farthest = test.where.offset_mm + enclosing_radius;
  if (!test.where.inside_length)
    return test;
  // The discs whose slabs the patch can reach: a point y lies in slab k (from disc k's
  // plane to disc k + 1's) when its signed distance (y - c_k) . t_k from plane k is
  // >= 0 and that from plane k + 1 is < 0, and over the patch each varies by at most
  // r_t about the centroid's. So the range runs from the last plane the patch lies
  // wholly ahead of to the first it lies wholly behind, found by scanning from the
  // centroid's nearest disc. Nothing else widens it: a patch's range then holds the
  // range of every point of it, so a patch that passes passes at each of its points.
  const std::size_t centre = test.where.sample;
  const std::size_t count = funnel.samples.size();
  const auto fromPlane = [&](std::size_t k) {
    return (centroid - funnel.samples[k].centre).dot(funnel.samples[k].tangent);
  };
  std::size_t first = centre;
  if (fromPlane(first) >= enclosing_radius) {
    while (first + 1 < count && fromPlane(first + 1) >= enclosing_radius)
      ++first;
  } else {
    while (first > 0 && fromPlane(first) < enclosing_radius)
      --first;
    if (fromPlane(first) < enclosing_radius)
      return test;  // it reaches behind the first disc's plane: outside the funnel
  }
  std::size_t last = centre;
  if (fromPlane(last) < -enclosing_radius) {
    while (last > first + 1 && fromPlane(last - 1) < -enclosing_radius)
      --last;
  } else {
    while (last + 1 < count && fromPlane(last) >= -enclosing_radius)
      ++last;
    // A patch reaching past the last disc's plane has points outside the funnel; a
    // point on it is on the last disc.
    if (fromPlane(last) >= -enclosing_radius && enclosing_radius > 0.0)
      return test;
  }
  const double max_angle = degreesToRadians(options.insertion.max_insertion_angle_deg) + 1e-12;
  const double nominal_angle = degreesToRadians(options.insertion.normalConeDeg()) + 1e-12;
  // About the scope: the aiming cone is about the triangle's scope axis instead.
  const bool about_scope = options.insertion.aboutScope();
  const Eigen::Vector3d axis = options.insertion.aimingAxis(triangle, normal);
  const double aiming_angle = degreesToRadians(options.insertion.aiming_max_angle_deg) + 1e-12;
  // The offset grows by at most r_t^2 / r_min between neighbouring discs' planes.
  const double offset = farthest + enclosing_radius * enclosing_radius / funnel.min_radius_mm;
  test.inside = true;
  bool faces = area > 0.0 && (!about_scope || axis.squaredNorm() > 0.0);
  const auto angleTo = [](const Eigen::Vector3d& direction, const Eigen::Vector3d& tangent) {
    return std::acos(std::clamp(direction.normalized().dot(tangent), -1.0, 1.0));
  };
  for (std::size_t k = first; k <= last; ++k) {
    // Within the funnel at every disc of the range (so at both discs about each point's
    // foot), and points of the patch between disc k's plane and the next one's are reached by
    // the certificate arcs of disc k's points, which drift across the plan by at most
    // `drift` on the way (docs/funnel.md section 3, "Between disc planes"): they are
    // certified up to disc k's offset less it, and enter turned by up to `turn` more.
    // With a heading error the arcs are those of the perturbed headings, tilted up to
    // the heading certificate's spread: they drift by `heading_drift`.
    double drift = 0.0;
    double turn = 0.0;
    double heading_drift = 0.0;
    double heading_turn = 0.0;
    if (k < last) {
      const double gap = funnel.samples[k + 1].arc_length - funnel.samples[k].arc_length;
      const auto across = [&](double widest, double& turned) {
        const double cosine = std::cos(widest);
        if (!(cosine > 0.0))
          return std::numeric_limits<double>::infinity();
        turned = gap / (funnel.min_radius_mm * cosine);
        const double steepest = widest + turned;
        if (!(steepest < 0.5 * kPi))
          return std::numeric_limits<double>::infinity();
        return gap * std::tan(steepest) + (offset + gap) * gap / funnel.min_radius_mm;
      };
      drift = across(certificate.tiltBound(k, certificate.disc(k).offset_mm), turn);
      if (heading != nullptr)
        heading_drift = across(heading->headingSpread(k, heading->disc(k).offset_mm), heading_turn);
    }
    const double reach = offset + drift;
    const double heading_reach = offset + heading_drift;
    if (!(farthest <= funnel.samples[k].radius) || !(reach <= certificate.disc(k).offset_mm) ||
        (heading != nullptr && !(heading_reach <= heading->disc(k).offset_mm))) {
      test.inside = false;
      return test;
    }
    if (faces) {
      // Every certified heading lies within tilt + turn of the tangent, so within
      // to_tangent + tilt + turn of the normal (and to_axis + ... of the scope's axis).
      const double to_tangent =
          std::acos(std::clamp(normal.dot(funnel.samples[k].tangent), -1.0, 1.0));
      const double to_axis = about_scope ? angleTo(axis, funnel.samples[k].tangent) : 0.0;
      const double tilt = certificate.tiltBound(k, reach) + turn;
      faces =
          to_tangent + tilt <= nominal_angle && (!about_scope || to_axis + tilt <= aiming_angle);
      if (faces && heading != nullptr) {
        const double spread = heading->headingSpread(k, heading_reach) + heading_turn;
        const double certified = spread - heading->tolerance();
        faces = to_tangent + spread <= max_angle && to_tangent + certified <= nominal_angle &&
                (!about_scope || to_axis + certified <= aiming_angle);
      }
    }
  }
  test.faces = faces;
  return test;
}

namespace {

// A piece of a wall triangle under test, with a lower bound of the projected distance
// from p_1 of each of its points.
struct Piece {
  std::array<Eigen::Vector3d, 3> corners;
  Eigen::Vector3d centroid;
  double enclosing = 0.0;
  double bound = 0.0;
};

Piece makePiece(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const InsertionPlane& plane, double parent_bound) {
  Piece piece{{a, b, c}, (a + b + c) / 3.0, 0.0, 0.0};
  for (const Eigen::Vector3d& corner : piece.corners)
    piece.enclosing = std::max(piece.enclosing, (corner - piece.centroid).norm());
  // Both the parent's bound and the piece's own hold for its points.
  piece.bound = std::max(parent_bound, plane.distance(piece.centroid) - piece.enclosing);
  return piece;
}

// Classifies one triangle by midpoint refinement: its valid pieces, and the nearest
// invalid one. Declaring a piece invalid without refining it further is always
// sound (it only lowers R and shrinks U), so pieces are refined to refine_to_mm only
// while they could still lower `nearest`, and to refine_beyond_radius_mm otherwise.
// A patch is valid when one of the certifiers passes it whole; each keeps its own
// hint (the disc nearest the last patch it tested), and the one that passed the last
// patch is asked first.
class TriangleClassifier {
 public:
  TriangleClassifier(const std::vector<WallCertifier>& certifiers,
                     const ValidSurfaceOptions& options, const InsertionPlane& plane)
      : certifiers_(certifiers), options_(options), plane_(plane) {}

  struct Outcome {
    bool any_valid = false;
    bool any_invalid = false;
    // The certifier of the whole triangle or of every valid piece; -1 when they differ.
    int piece_member = -1;
    double valid_area = 0.0;
    std::vector<SurfacePiece> valid_pieces;
  };

  // `nearest` and `nearest_triangle` are the nearest invalid piece so far, lowered
  // here; `open_edge_bound` the nearest open edge so far.
  // `hints` holds one disc index per certifier.
  Outcome classify(const Piece& triangle, const Eigen::Vector3d& normal, double area,
                   const std::size_t* hints, int triangle_index, double open_edge_bound,
                   double& nearest, int& nearest_triangle) {
    Outcome outcome;
    open_edge_bound_ = open_edge_bound;
    normal_ = normal;
    area_ = area;
    hints_.assign(hints, hints + certifiers_.size());
    triangle_index_ = triangle_index;
    wholes_.resize(certifiers_.size());
    int member = -1;
    if (testPatch(triangle.centroid, triangle.enclosing, area, member, &wholes_)) {
      outcome.any_valid = true;
      outcome.valid_area = area;
      outcome.piece_member = member;
    } else {
      refineFailed(triangle, 0, outcome, nearest, nearest_triangle);
    }
    return outcome;
  }

  // Per certifier, after the last triangle: its test of the whole triangle, and the
  // disc nearest the last patch it tested.
  const std::vector<FunnelLocation>& wholes() const { return wholes_; }
  const std::vector<std::size_t>& hints() const { return hints_; }

 private:
  // Asks the certifiers, the last successful one first; `member` is the one that
  // passed. With `wholes`, every certifier asked records its location there.
  bool testPatch(const Eigen::Vector3d& centroid, double enclosing, double patch_area, int& member,
                 std::vector<FunnelLocation>* wholes) {
    const std::size_t count = certifiers_.size();
    for (std::size_t n = 0; n < count; ++n) {
      const std::size_t m = (last_success_ + n) % count;
      const WallCertifier& certifier = certifiers_[m];
      const PatchTest test =
          classifyPatch(*certifier.landing, centroid, enclosing, normal_, patch_area, hints_[m],
                        options_, certifier.heading, triangle_index_);
      hints_[m] = test.where.sample;
      if (wholes != nullptr)
        (*wholes)[m] = test.where;
      if (test.valid()) {
        member = static_cast<int>(m);
        last_success_ = m;
        last_where_ = test.where;
        return true;
      }
    }
    return false;
  }

  void refine(const Piece& piece, int depth, Outcome& outcome, double& nearest,
              int& nearest_triangle) {
    const double piece_area = area_ * std::pow(0.25, depth);
    int member = -1;
    if (testPatch(piece.centroid, piece.enclosing, piece_area, member, nullptr)) {
      outcome.any_valid = true;
      outcome.valid_area += piece_area;
      outcome.piece_member =
          outcome.valid_pieces.empty() || outcome.piece_member == member ? member : -1;
      outcome.valid_pieces.push_back({triangle_index_, piece.corners,
                                      std::max(0.0, last_where_.radius_mm - last_where_.offset_mm),
                                      member});
      return;
    }
    refineFailed(piece, depth, outcome, nearest, nearest_triangle);
  }

  void refineFailed(const Piece& piece, int depth, Outcome& outcome, double& nearest,
                    int& nearest_triangle) {
    const bool may_bound_radius = piece.bound < std::min(nearest, open_edge_bound_);
    const double limit =
        may_bound_radius ? options_.refine_to_mm : options_.refine_beyond_radius_mm;
    if (piece.enclosing <= limit || depth >= options_.max_depth || !(area_ > 0.0)) {
      outcome.any_invalid = true;
      if (piece.bound < nearest) {
        nearest = piece.bound;
        nearest_triangle = triangle_index_;
      }
      return;
    }
    const auto& [a, b, c] = piece.corners;
    const Eigen::Vector3d ab = 0.5 * (a + b);
    const Eigen::Vector3d bc = 0.5 * (b + c);
    const Eigen::Vector3d ca = 0.5 * (c + a);
    std::array<Piece, 4> children = {
        makePiece(a, ab, ca, plane_, piece.bound), makePiece(ab, b, bc, plane_, piece.bound),
        makePiece(ca, bc, c, plane_, piece.bound), makePiece(ab, bc, ca, plane_, piece.bound)};
    // Nearest first: the first invalid leaf lowers `nearest`, and the farther
    // siblings then need only the coarse refinement.
    std::stable_sort(children.begin(), children.end(),
                     [](const Piece& x, const Piece& y) { return x.bound < y.bound; });
    for (const Piece& child : children)
      refine(child, depth + 1, outcome, nearest, nearest_triangle);
  }

  const std::vector<WallCertifier>& certifiers_;
  const ValidSurfaceOptions& options_;
  const InsertionPlane& plane_;
  Eigen::Vector3d normal_ = Eigen::Vector3d::Zero();
  double area_ = 0.0;
  std::vector<std::size_t> hints_;
  std::vector<FunnelLocation> wholes_;
  std::size_t last_success_ = 0;
  FunnelLocation last_where_;
  int triangle_index_ = -1;
  double open_edge_bound_ = std::numeric_limits<double>::infinity();
};

struct QueuedTriangle {
  double bound;
  int triangle;
  std::size_t hints;  // offset in the hint store of the hints of the triangle that queued it
  // A min-heap on the bound, ties by triangle index (deterministic order).
  bool operator<(const QueuedTriangle& other) const {
    return bound > other.bound || (bound == other.bound && triangle > other.triangle);
  }
};

}  // namespace

ValidInsertionSurface insertionStart(const Funnel& funnel, const InsertionSurface& surface) {
  ValidInsertionSurface start;
  if (funnel.samples.empty())
    return start;
  start.insertion_point = funnel.atInsertion().centre;
  const InsertionSurface::ClosestPoint closest = surface.closestPoint(start.insertion_point);
  start.start_triangle = closest.triangle;
  start.start_offset_mm = closest.distance;
  if (closest.triangle >= 0)
    start.insertion_normal = surface.normal(closest.triangle);
  return start;
}

ValidInsertionSurface findValidInsertionSurface(const Funnel& funnel,
                                                const InsertionSurface& surface,
                                                const ValidSurfaceOptions& options,
                                                LandingCertificate* certificate,
                                                HeadingCertificate* heading) {
  ValidInsertionSurface start = insertionStart(funnel, surface);
  if (start.start_triangle < 0)
    return start;
  std::optional<LandingCertificate> own;
  if (certificate == nullptr) {
    if (heading != nullptr)
      throw std::invalid_argument("a heading certificate needs its landing certificate");
    certificate = &own.emplace(funnel);
  }
  return searchCertifiedWall({{certificate, heading}}, surface, start, options);
}

ValidInsertionSurface searchCertifiedWall(const std::vector<WallCertifier>& certifiers,
                                          const InsertionSurface& surface,
                                          const ValidInsertionSurface& start,
                                          const ValidSurfaceOptions& options) {
  ValidInsertionSurface result = start;
  if (result.start_triangle < 0 || certifiers.empty())
    return result;
  const TriangleMesh& mesh = surface.mesh();
  const InsertionPlane plane{result.insertion_point, result.insertion_normal};
  const auto wholePiece = [&](std::size_t t) {
    return makePiece(mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2), plane,
                     -std::numeric_limits<double>::infinity());
  };
  // Each certifier's descent starts at its own insertion disc. The hints of every
  // triangle that queues others are kept, one per certifier, in one flat store.
  std::vector<std::size_t> hints;
  for (const WallCertifier& certifier : certifiers) {
    if (certifier.landing == nullptr || certifier.landing->funnel().samples.empty())
      throw std::invalid_argument("a wall certifier needs a landing certificate of a funnel");
    const Funnel& funnel = certifier.landing->funnel();
    hints.push_back(static_cast<std::size_t>(&funnel.atInsertion() - funnel.samples.data()));
  }

  std::vector<char> visited(mesh.triangleCount(), 0);
  std::priority_queue<QueuedTriangle> queue;
  queue.push({wholePiece(static_cast<std::size_t>(result.start_triangle)).bound,
              result.start_triangle, 0});
  visited[static_cast<std::size_t>(result.start_triangle)] = 1;
  const MeshAdjacency& adjacency = surface.adjacency();
  TriangleClassifier classifier(certifiers, options, plane);
  double nearest_open_edge = std::numeric_limits<double>::infinity();

  while (!queue.empty()) {
    const QueuedTriangle item = queue.top();
    queue.pop();
    const int triangle = item.triangle;
    const auto t = static_cast<std::size_t>(triangle);
    TriangleClassifier::Outcome outcome = classifier.classify(
        wholePiece(t), surface.normal(triangle), mesh.area(t), hints.data() + item.hints, triangle,
        nearest_open_edge, result.nearest_invalid_mm, result.nearest_invalid_triangle);
    if (!outcome.any_valid) {
      result.rejected_triangles.push_back(triangle);
      continue;
    }
    if (!outcome.any_invalid && outcome.piece_member >= 0) {
      // Valid whole, or in every piece by one certifier: its test of the whole
      // triangle gives the boundary distance.
      const FunnelLocation& where =
          classifier.wholes()[static_cast<std::size_t>(outcome.piece_member)];
      result.valid_triangles.push_back(triangle);
      result.triangle_members.push_back(outcome.piece_member);
      result.boundary_distance_mm.push_back(std::max(0.0, where.radius_mm - where.offset_mm));
      result.valid_area_mm2 += mesh.area(t);
    } else {
      result.partial_triangles.push_back(triangle);
      result.valid_pieces.insert(result.valid_pieces.end(), outcome.valid_pieces.begin(),
                                 outcome.valid_pieces.end());
      result.valid_area_mm2 += outcome.valid_area;
    }
    const std::size_t next_hints = hints.size();
    hints.insert(hints.end(), classifier.hints().begin(), classifier.hints().end());
    const auto& neighbours = adjacency.neighbours(t);
    for (int k = 0; k < 3; ++k) {
      const int next = neighbours[static_cast<std::size_t>(k)];
      if (next == MeshAdjacency::kNoNeighbour) {
        const std::array<int, 2> edge = {mesh.triangles[t][static_cast<std::size_t>(k)],
                                         mesh.triangles[t][static_cast<std::size_t>((k + 1) % 3)]};
        result.open_edges.push_back(edge);
        nearest_open_edge =
            std::min(nearest_open_edge,
                     plane.segmentDistance(mesh.vertices[static_cast<std::size_t>(edge[0])],
                                           mesh.vertices[static_cast<std::size_t>(edge[1])]));
        continue;
      }
      if (visited[static_cast<std::size_t>(next)] != 0)
        continue;
      visited[static_cast<std::size_t>(next)] = 1;
      queue.push({wholePiece(static_cast<std::size_t>(next)).bound, next, next_hints});
    }
  }
  return result;
}

}  // namespace bullseye
