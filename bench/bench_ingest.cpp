// The surface stage of ingest on a flat airway wall: a 100 x 100 mm block of lumen at
// 0.5 mm voxels (200 x 200 x 30), through flying edges, smoothing, decimation,
// orientation and the insertion surface's edge cap, as environment_builder runs it.
// Flat walls are decimation's worst case (issue 14: 89 s with quadric decimation).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <optional>

#include "geometry/mesh_refinement.hpp"
#include "ingest/airway_surface.hpp"
#include "ingest/image_io.hpp"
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

// The overview's vessel mesh of Med-RAD Patient 1 (BULLSEYE_MEDRAD_DIR), as
// render_inputs builds it: the long pole of a cold `plan` with render (issue 14).
// Arg 0: all stages; 1: without decimation; 2: without smoothing and decimation;
// 3: all stages in 4 slabs on 2 threads (extractLabelSurfaces).
const LabelVolume* medradVessels() {
  static const std::optional<LabelVolume> vessels = []() -> std::optional<LabelVolume> {
    const char* dir = std::getenv("BULLSEYE_MEDRAD_DIR");
    const std::filesystem::path file =
        std::filesystem::path(dir ? dir : "../shared/data/medrad-lungs") / "Patient1" /
        "vessels.nii.gz";
    if (!std::filesystem::exists(file))
      return std::nullopt;
    return pipeline::readLabelVolume(file);
  }();
  return vessels ? &*vessels : nullptr;
}

void BM_VesselViewMeshMedRadPatient1(benchmark::State& state) {
  const LabelVolume* vessels = medradVessels();
  if (!vessels) {
    state.SkipWithError("Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)");
    return;
  }
  pipeline::LabelSurfaceOptions options;
  const int variant = static_cast<int>(state.range(0));
  options.target_edge_mm = variant == 1 || variant == 2 ? 0.0 : 1.0;
  options.smoothing_iterations = variant == 2 ? 0 : options.smoothing_iterations;
  options.slabs = variant == 3 ? 4 : 1;
  pipeline::LabelSurfaceStats stats;
  std::size_t triangles = 0;
  for (auto _ : state) {
    const TriangleMesh mesh =
        variant == 3 ? std::move(pipeline::extractLabelSurfaces({{vessels, options}}, 2).front())
                     : pipeline::extractLabelSurface(*vessels, options, &stats);
    triangles = mesh.triangleCount();
  }
  state.counters["raw_triangles"] = static_cast<double>(stats.raw_triangles);
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_VesselViewMeshMedRadPatient1)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
