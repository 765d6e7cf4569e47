#include "ingest/airway_surface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <vector>

#include <vtkCellArray.h>
#include <vtkDecimatePro.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTriangle.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include "env/volume_ops.hpp"
#include "errors.hpp"
#include "parallel_for.hpp"

namespace bullseye::pipeline {

namespace {

double polyArea(vtkPolyData* poly) {
  double area = 0.0;
  vtkCellArray* polys = poly->GetPolys();
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  double p0[3], p1[3], p2[3];
  for (polys->InitTraversal(); polys->GetNextCell(n, ids);) {
    if (n != 3)
      continue;
    poly->GetPoint(ids[0], p0);
    poly->GetPoint(ids[1], p1);
    poly->GetPoint(ids[2], p2);
    area += vtkTriangle::TriangleArea(p0, p1, p2);
  }
  return area;
}

// The label's bounding box in blocks of step^3 voxels, one background block all
// round so the surface closes: 1 where most of a block's voxels are inside.
struct BlockImage {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  Eigen::Vector3d origin_index = Eigen::Vector3d::Zero();  // block (0,0,0) in voxel index
  int step = 1;
  std::vector<unsigned char> inside;
  // Per plane k, the blocks with an inside/outside change to their +i neighbour: a
  // cheap measure of how much surface a plane holds, to balance the slabs.
  std::vector<std::size_t> plane_surface;

  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(dims.x()) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(k));
  }
};

BlockImage blockImage(const LabelVolume& label, const LabelSurfaceOptions& options) {
  const std::uint8_t bits = options.label_bits;
  const auto bounds = labelBounds(label, bits);
  if (!bounds)
    throw InputError("label map has no non-zero voxel: no surface to extract");
  if (options.sample_step < 1 || options.sample_step > 32)
    throw std::invalid_argument("label surface sample_step must be in 1..32");
  if (options.slabs < 1 || options.slabs > 64)
    throw std::invalid_argument("label surface slabs must be in 1..64");
  constexpr int kPad = 1;
  BlockImage image;
  const int step = image.step = options.sample_step;
  const Eigen::Vector3i first = bounds->first;
  const Eigen::Vector3i extent = bounds->second - bounds->first;
  image.dims = ((extent.array() + step - 1) / step + 2 * kPad).matrix();
  const Eigen::Vector3i& dims = image.dims;
  const std::size_t count = static_cast<std::size_t>(dims.x()) *
                            static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(dims.z());
  image.inside.assign(count, 0);
  if (step == 1) {
    for (int k = 0; k < extent.z(); ++k)
      for (int j = 0; j < extent.y(); ++j)
        for (int i = 0; i < extent.x(); ++i)
          image.inside[image.index(kPad + i, kPad + j, kPad + k)] =
              (label.at(first.x() + i, first.y() + j, first.z() + k) & bits) != 0;
  } else {
    // Voxels inside the label per block (a block holds at most step^3 <= 32768).
    std::vector<std::uint16_t> votes(count, 0);
    for (int k = 0; k < extent.z(); ++k)
      for (int j = 0; j < extent.y(); ++j)
        for (int i = 0; i < extent.x(); ++i)
          if ((label.at(first.x() + i, first.y() + j, first.z() + k) & bits) != 0)
            ++votes[image.index(kPad + i / step, kPad + j / step, kPad + k / step)];
    const long block = static_cast<long>(step) * step * step;
    for (std::size_t c = 0; c < count; ++c)
      image.inside[c] = 2L * votes[c] > block ? 1 : 0;
  }
  image.plane_surface.assign(static_cast<std::size_t>(dims.z()), 0);
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i + 1 < dims.x(); ++i)
        image.plane_surface[static_cast<std::size_t>(k)] +=
            image.inside[image.index(i, j, k)] != image.inside[image.index(i + 1, j, k)];
  // A coarse voxel sits at the centre of its block.
  image.origin_index =
      first.cast<double>() - Eigen::Vector3d::Constant(kPad * step - 0.5 * (step - 1));
  return image;
}

