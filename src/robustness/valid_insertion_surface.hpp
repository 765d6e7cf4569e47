#pragma once

#include <array>
#include <limits>
#include <vector>

#include "env/insertion_limits.hpp"
#include "env/insertion_surface.hpp"
#include "robustness/funnel.hpp"
#include "robustness/heading_certificate.hpp"
#include "robustness/landing_certificate.hpp"

namespace bullseye {

struct ValidSurfaceOptions {
  // A point can be entered when the heading the funnel certifies there lies in the
  // nominal cone of its triangle's normal; with a heading error, every heading within
  // it of the certified one within max_insertion_angle_deg.
  InsertionLimits insertion;

  // A triangle that fails classifyPatch whole is split into four (edge midpoints),
  // and each piece that fails again, until the failing pieces are at most this
  // large (enclosing radius) where they could bound R, so neither U's frontier nor R
  // depends on the tessellation ...
  double refine_to_mm = 0.05;
  // ... and at most this large beyond R, where they only decide how far U reaches
  // (infinite: a triangle beyond R that fails whole is rejected, as in the paper's
  // search; refining there costs 2-4 times the plans per second, and R holds either
  // way: wall reached only through a triangle beyond R lies outside its circle).
  double refine_beyond_radius_mm = std::numeric_limits<double>::infinity();
  int max_depth = 16;  // 4^depth pieces at most per triangle
};

// A planar piece of one wall triangle (a midpoint subdivision of it).
// A valid piece of a wall triangle that is not valid whole, with the boundary
// distance of its centroid (as boundary_distance_mm of a whole triangle).
// `member` is the certifier that passes it (searchCertifiedWall; 0 for one funnel's U).
struct SurfacePiece {
  int triangle = -1;
  std::array<Eigen::Vector3d, 3> corners;
  double boundary_distance_mm = 0.0;
  int member = 0;
};

// The valid insertion surface U (paper IV-C): the wall reached from the triangle
// containing p_1 through valid points, each point inside the funnel (or its straight
// extension) with a heading that the funnel certifies within the insertion angle of
// the normal (classifyPatch). The search is closed (DESIGN.md 3.4): a triangle that
// fails whole is refined, and when some of its pieces pass it joins U in those
// pieces and the search goes on into its neighbours; it stops only at invalid
// pieces and open edges. It visits triangles nearest first (projected onto the
// plane through p_1 normal to n_1, eq. 2), so the invalid point that bounds R is
// found early and everything beyond it is refined only coarsely.
struct ValidInsertionSurface {
  int start_triangle = -1;
  Eigen::Vector3d insertion_point = Eigen::Vector3d::Zero();   // p_1
  Eigen::Vector3d insertion_normal = Eigen::Vector3d::Zero();  // n_1, normal of start_triangle
  double start_offset_mm = 0.0;                                // distance from p_1 to the surface

  std::vector<int> valid_triangles;  // T_U: valid whole (or in every piece), in search order
  std::vector<double>
      boundary_distance_mm;  // per valid triangle: funnel radius minus centroid offset
  // Per valid triangle, the certifier that passes it (all 0 for one funnel's U).
  std::vector<int> triangle_members;
  // Triangles valid in some pieces only (in search order), and those pieces.
  std::vector<int> partial_triangles;
  std::vector<SurfacePiece> valid_pieces;
  std::vector<int> rejected_triangles;  // visited triangles without a valid piece
  // Open mesh edges of U's triangles (whole or partial), as corner vertex index pairs.
  std::vector<std::array<int, 2>> open_edges;
  double valid_area_mm2 = 0.0;  // whole triangles plus valid pieces
  // The nearest invalid piece the search classified: a lower bound of the projected
  // distance (eq. 2) from p_1 of every point of it (infinite when none was found),
  // and its triangle. Open edges are not counted here (computeRobustnessRadius).
  double nearest_invalid_mm = std::numeric_limits<double>::infinity();
  int nearest_invalid_triangle = -1;

