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
#include "formats/plan_json.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/environment_cache.hpp"
#include "ingest/image_io.hpp"
#include "report/view_anatomy.hpp"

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

template <typename T>
std::shared_ptr<const T> share(T value) {
  return std::make_shared<const T>(std::move(value));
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
    // Results from before the closed wall search have no pieces.
    const auto pieces = e.find("valid_pieces");
    if (pieces != e.end() && pieces->is_array()) {
      for (const json& piece : *pieces) {
        const json& corners = piece.at("corners_ras");
        if (!corners.is_array() || corners.size() != 3)
          throw InputError(ew + ".valid_pieces[].corners_ras: expected three corners");
        render::TargetScene::ValidPiece v;
        for (std::size_t k = 0; k < 3; ++k) {
          const json& c = corners[k];
          if (!c.is_array() || c.size() != 3 || !c[0].is_number() || !c[1].is_number() ||
              !c[2].is_number())
            throw InputError(ew + ".valid_pieces[].corners_ras: expected three numbers a corner");
          v.corners[k] =
              Eigen::Vector3d(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
        }
        v.boundary_distance_mm = piece.at("boundary_distance_mm").get<double>();
        scene.valid_pieces.push_back(v);
      }
    }
    const auto rings = e.find("heading_robustness");
    if (rings != e.end() && rings->is_array()) {
      for (const json& h : *rings)
        scene.heading_rings.push_back(
            {h.at("heading_error_deg").get<double>(), h.at("robustness_radius_mm").get<double>()});
    }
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
