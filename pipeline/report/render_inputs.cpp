#include "report/render_inputs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "ingest/airway_surface.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/environment_cache.hpp"
#include "ingest/image_io.hpp"
#include "parallel_for.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

Eigen::Vector3d vectorField(const json& parent, const char* key, const std::string& where) {
  const auto it = parent.find(key);
  if (it == parent.end() || !it->is_array() || it->size() != 3)
    throw InputError(where + "." + key + ": expected three numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const json& x = (*it)[static_cast<std::size_t>(i)];
    if (!x.is_number())
      throw InputError(where + "." + key + ": expected three numbers");
    v[i] = x.get<double>();
  }
  return v;
}

LabelVolume readLabel(const LabelSource& source, const ImageReadOptions& options) {
  return source.segment.empty() ? readLabelVolume(source.file, options)
                                : readSegment(source.file, source.segment, options);
}

template <typename T>
std::shared_ptr<const T> share(T value) {
  return std::make_shared<const T>(std::move(value));
}

// The view anatomy from the case: its lung, vessel and airway maps read (in
// parallel), and the lung and vessels meshed. `everything` also builds what the
// options do not ask for (to fill the cache).
CachedViewAnatomy buildViewAnatomy(const CaseFile& case_file, const RenderInputOptions& options,
                                   bool everything) {
  ImageReadOptions read;
  read.max_voxels = case_file.limits.max_voxels;
  CachedViewAnatomy views;
  const bool volumes = everything || options.load_volumes;
  const bool meshes = everything || options.build_meshes;
  const std::vector<std::pair<const LabelSource*, LabelVolume*>> maps = {
      {&case_file.lung, &views.lung},
      {&case_file.vessels, &views.vessels},
      {&case_file.airways, &views.airways}};
  // The lung and vessel maps always (the meshes need them), the airways for slices.
  parallelFor(volumes ? maps.size() : 2, options.environment.threads,
              [&](std::size_t i) { *maps[i].second = readLabel(*maps[i].first, read); });
  if (meshes) {
    LabelSurfaceOptions lung_mesh;
    lung_mesh.target_edge_mm = options.lung_edge_mm;
    lung_mesh.max_reduction = 0.97;
    // A translucent context surface at ~2 mm edges: contour blocks no wider than
    // that edge (2 x 2 x 2 on Med-RAD, single voxels on the small phantom).
    lung_mesh.sample_step = std::max(
        1, static_cast<int>(std::floor(options.lung_edge_mm / views.lung.grid.spacing.maxCoeff())));
    LabelSurfaceOptions vessel_mesh;
    vessel_mesh.target_edge_mm = options.vessel_edge_mm;
    std::vector<TriangleMesh> surfaces = extractLabelSurfaces(
        {{&views.lung, lung_mesh}, {&views.vessels, vessel_mesh}}, options.environment.threads);
    views.lung_mesh = std::move(surfaces[0]);
    views.vessel_mesh = std::move(surfaces[1]);
  }
  return views;
}

// From the environment cache when it holds this case's view anatomy, else built
// and stored there. A cache that cannot be written only costs the next run.
CachedViewAnatomy loadViewAnatomy(const CaseFile& case_file, const RenderInputOptions& options,
                                  std::vector<std::string>& cache_problems) {
  const EnvironmentBuildOptions& environment = options.environment;
  if (environment.cache_dir.empty())
    return buildViewAnatomy(case_file, options, false);
  const EnvironmentCache cache(environment.cache_dir, environment.cache_max_bytes);
  const std::string key = viewAnatomyCacheKey(anatomyCacheKey(case_file, environment),
                                              options.lung_edge_mm, options.vessel_edge_mm);
  std::string problem;
  std::optional<CachedViewAnatomy> cached = cache.loadViews(key, &problem);
  if (!problem.empty())
    cache_problems.push_back(problem);
  if (cached)
    return std::move(*cached);
  CachedViewAnatomy views = buildViewAnatomy(case_file, options, true);
  try {
    cache.storeViews(key, views);
  } catch (const OutputError&) {
    // Not stored: the next render reads and meshes again, this one is complete.
  }
  return views;
}

}  // namespace