// The slabs' first and last planes: slab s is [cuts[s], cuts[s + 1]], neighbours
// sharing one plane, with about the same surface in each. Fewer slabs than asked
// when the image is thin: a slab holds at least kMinSlabLayers layers of cells, so
// that decimating it is much like decimating the whole (a slab a few cells thin is
// mostly seam, which the decimation cannot thin out).
constexpr int kMinSlabLayers = 16;
std::vector<int> slabCuts(const BlockImage& image, int slabs) {
  const int planes = image.dims.z();
  slabs = std::max(1, std::min(slabs, (planes - 1) / kMinSlabLayers));
  std::size_t total = 0;
  for (std::size_t p : image.plane_surface)
    total += p;
  std::vector<int> cuts = {0};
  std::size_t running = 0;
  int k = 0;
  for (int s = 1; s < slabs; ++s) {
    const double share = static_cast<double>(total) * s / slabs;
    while (k < planes - 1 && static_cast<double>(running) < share)
      running += image.plane_surface[static_cast<std::size_t>(k++)];
    // At least kMinSlabLayers layers per slab, and room for the slabs still to come.
    const int cut =
        std::clamp(k, cuts.back() + kMinSlabLayers, planes - 1 - kMinSlabLayers * (slabs - s));
    cuts.push_back(cut);
    k = std::max(k, cut);
  }
  cuts.push_back(planes - 1);
  return cuts;
}

// Which vertices are on an edge of only one triangle.
std::vector<bool> boundaryVertices(vtkPolyData* poly) {
  std::vector<bool> boundary(static_cast<std::size_t>(poly->GetNumberOfPoints()), false);
  std::vector<std::pair<vtkIdType, vtkIdType>> edges;
  vtkIdType n = 0;
  const vtkIdType* cell = nullptr;
  vtkCellArray* cells = poly->GetPolys();
  for (cells->InitTraversal(); cells->GetNextCell(n, cell);)
    for (vtkIdType k = 0; k < n; ++k)
      edges.push_back(std::minmax(cell[k], cell[(k + 1) % n]));
  std::sort(edges.begin(), edges.end());
  for (std::size_t e = 0; e < edges.size();) {
    std::size_t end = e + 1;
    while (end < edges.size() && edges[end] == edges[e])
      ++end;
    if (end - e == 1) {
      boundary[static_cast<std::size_t>(edges[e].first)] = true;
      boundary[static_cast<std::size_t>(edges[e].second)] = true;
    }
    e = end;
  }
  return boundary;
}

// One slab of planes [k_first, k_last]: contoured, smoothed and decimated, in VTK's
// index space scaled by the spacing. A cut plane is left open: its vertices are put
// back where flying edges put them after smoothing (the windowed-sinc filter moves
// boundary vertices too), and the decimation keeps boundary vertices.
vtkSmartPointer<vtkPolyData> meshSlab(const BlockImage& blocks, const GridGeometry& grid,
                                      int k_first, int k_last, const LabelSurfaceOptions& options,
                                      LabelSurfaceStats& stats) {
  const Eigen::Vector3i& dims = blocks.dims;
  const int planes = k_last - k_first + 1;
  const std::size_t plane_size =
      static_cast<std::size_t>(dims.x()) * static_cast<std::size_t>(dims.y());
  // VTK reads the slab's planes where they are (save = 1: VTK never frees them).
  vtkNew<vtkUnsignedCharArray> scalars;
  scalars->SetNumberOfComponents(1);
  scalars->SetArray(const_cast<unsigned char*>(blocks.inside.data() + blocks.index(0, 0, k_first)),
                    static_cast<vtkIdType>(plane_size * static_cast<std::size_t>(planes)), 1);
  const int step = blocks.step;
  vtkNew<vtkImageData> image;
  image->SetDimensions(dims.x(), dims.y(), planes);
  image->SetSpacing(step * grid.spacing.x(), step * grid.spacing.y(), step * grid.spacing.z());
  const Eigen::Vector3d origin =
      blocks.origin_index + Eigen::Vector3d(0.0, 0.0, static_cast<double>(k_first) * step);
  image->SetOrigin(origin.x() * grid.spacing.x(), origin.y() * grid.spacing.y(),
                   origin.z() * grid.spacing.z());
  image->GetPointData()->SetScalars(scalars);

  vtkNew<vtkDiscreteFlyingEdges3D> contour;
  contour->SetInputData(image);
  contour->SetValue(0, 1.0);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->Update();
  vtkSmartPointer<vtkPolyData> poly = contour->GetOutput();
  stats.raw_triangles += static_cast<std::size_t>(poly->GetNumberOfPolys());
  if (poly->GetNumberOfPolys() == 0)
    return poly;

  if (options.smoothing_iterations > 0) {
    const bool cut = k_first > 0 || k_last < dims.z() - 1;
    std::vector<std::pair<vtkIdType, std::array<double, 3>>> pinned;
    if (cut) {
      const std::vector<bool> boundary = boundaryVertices(poly);
      for (vtkIdType v = 0; v < poly->GetNumberOfPoints(); ++v) {
        if (boundary[static_cast<std::size_t>(v)]) {
          std::array<double, 3> p;
          poly->GetPoint(v, p.data());
          pinned.emplace_back(v, p);
        }
      }
    }
    vtkNew<vtkWindowedSincPolyDataFilter> smooth;
    smooth->SetInputData(poly);
    smooth->SetNumberOfIterations(options.smoothing_iterations);
    smooth->SetPassBand(options.smoothing_pass_band);
    smooth->BoundarySmoothingOff();
    smooth->FeatureEdgeSmoothingOff();
    smooth->NonManifoldSmoothingOn();
    smooth->NormalizeCoordinatesOn();
    smooth->Update();
    poly = smooth->GetOutput();
    // The filter keeps the points' ids.
    for (const auto& [v, p] : pinned)
      poly->GetPoints()->SetPoint(v, p.data());
    if (!pinned.empty())
      poly->GetPoints()->Modified();
  }
  const auto smoothed = static_cast<std::size_t>(poly->GetNumberOfPolys());
  stats.smoothed_triangles += smoothed;

  if (options.target_edge_mm > 0.0 && smoothed > 0) {
    // An equilateral triangle of edge e has area sqrt(3)/4 e^2.
    const double target_count =
        polyArea(poly) / (std::sqrt(3.0) / 4.0 * options.target_edge_mm * options.target_edge_mm);
    const double reduction =
        std::clamp(1.0 - target_count / static_cast<double>(smoothed), 0.0, options.max_reduction);
    if (reduction > 0.01) {
      // vtkDecimatePro, not vtkQuadricDecimation: on flat walls every quadric
      // collapse costs the same and the quadric filter takes a minute for 0.2 M
      // triangles; topology is kept so the wall stays one manifold sheet.
      vtkNew<vtkDecimatePro> decimate;
      decimate->SetInputData(poly);
      decimate->SetTargetReduction(reduction);
      decimate->PreserveTopologyOn();
      decimate->SplittingOff();
      decimate->BoundaryVertexDeletionOff();
      decimate->SetFeatureAngle(30.0);
      decimate->Update();
      poly = decimate->GetOutput();
      stats.reduction = std::max(stats.reduction, reduction);
    }
  }
  return poly;
}

