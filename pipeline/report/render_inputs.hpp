#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "env/insertion_surface.hpp"
#include "formats/results_document.hpp"
#include "ingest/environment_builder.hpp"
#include "scene.hpp"

namespace bullseye::pipeline {

class ViewAnatomyPrefetch;

// What the planning views need, loaded from a results.json ("bullseye-results/1")
// and the case it names: the insertion surface exactly as the planner built it (U's
// triangle ids index it), lung and vessel meshes from the label maps, the CT and the
// label volumes, and one TargetScene per target.
struct RenderInputOptions {
  // The case file; empty takes results["case_file"].
  std::filesystem::path case_file;
  // The insertion surface the planner built for this result, when the caller has
  // it (plan, demo): rebuilding it from the case would cost a whole ingest (about
  // 10 s on Med-RAD). Null: rebuild it from the case.
  std::shared_ptr<const InsertionSurface> surface;
  // How to rebuild it. With a cache folder, the surface, the lung and vessel meshes
  // and the label maps are read back from the environment cache (KEY.bullseye-views
  // entries, docs/environment-cache.md) and stored there on a miss.
  EnvironmentBuildOptions environment;
  bool load_volumes = true;     // CT and label maps (the slice view needs them)
  bool build_meshes = true;     // lung and vessel meshes (the overview needs them)
  double lung_edge_mm = 2.0;    // decimation target of the lung mesh
  double vessel_edge_mm = 1.0;  // decimation target of the vessel mesh
  // The view anatomy (maps and meshes) when it was started in the background before
  // the environment was built, with these same options (view_anatomy.hpp); null:
  // loaded here. Taken once.
  std::shared_ptr<ViewAnatomyPrefetch> views;
};

struct RenderInputs {
  render::AnatomyScene anatomy;
  std::vector<render::TargetScene> targets;
  double load_seconds = 0.0;
  // Damaged environment cache entries met on the way (each rebuilt), for a warning.
  std::vector<std::string> cache_problems;
};

// Throws bullseye::InputError naming `source` and the field for a malformed result,
// and whatever loading the case throws (InputError naming the file).
RenderInputs loadRenderInputs(const nlohmann::json& results, const RenderInputOptions& options = {},
                              const std::string& source = "results.json");

// One target of a results document as a scene (no anatomy needed).
render::TargetScene targetSceneFromRecord(const TargetRecord& target);

}  // namespace bullseye::pipeline
