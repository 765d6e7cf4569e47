#pragma once

#include <vector>

#include "env/insertion_surface.hpp"
#include "robustness/funnel.hpp"

namespace bullseye {

struct ValidSurfaceOptions {
  // A triangle can be entered when its normal is within this angle of the insertion
  // direction z of q_1 (paper IV-C uses 90 degrees: conservative, ignores curving).
  double max_insertion_angle_deg = 90.0;
};

// The valid insertion surface U (paper IV-C): triangles reached by a breadth-first
// search from the triangle containing p_1 that lie wholly inside the funnel (or its
// straight extension) and face the insertion direction.
struct ValidInsertionSurface {
  int start_triangle = -1;
  Eigen::Vector3d insertion_point = Eigen::Vector3d::Zero();   // p_1
  Eigen::Vector3d insertion_normal = Eigen::Vector3d::Zero();  // n_1, normal of start_triangle
  double start_offset_mm = 0.0;                                // distance from p_1 to the surface

  std::vector<int> valid_triangles;  // T_U, in BFS order
  std::vector<double>
      boundary_distance_mm;             // per valid triangle: funnel radius minus centroid offset
  std::vector<int> rejected_triangles;  // visited neighbours that failed a test: U's frontier
  // Open mesh edges on U's border, as corner vertex index pairs.
  std::vector<std::array<int, 2>> open_edges;
  double valid_area_mm2 = 0.0;
};

ValidInsertionSurface findValidInsertionSurface(const Funnel& funnel,
                                                const InsertionSurface& surface,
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

}  // namespace bullseye
