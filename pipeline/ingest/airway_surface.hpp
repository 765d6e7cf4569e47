#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "env/voxel_grid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::pipeline {

// The boundary of a label map's non-zero voxels as a triangle mesh in RAS mm: VTK's
// discrete flying edges on the binary mask, windowed-sinc smoothing, then
// decimation toward a target edge length (vtkDecimatePro, topology kept: quadric
// decimation takes a minute on a flat wall, where every collapse costs the same).
// VTK stays inside airway_surface.cpp.
// The result is closed where the label is (the mask is padded with background) and
// its winding is whatever VTK gives: orient it with orientOutOfLumen().
struct LabelSurfaceOptions {
  int smoothing_iterations = 20;  // 0 = no smoothing
  double smoothing_pass_band = 0.1;
  double target_edge_mm = 0.75;  // decimate toward this mean edge length; 0 = keep all
  double max_reduction = 0.9;
  // Contour a coarser grid: every block of step^3 voxels becomes one voxel, inside
  // when most of its voxels are, so the surface is not biased in or out but parts
  // thinner than about half a block vanish. For context meshes (the lung in the
  // overview) whose target edge is several voxels: step 2 cuts a Med-RAD lung's
  // extraction from about 35 s to a few.
  int sample_step = 1;
  // Mesh in this many slabs across the grid's third axis, about the same surface in
  // each, which extractLabelSurfaces runs on its threads: smoothing and decimation
  // are the long pole of a view mesh (4.4 of 5.1 s for a Med-RAD vessel tree) and
  // run on one core per piece. A cut plane's vertices are boundary vertices of both
  // slabs, so neither smoothing nor decimation moves or removes them, and they are
  // welded: the pieces meet without a crack, and the mesh is closed where the label
  // is, but its cut planes keep the contour's fine triangles and unsmoothed rings.
  // For view meshes; the airway wall is meshed whole (1). The result depends on
  // this number, never on the thread count.
  int slabs = 1;
  // The voxels inside the label: those with any of these bits set (a map that holds
  // several structures as bits, as the slice view's labels do).
  std::uint8_t label_bits = 0xFF;
};

struct LabelSurfaceStats {
  std::size_t raw_triangles = 0;       // from flying edges
  std::size_t smoothed_triangles = 0;  // before decimation
  double reduction = 0.0;              // fraction removed by decimation
};

// Throws bullseye::InputError when the label map has no voxel inside the label.
TriangleMesh extractLabelSurface(const LabelVolume& label, const LabelSurfaceOptions& options = {},
                                 LabelSurfaceStats* stats = nullptr);

// Several surfaces at once, one per job on up to `threads` threads (0 = all cores),
// each exactly what extractLabelSurface gives it. VTK filters run concurrently only
// on their own data; what VTK initializes lazily and shares (its object factory,
// its output window) is set up on the calling thread first. Errors as
// parallelFor: the first job's error, once all have finished. `poll`, when given, is
// called before each job's mask and each slab is built: what it throws stops the
// rest (a slab is a second or two on a Med-RAD lung) and is rethrown.
struct LabelSurfaceJob {
  const LabelVolume* label = nullptr;
  LabelSurfaceOptions options;
};
std::vector<TriangleMesh> extractLabelSurfaces(const std::vector<LabelSurfaceJob>& jobs,
                                               int threads, const std::function<void()>& poll = {});

}  // namespace bullseye::pipeline
