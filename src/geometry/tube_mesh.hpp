#pragma once

#include <vector>

#include <Eigen/Core>

#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// One cross-section of a tube: the circle of `radius_mm` centred on `centre` (RAS mm)
// in the plane normal to `tangent` (non-zero, need not be unit).
struct TubeRing {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();
  double radius_mm = 0.0;
};

enum class TubeEnds { Open, Capped };

// The one tube lofting of bullseye: the needle and funnel meshes that are exported
// and the funnel drawn in the PNG views come from here, so the two cannot disagree.
// `sides` vertices per ring (vertex k of ring i is at index i * sides + k); the
// ring frames are parallel-transported (each rotated by the smallest turn from one
// tangent to the next), so the tube does not twist. Triangles face out of the tube.
// Capped adds a centre vertex at each end (indices rings * sides and + 1) fanned to
// the end rings. Negative radii are drawn as 0.
// Throws std::invalid_argument for fewer than 2 rings, fewer than 3 sides or a zero
// tangent.
TriangleMesh tubeMesh(const std::vector<TubeRing>& rings, int sides, TubeEnds ends);

// Rings through `centres` (at least 2), each normal to the chord between its
// neighbours (where those coincide, along the ring before), with `radii` one per
// centre or one for all.
// Throws std::invalid_argument for fewer than 2 centres, a radii count that is
// neither, or centres that all coincide.
std::vector<TubeRing> tubeRingsThrough(const std::vector<Eigen::Vector3d>& centres,
                                       const std::vector<double>& radii);

}  // namespace bullseye