  bool empty() const { return valid_triangles.empty() && partial_triangles.empty(); }
};

// U without a search: only p_1, the triangle nearest it, n_1 and the offset (what a
// plan that certifies nothing still reports).
ValidInsertionSurface insertionStart(const Funnel& funnel, const InsertionSurface& surface);

// `certificate` (of the same funnel) may be shared with other searches of it;
// without one a fresh one is made. With `heading` (built on `certificate`) the
// surface is U(alpha): every point also robust to heading errors up to its tolerance.
ValidInsertionSurface findValidInsertionSurface(const Funnel& funnel,
                                                const InsertionSurface& surface,
                                                const ValidSurfaceOptions& options = {},
                                                LandingCertificate* certificate = nullptr,
                                                HeadingCertificate* heading = nullptr);

// One funnel's certificates, as a searchCertifiedWall asks them: a patch passes when
// classifyPatch passes it with `landing` (and `heading`, when set).
struct WallCertifier {
  LandingCertificate* landing = nullptr;
  HeadingCertificate* heading = nullptr;  // built on `landing`
};

// The closed wall search of findValidInsertionSurface, from `start`'s triangle in
// the plane through its insertion point normal to its insertion normal, with a
// patch valid when one of `certifiers` passes it whole (each piece names which).
// With one certifier and insertionStart(funnel) it is findValidInsertionSurface.
// Throws std::invalid_argument for a certifier without a landing certificate or
// with an empty funnel.
ValidInsertionSurface searchCertifiedWall(const std::vector<WallCertifier>& certifiers,
                                          const InsertionSurface& surface,
                                          const ValidInsertionSurface& start,
                                          const ValidSurfaceOptions& options = {});

// Where a point lies relative to the funnel: the closest disc and the offset from its
// centre. inside_length is false when the point lies beyond either end of the funnel.
struct FunnelLocation {
  std::size_t sample = 0;
  double offset_mm = 0.0;
  double radius_mm = 0.0;  // funnel radius there (the smaller of the bracketing discs)
  bool inside_length = false;
};
// `hint` is a sample index near the answer (e.g. the neighbour's); a local descent
// from it finds the closest disc.
FunnelLocation locateInFunnel(const Funnel& funnel, const Eigen::Vector3d& point, std::size_t hint);

// The test of one planar patch of the surface (a triangle or a piece of one), given
// its centroid, enclosing radius (about the centroid) and unit normal. Its points lie
// in the slabs from the last disc plane it lies wholly ahead of to the first it lies
// wholly behind (by the centroid's signed distances, +-r_t), at most offset + r_t from
// the plan. That range holds the range of each point of the patch, so a patch that
// passes passes at every point of it (a point is a patch of radius 0).
//  - inside: that, plus the drift of disc k's certificate arcs across the gap to the
//    next plane (docs/funnel.md section 3, "Between disc planes"), is within the
//    certified offset of each of those discs k (LandingCertificate), which is at most
//    their funnel radius.
//  - faces: the certificate's heading can be set at every point of it: the largest
//    tilt of that heading from the disc's tangent t (tiltBound, plus the arc's turn
//    across the gap), plus the largest angle between the normal and those tangents,
//    is within the insertion angle and the aiming cone. A patch of zero area has no normal and
//    never faces the needle. With the aiming cone about the scope
//    (options.insertion.scope_axes), the same bound about the axis of `triangle` (the
//    patch's wall triangle) must lie within the aiming cone, and the one about the
//    normal within the insertion angle; a triangle without an axis faces nothing.
// With `heading`, both also hold for its certificate: the heading-robust offset of
// each disc, its certified heading within the aiming cone, and every heading within
// the tolerance of it (headingSpread) within the insertion angle.
struct PatchTest {
  FunnelLocation where;
  bool inside = false;
  bool faces = false;
  bool valid() const { return inside && faces; }
};
PatchTest classifyPatch(LandingCertificate& certificate, const Eigen::Vector3d& centroid,
                        double enclosing_radius, const Eigen::Vector3d& normal, double area,
                        std::size_t hint, const ValidSurfaceOptions& options,
                        HeadingCertificate* heading = nullptr, int triangle = -1);

}  // namespace bullseye
