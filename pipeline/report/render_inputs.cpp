#include "report/render_inputs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "formats/results_document.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/environment_cache.hpp"
#include "ingest/image_io.hpp"
#include "report/view_anatomy.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

template <typename T>
std::shared_ptr<const T> share(T value) {
  return std::make_shared<const T>(std::move(value));
}

}  // namespace

render::TargetScene targetSceneFromRecord(const TargetRecord& t) {
  render::TargetScene scene;
  scene.name = t.name;
  scene.target = t.target_ras;
  scene.status = t.status;
  if (!t.history.empty()) {
    render::HistorySeries series;
    series.label = scene.name;
    for (const HistoryRecord& h : t.history)
      series.points.emplace_back(h.seconds, h.best_radius_mm);
    // The best R holds until the search ends.
    const double end = t.seconds.value_or(0.0);
    if (end > series.points.back().first)
      series.points.emplace_back(end, series.points.back().second);
    scene.history.push_back(std::move(series));
  }
  if (!t.plan || !t.evaluation)
    return scene;
  scene.plan = t.plan->plan;
  const EvaluationRecord& e = *t.evaluation;
  scene.robustness_radius_mm = e.radius_mm;
  scene.insertion_point = e.insertion_point;
  scene.insertion_normal = e.insertion_normal;
  scene.insertion_direction = e.insertion_direction;
  scene.valid_triangles = e.valid_triangles;
  scene.boundary_distance_mm = e.boundary_distance_mm;
  for (const ValidPieceRecord& piece : e.valid_pieces)
    scene.valid_pieces.push_back({piece.corners, piece.boundary_distance_mm});
  for (const HeadingRecord& h : e.heading)
    scene.heading_rings.push_back({h.heading_error_deg, h.radius_mm});
  for (const FunnelDiscRecord& d : e.discs)
    scene.funnel.push_back({d.centre, d.tangent, d.radius_mm});
  if (t.route && t.route->found && t.route->centreline.size() >= 2) {
    scene.route_centreline = t.route->centreline;
    for (const RouteRecord::Fork& fork : t.route->forks)
      scene.route_forks.push_back({static_cast<std::size_t>(fork.index), fork.generation});
    scene.route_generation = t.route->generation;
  }
  if (t.start_region) {
    const StartRegionRecord& r = *t.start_region;
    render::TargetScene::StartRegion region;
    region.centre = r.centre;
    region.normal = r.centre_normal;
    region.radius_mm = r.surface.radius_mm;
    region.centre_plan = r.centre_plan;
    region.plans = static_cast<int>(r.plans.size());
    region.triangles = r.surface.valid_triangles;
    region.triangle_plans = r.surface.triangle_plans;
    for (const RegionPieceRecord& piece : r.surface.valid_pieces)
      region.pieces.push_back({piece.corners, piece.plan});
    scene.start_region = std::move(region);
  }
  return scene;
}

RenderInputs loadRenderInputs(const json& results, const RenderInputOptions& options,
                              const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  const ResultsDocument document = readResultsDocument(results, source);
  RenderInputs inputs;
  for (const TargetRecord& t : document.targets)
    inputs.targets.push_back(targetSceneFromRecord(t));

  std::filesystem::path case_path = options.case_file;
  if (case_path.empty()) {
    if (document.case_file.empty())
      throw InputError(source + ": case_file: missing (pass the case file explicitly)");
    case_path = document.case_file;
  }
  const CaseFile case_file = loadCaseFile(case_path);
  // The insertion surface exactly as the planner built it: U's ids index it.
  std::shared_ptr<const InsertionSurface> surface = options.surface;
  if (!surface) {
    std::string problem;
    surface = loadInsertionSurface(case_file, options.environment, &problem);
    if (!problem.empty())
      inputs.cache_problems.push_back(problem);
  }
  // U's triangle ids only mean something on the surface the planner saw: another
  // case, or another version's mesh, would colour the wrong wall.
  const std::optional<std::size_t> recorded = document.environment.surface_triangles;
  if (recorded && *recorded != surface->triangleCount()) {
    throw InputError(source + ": environment.surface_triangles: " + std::to_string(*recorded) +
                     ", but the insertion surface of " + case_path.string() + " has " +
                     std::to_string(surface->triangleCount()) +
                     " triangles (another case, or another version of bullseye?)");
  }
  inputs.anatomy.airway_wall = std::shared_ptr<const TriangleMesh>(surface, &surface->mesh());

  if (options.views &&
      (options.views->caseFile().source.lexically_normal() != case_file.source.lexically_normal() ||
       options.views->options().lung_edge_mm != options.lung_edge_mm ||
       options.views->options().vessel_edge_mm != options.vessel_edge_mm ||
       options.views->options().environment.cache_dir != options.environment.cache_dir))
    throw std::logic_error("the view anatomy was started for another case or other settings");
  if (options.load_volumes || options.build_meshes) {
    CachedViewAnatomy views = options.views
                                  ? options.views->take(inputs.cache_problems)
                                  : loadViewAnatomy(case_file, options, inputs.cache_problems);
    if (options.build_meshes) {
      inputs.anatomy.lung = share(std::move(views.lung_mesh));
      inputs.anatomy.vessels = share(std::move(views.vessel_mesh));
    }
    if (options.load_volumes) {
      inputs.anatomy.slice_labels = share(std::move(views.slice_labels));
      if (case_file.ct) {
        ImageReadOptions ct_read;
        ct_read.max_voxels = case_file.limits.max_voxels;
        ct_read.dicom_series_uid = case_file.ct_series_uid;
        inputs.anatomy.ct = share(readScalarVolume(*case_file.ct, ct_read));
      }
    }
  }
  inputs.load_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return inputs;
}

}  // namespace bullseye::pipeline