// The slabs joined into one mesh in RAS mm, the vertices of each cut plane welded
// to their twins in the slab across it. A cut vertex is a boundary vertex of its
// slab (on an edge of one triangle only) and lies on a block edge within the plane,
// where flying edges puts it at the edge's midpoint: its (i, j) block index is a
// multiple of 1/2, and that, not its position (VTK's points are single precision),
// is its identity.
TriangleMesh joinSlabs(const std::vector<vtkSmartPointer<vtkPolyData>>& pieces,
                       const std::vector<int>& cuts, const BlockImage& blocks,
                       const GridGeometry& grid) {
  const Eigen::Vector3d block_mm = blocks.step * grid.spacing;
  const Eigen::Vector3d origin_mm = blocks.origin_index.cwiseProduct(grid.spacing);
  // (cut plane, 2i, 2j) -> the welded vertex.
  std::map<std::array<long, 3>, int> cut_vertices;
  TriangleMesh mesh;
  for (std::size_t s = 0; s < pieces.size(); ++s) {
    vtkPolyData* poly = pieces[s];
    const std::vector<bool> boundary =
        pieces.size() > 1 ? boundaryVertices(poly)
                          : std::vector<bool>(static_cast<std::size_t>(poly->GetNumberOfPoints()));
    const vtkIdType points = poly->GetNumberOfPoints();
    std::vector<int> ids(static_cast<std::size_t>(points));
    double p[3];
    for (vtkIdType v = 0; v < points; ++v) {
      poly->GetPoint(v, p);
      const Eigen::Vector3d position =
          grid.origin + grid.direction * Eigen::Vector3d(p[0], p[1], p[2]);
      int& id = ids[static_cast<std::size_t>(v)];
      id = -1;
      if (boundary[static_cast<std::size_t>(v)]) {
        const Eigen::Vector3d block =
            (Eigen::Vector3d(p[0], p[1], p[2]) - origin_mm).cwiseQuotient(block_mm);
        for (const int cut : {cuts[s], cuts[s + 1]}) {
          const bool seam = cut != cuts.front() && cut != cuts.back();
          if (!seam || std::abs(block.z() - cut) > 0.01)
            continue;
          const std::array<long, 3> key = {cut, std::lround(2.0 * block.x()),
                                           std::lround(2.0 * block.y())};
          const auto [it, added] =
              cut_vertices.emplace(key, static_cast<int>(mesh.vertices.size()));
          id = it->second;
          if (added)
            mesh.vertices.push_back(position);
        }
      }
      if (id < 0) {
        id = static_cast<int>(mesh.vertices.size());
        mesh.vertices.push_back(position);
      }
    }
    vtkCellArray* polys = poly->GetPolys();
    mesh.triangles.reserve(mesh.triangles.size() +
                           static_cast<std::size_t>(polys->GetNumberOfCells()));
    vtkIdType n = 0;
    const vtkIdType* cell = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(n, cell);) {
      if (n != 3)
        continue;
      const int a = ids[static_cast<std::size_t>(cell[0])];
      const int b = ids[static_cast<std::size_t>(cell[1])];
      const int c = ids[static_cast<std::size_t>(cell[2])];
      if (a == b || b == c || a == c)
        continue;
      mesh.triangles.push_back({a, b, c});
    }
  }
  // A left-handed direction matrix mirrors the mesh, and with it the winding:
  // orientOutOfLumen() fixes that and VTK's own convention alike.
  return mesh;
}

