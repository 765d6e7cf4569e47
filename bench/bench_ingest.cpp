// The surface stage of ingest on a flat airway wall: a 100 x 100 mm block of lumen at
// 0.5 mm voxels (200 x 200 x 30), through flying edges, smoothing, decimation,
// orientation and the insertion surface's edge cap, as environment_builder runs it.
// Flat walls are decimation's worst case (issue 14: 89 s with quadric decimation).

#include <benchmark/benchmark.h>

#include "geometry/mesh_refinement.hpp"
#include "ingest/airway_surface.hpp"
#include "ingest/surface_tools.hpp"

namespace {

using namespace bullseye;

LabelVolume flatLumen() {
  GridGeometry g;
  g.size = {200, 200, 30};
  g.spacing = {0.5, 0.5, 0.5};
  g.origin = {-49.75, -49.75, -10.0};
  LabelVolume lumen(g, 0);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i)
        lumen.at(i, j, k) = 1;
  return lumen;
}

void BM_SurfaceStageFlatWall100mm(benchmark::State& state) {
  const LabelVolume lumen = flatLumen();
  std::size_t triangles = 0;
  for (auto _ : state) {
    TriangleMesh mesh = pipeline::extractLabelSurface(lumen);
    pipeline::orientOutOfLumen(mesh, lumen, 0.6);
    mesh = subdivideLongEdges(std::move(mesh), 2.0 * lumen.grid.spacing.minCoeff());
    triangles = mesh.triangleCount();
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_SurfaceStageFlatWall100mm)->Unit(benchmark::kMillisecond);

}  // namespace
