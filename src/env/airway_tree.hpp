#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"

namespace bullseye {

// The airway tree from the airway lumen map (issue 34): a centreline graph from the
// trachea to the terminal branches, each point's lumen radius, and branch generations
// (trachea 0, main bronchi 1, ...).
//
// Built by wave propagation, the way airway trees are traced from a segmentation: a
// front moves from the trachea through the lumen (geodesic distance over 26-neighbours,
// in mm), its voxels grouped into shells `shell_mm` thick; each 26-connected piece of
// a shell is one centreline point (its centroid), joined to the piece of the shell
// before it that it touches most. A front that splits is a bifurcation. Why not a
// thinning or a mesh skeleton: the front is a tree by construction (a loop in the
// segmentation, where two fronts meet, joins each piece to one parent only), it needs
// no topology tables, and each lumen voxel knows its centreline point, which gives
// every wall point its branch and local axis.
//
// What real trees do:
//   - the trachea cut at the image's edge: the front starts on the lumen's most
//     superior slice, wherever it is;
//   - small disconnected pieces: only the component holding the start is traced, the
//     others are counted (disconnected_voxels);
//   - leaks into the lung and short buds: a branch whose subtree reaches less than
//     `min_branch_length_mm` beyond its bifurcation is a spur of its parent, not a
//     new generation.
// Where two children leave a fork, their lumens are one piece of the front until they
// part, about r / sin(half their angle) past the fork's centre: that stretch belongs
// to the parent branch, so a point on it is given one generation less.

struct AirwayTreeOptions {
  // At least the longest step between 26-neighbours (the voxel's diagonal), so that a
  // shell is one piece across a tube.
  double shell_mm = 1.0;
  double min_branch_length_mm = 4.0;
};

struct AirwayNode {
  Eigen::Vector3d ras = Eigen::Vector3d::Zero();  // RAS mm: the shell piece's centroid
  // The largest free radius of a voxel of the piece: its distance to the nearest voxel
  // outside the lumen, less half the finest spacing (the wall lies between the two).
  double radius_mm = 0.0;
  double path_mm = 0.0;  // geodesic distance from the trachea's top to the piece
  double far_mm = 0.0;   // ... and to its farthest voxel
  int parent = -1;       // the node of the previous shell it joins (-1: a root)
  int branch = -1;
  std::size_t voxels = 0;
};

struct AirwayBranch {
  int parent = -1;         // the branch it leaves from (-1: the trachea)
  int generation = 0;      // bifurcations from the trachea
  std::vector<int> nodes;  // from the bifurcation outward
  // Along the front: from its parent's node (where the front split, a little past the
  // fork's centre) to its farthest voxel.
  double length_mm = 0.0;
  double min_radius_mm = 0.0;  // the narrowest piece it goes on from (not its rounded end)
  std::vector<int> children;
};

struct AirwayTree {
  GridGeometry grid;                   // the airway map's, cropped to the lumen's box
  std::vector<AirwayNode> nodes;       // parents before children
  std::vector<AirwayBranch> branches;  // parents before children; 0 is the trachea
  // The traced lumen voxels (linear indices on `grid`, ascending) and each one's node.
  std::vector<std::size_t> lumen_voxels;
  std::vector<std::int32_t> lumen_nodes;
  std::size_t traced_voxels = 0;
  std::size_t disconnected_voxels = 0;  // lumen the front from the trachea never reached

  // The node of the lumen voxel nearest `ras` within `max_mm` (-1: none that near).
  int nodeNear(const Eigen::Vector3d& ras, double max_mm) const;
  // The deepest generation of any branch.
  int maxGeneration() const;
};

// Throws std::invalid_argument for an invalid map, non-positive options or a map with
// no lumen voxel.
AirwayTree extractAirwayTree(const LabelVolume& airways, const AirwayTreeOptions& options = {});

}  // namespace bullseye