// Every job's slabs on the threads, the biggest pieces first; then each job's
// slabs joined.
std::vector<TriangleMesh> extractSurfaces(const std::vector<LabelSurfaceJob>& jobs, int threads,
                                          LabelSurfaceStats* stats,
                                          const std::function<void()>& poll) {
  const auto check = [&poll] {
    if (poll)
      poll();
  };
  std::vector<BlockImage> blocks(jobs.size());
  parallelFor(jobs.size(), threads, [&](std::size_t i) {
    check();
    blocks[i] = blockImage(*jobs[i].label, jobs[i].options);
  });
  struct Piece {
    std::size_t job = 0;
    std::size_t slab = 0;
    std::size_t surface = 0;
  };
  std::vector<std::vector<int>> cuts(jobs.size());
  std::vector<Piece> pieces;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    cuts[i] = slabCuts(blocks[i], jobs[i].options.slabs);
    for (std::size_t s = 0; s + 1 < cuts[i].size(); ++s) {
      Piece piece{i, s, 0};
      for (int k = cuts[i][s]; k <= cuts[i][s + 1]; ++k)
        piece.surface += blocks[i].plane_surface[static_cast<std::size_t>(k)];
      pieces.push_back(piece);
    }
  }
  std::stable_sort(pieces.begin(), pieces.end(),
                   [](const Piece& a, const Piece& b) { return a.surface > b.surface; });
  std::vector<std::vector<vtkSmartPointer<vtkPolyData>>> polys(jobs.size());
  std::vector<std::vector<LabelSurfaceStats>> piece_stats(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    polys[i].resize(cuts[i].size() - 1);
    piece_stats[i].resize(cuts[i].size() - 1);
  }
  parallelFor(pieces.size(), threads, [&](std::size_t p) {
    check();
    const Piece& piece = pieces[p];
    const std::vector<int>& c = cuts[piece.job];
    polys[piece.job][piece.slab] =
        meshSlab(blocks[piece.job], jobs[piece.job].label->grid, c[piece.slab], c[piece.slab + 1],
                 jobs[piece.job].options, piece_stats[piece.job][piece.slab]);
  });
  std::vector<TriangleMesh> meshes(jobs.size());
  parallelFor(jobs.size(), threads, [&](std::size_t i) {
    meshes[i] = joinSlabs(polys[i], cuts[i], blocks[i], jobs[i].label->grid);
    if (stats) {
      LabelSurfaceStats& total = stats[i];
      total = {};
      for (const LabelSurfaceStats& s : piece_stats[i]) {
        total.raw_triangles += s.raw_triangles;
        total.smoothed_triangles += s.smoothed_triangles;
        total.reduction = std::max(total.reduction, s.reduction);
      }
    }
  });
  return meshes;
}

// The first New() initializes VTK's object factory list, and the first warning its
// output window: neither is guarded against two threads at once.
void initializeVtkForThreads() {
  vtkNew<vtkPolyData> first_object;
  vtkOutputWindow::GetInstance();
}

}  // namespace

TriangleMesh extractLabelSurface(const LabelVolume& label, const LabelSurfaceOptions& options,
                                 LabelSurfaceStats* stats) {
  return std::move(extractSurfaces({{&label, options}}, 1, stats, {}).front());
}

std::vector<TriangleMesh> extractLabelSurfaces(const std::vector<LabelSurfaceJob>& jobs,
                                               int threads, const std::function<void()>& poll) {
  initializeVtkForThreads();
  return extractSurfaces(jobs, threads, nullptr, poll);
}

}  // namespace bullseye::pipeline
