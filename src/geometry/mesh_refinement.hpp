#pragma once

#include "geometry/triangle_mesh.hpp"

namespace bullseye {

// Splits triangles until no edge is longer than `max_edge_mm`, by longest-edge
// bisection with closure (Rivara): an edge is split only together with the longest
// edge of every triangle that holds it, so the result stays conforming (no
// T-junctions), keeps the winding of every triangle, and never makes an angle
// smaller than half the smallest angle it started with. Slivers that decimation
// leaves on flat walls become triangles at most max_edge_mm long, so the funnel
// search and R see the wall at a resolution of the caller's choosing (the voxel
// size) rather than the mesher's. Vertices are only added, at edge midpoints, in a
// deterministic order. A non-positive max_edge_mm returns the mesh unchanged.
// Throws std::invalid_argument for a triangle index out of range.
TriangleMesh subdivideLongEdges(TriangleMesh mesh, double max_edge_mm);

}  // namespace bullseye
