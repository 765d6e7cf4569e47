#pragma once

#include <cstddef>
#include <vector>

#include "env/voxel_grid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::pipeline {

// Mask-based operations on a surface mesh (RAS mm). A point is "in" a mask when its
// nearest voxel is non-zero; points beyond the grid are out.
bool insideMask(const LabelVolume& mask, const Eigen::Vector3d& ras);

// Keeps the triangles whose centroid lies in `mask` and drops unused vertices.
TriangleMesh keepTrianglesInside(const TriangleMesh& mesh, const LabelVolume& mask);

// Keeps triangle t where keep[t] (keep has one flag per triangle), in order, and
// drops unused vertices.
TriangleMesh keepTriangles(const TriangleMesh& mesh, const std::vector<bool>& keep);

struct OrientationResult {
  double outward_fraction = 0.0;  // after orientation: centroid + probe * normal outside the lumen
  bool flipped = false;           // the winding was reversed globally
};
// Orients the winding so normals point out of `lumen` (the airway map): the probe
// point centroid + probe_mm * normal of most triangles must lie outside it. Flips
// every triangle when fewer than half do.
OrientationResult orientOutOfLumen(TriangleMesh& mesh, const LabelVolume& lumen,
                                   double probe_mm = 0.5);

// Mean edge length, mm (0 for an empty mesh).
double meanEdgeLength(const TriangleMesh& mesh);

}  // namespace bullseye::pipeline