render::TargetScene targetSceneFromJson(const json& t, const std::string& where) {
  if (!t.is_object())
    throw InputError(where + ": expected an object");
  render::TargetScene scene;
  scene.name = t.value("name", std::string("target"));
  scene.target = vectorField(t, "target_ras", where);
  scene.status = t.value("status", std::string());
  try {
    const auto history = t.find("history");
    if (history != t.end() && history->is_array()) {
      render::HistorySeries series;
      series.label = scene.name;
      for (const json& h : *history)
        series.points.emplace_back(h.at("seconds").get<double>(),
                                   h.at("best_radius_mm").get<double>());
      // The best R holds until the search ends.
      const double end = t.value("seconds", 0.0);
      if (!series.points.empty() && end > series.points.back().first)
        series.points.emplace_back(end, series.points.back().second);
      scene.history.push_back(std::move(series));
    }
  } catch (const json::exception& e) {
    throw InputError(where + ".history: " + e.what());
  }
  const auto plan = t.find("plan");
  const auto evaluation = t.find("evaluation");
  if (plan == t.end() || plan->is_null() || evaluation == t.end() || evaluation->is_null())
    return scene;
  scene.plan = planFromJson(*plan, where + ".plan").plan;
  const json& e = *evaluation;
  const std::string ew = where + ".evaluation";
  try {
    scene.robustness_radius_mm = e.at("robustness_radius_mm").get<double>();
    scene.insertion_point = vectorField(e, "insertion_point_ras", ew);
    scene.insertion_normal = vectorField(e, "insertion_normal_ras", ew);
    scene.insertion_direction = vectorField(e, "insertion_direction_ras", ew);
    scene.valid_triangles = e.at("valid_triangles").get<std::vector<int>>();
    scene.boundary_distance_mm = e.at("valid_boundary_distance_mm").get<std::vector<double>>();
    if (scene.valid_triangles.size() != scene.boundary_distance_mm.size())
      throw InputError(ew + ": valid_triangles and valid_boundary_distance_mm differ in length");
    for (const json& d : e.at("funnel").at("discs")) {
      render::FunnelDisc disc;
      disc.centre = vectorField(d, "centre_ras", ew + ".funnel.discs[]");
      disc.tangent = vectorField(d, "tangent", ew + ".funnel.discs[]");
      disc.radius_mm = d.at("radius_mm").get<double>();
      scene.funnel.push_back(disc);
    }
  } catch (const json::exception& ex) {
    throw InputError(ew + ": " + ex.what());
  }
  return scene;
}

RenderInputs loadRenderInputs(const json& results, const RenderInputOptions& options,
                              const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  if (!results.is_object() || results.value("format", std::string()) != "bullseye-results/1")
    throw InputError(source + ": format: expected \"bullseye-results/1\"");
  RenderInputs inputs;
  const auto targets = results.find("targets");
  if (targets == results.end() || !targets->is_array())
    throw InputError(source + ": targets: expected an array");
  for (std::size_t i = 0; i < targets->size(); ++i) {
    inputs.targets.push_back(
        targetSceneFromJson((*targets)[i], source + ": targets[" + std::to_string(i) + "]"));
  }

  std::filesystem::path case_path = options.case_file;
  if (case_path.empty()) {
    const auto it = results.find("case_file");
    if (it == results.end() || !it->is_string())
      throw InputError(source + ": case_file: missing (pass the case file explicitly)");
    case_path = it->get<std::string>();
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
  const json* environment = results.contains("environment") ? &results["environment"] : nullptr;
  if (environment != nullptr && environment->contains("surface_triangles")) {
    const json& recorded = (*environment)["surface_triangles"];
    if (!recorded.is_number_unsigned() ||
        recorded.get<std::uint64_t>() != surface->triangleCount()) {
      throw InputError(source + ": environment.surface_triangles: " + recorded.dump() +
                       ", but the insertion surface of " + case_path.string() + " has " +
                       std::to_string(surface->triangleCount()) +
                       " triangles (another case, or another version of bullseye?)");
    }
  }
  inputs.anatomy.airway_wall = std::shared_ptr<const TriangleMesh>(surface, &surface->mesh());

  if (options.load_volumes || options.build_meshes) {
    CachedViewAnatomy views = loadViewAnatomy(case_file, options, inputs.cache_problems);
    if (options.build_meshes) {
      inputs.anatomy.lung = share(std::move(views.lung_mesh));
      inputs.anatomy.vessels = share(std::move(views.vessel_mesh));
    }
    if (options.load_volumes) {
      inputs.anatomy.lung_labels = share(std::move(views.lung));
      inputs.anatomy.vessel_labels = share(std::move(views.vessels));
      inputs.anatomy.airway_labels = share(std::move(views.airways));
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
