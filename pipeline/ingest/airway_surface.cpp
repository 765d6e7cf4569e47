#include "ingest/airway_surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

}  // namespace

TriangleMesh extractLabelSurface(const LabelVolume& label, const LabelSurfaceOptions& options,
                                 LabelSurfaceStats* stats) {
  const auto bounds = nonZeroBounds(label);
  if (!bounds)
    throw InputError("label map has no non-zero voxel: no surface to extract");
  const GridGeometry& grid = label.grid;

  if (options.sample_step < 1 || options.sample_step > 32)
    throw std::invalid_argument("label surface sample_step must be in 1..32");

  // A binary copy of the label's bounding box (in blocks of step^3 voxels) with one
  // background voxel all round, so the surface closes. VTK works in index space
  // scaled by the spacing; the grid's origin and direction are applied to the
  // points afterwards.
  constexpr int kPad = 1;
  const int step = options.sample_step;
  const Eigen::Vector3i first = bounds->first;
  const Eigen::Vector3i extent = bounds->second - bounds->first;
  const Eigen::Vector3i dims = ((extent.array() + step - 1) / step + 2 * kPad).matrix();
  const std::size_t count = static_cast<std::size_t>(dims.x()) *
                            static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(dims.z());
  // Voxels inside the label per block (a block holds at most step^3 <= 32768).
  std::vector<std::uint16_t> inside(count, 0);
  for (int k = 0; k < extent.z(); ++k) {
    const std::size_t ck = static_cast<std::size_t>(kPad + k / step);
    for (int j = 0; j < extent.y(); ++j) {
      const std::size_t cj = static_cast<std::size_t>(kPad + j / step);
      for (int i = 0; i < extent.x(); ++i) {
        if (label.at(first.x() + i, first.y() + j, first.z() + k) == 0)
          continue;
        const std::size_t ci = static_cast<std::size_t>(kPad + i / step);
        ++inside[ci + static_cast<std::size_t>(dims.x()) *
                          (cj + static_cast<std::size_t>(dims.y()) * ck)];
      }
    }
  }
  vtkNew<vtkUnsignedCharArray> scalars;
  scalars->SetNumberOfComponents(1);
  scalars->SetNumberOfTuples(static_cast<vtkIdType>(count));
  unsigned char* out = scalars->GetPointer(0);
  const long block = static_cast<long>(step) * step * step;
  for (std::size_t c = 0; c < count; ++c)
    out[c] = 2L * inside[c] > block ? 1 : 0;
  // A coarse voxel sits at the centre of its block.
  const Eigen::Vector3d origin_index =
      first.cast<double>() - Eigen::Vector3d::Constant(kPad * step - 0.5 * (step - 1));
  vtkNew<vtkImageData> image;
  image->SetDimensions(dims.x(), dims.y(), dims.z());
  image->SetSpacing(step * grid.spacing.x(), step * grid.spacing.y(), step * grid.spacing.z());
  image->SetOrigin(origin_index.x() * grid.spacing.x(), origin_index.y() * grid.spacing.y(),
                   origin_index.z() * grid.spacing.z());
  image->GetPointData()->SetScalars(scalars);

  vtkNew<vtkDiscreteFlyingEdges3D> contour;
  contour->SetInputData(image);
  contour->SetValue(0, 1.0);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->Update();
  vtkSmartPointer<vtkPolyData> poly = contour->GetOutput();
  LabelSurfaceStats local;
  local.raw_triangles = static_cast<std::size_t>(poly->GetNumberOfPolys());

  if (options.smoothing_iterations > 0) {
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
  }
  local.smoothed_triangles = static_cast<std::size_t>(poly->GetNumberOfPolys());

  if (options.target_edge_mm > 0.0 && local.smoothed_triangles > 0) {
    // An equilateral triangle of edge e has area sqrt(3)/4 e^2.
    const double target_count =
        polyArea(poly) / (std::sqrt(3.0) / 4.0 * options.target_edge_mm * options.target_edge_mm);
    const double reduction =
        std::clamp(1.0 - target_count / static_cast<double>(local.smoothed_triangles), 0.0,
                   options.max_reduction);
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
      local.reduction = reduction;
    }
  }

  TriangleMesh mesh;
  const vtkIdType points = poly->GetNumberOfPoints();
  mesh.vertices.reserve(static_cast<std::size_t>(points));
  double p[3];
  for (vtkIdType v = 0; v < points; ++v) {
    poly->GetPoint(v, p);
    mesh.vertices.push_back(grid.origin + grid.direction * Eigen::Vector3d(p[0], p[1], p[2]));
  }
  vtkCellArray* polys = poly->GetPolys();
  mesh.triangles.reserve(static_cast<std::size_t>(polys->GetNumberOfCells()));
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  for (polys->InitTraversal(); polys->GetNextCell(n, ids);) {
    if (n != 3)
      continue;
    if (ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2])
      continue;
    mesh.triangles.push_back(
        {static_cast<int>(ids[0]), static_cast<int>(ids[1]), static_cast<int>(ids[2])});
  }
  // A left-handed direction matrix mirrors the mesh, and with it the winding:
  // orientOutOfLumen() fixes that and VTK's own convention alike.
  if (stats)
    *stats = local;
  return mesh;
}

std::vector<TriangleMesh> extractLabelSurfaces(const std::vector<LabelSurfaceJob>& jobs,
                                               int threads) {
  // The first New() initializes VTK's object factory list, and the first warning
  // its output window: neither is guarded against two threads at once.
  vtkNew<vtkPolyData> first_object;
  vtkOutputWindow::GetInstance();
  std::vector<TriangleMesh> meshes(jobs.size());
  parallelFor(jobs.size(), threads, [&](std::size_t i) {
    meshes[i] = extractLabelSurface(*jobs[i].label, jobs[i].options);
  });
  return meshes;
}

}  // namespace bullseye::pipeline
