#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "jobs/planning_job.hpp"

namespace bullseye::pipeline {

class ViewAnatomyPrefetch;

struct CaseOutputOptions {
  bool render = true;         // FOLDER/renders/ (PNG views + index.json)
  bool report = true;         // FOLDER/report.html and FOLDER/exports/
  int image_size = 1024;      // width and height of each rendered view, pixels
  LibraryVersions libraries;  // what results.json says bullseye was built with
  // How the environment was built: the views read their anatomy from its cache.
  EnvironmentBuildOptions environment;
  // Where the results name a path under `staging_dir`, they name it under
  // `final_dir` instead: the folder is written in a StagedOutput and renamed.
  std::filesystem::path staging_dir;
  std::filesystem::path final_dir;
  // Told each step as it starts ("rendering", "report"), and every warning (no
  // OpenGL context: the report then says "image not rendered").
  std::function<void(const std::string& step)> on_step;
  std::function<void(const std::string& warning)> on_warning;
  // The views' anatomy, started by startViewAnatomy before the environment was
  // built; null: loaded when rendering.
  std::shared_ptr<ViewAnatomyPrefetch> views;
};

// Starts reading and meshing the anatomy the views show, in the background and in
// the idle scheduling class (report/view_anatomy.hpp), so that it overlaps the
// ingest: call it before buildEnvironment and put the result in `options.views`.
// Null when `options.render` is off.
std::shared_ptr<ViewAnatomyPrefetch> startViewAnatomy(const CaseFile& case_file,
                                                      const CaseOutputOptions& options);

// buildEnvironment for a case whose outputs writeCaseOutputs will write, with the
// views' anatomy started in the background (startViewAnatomy, into `outputs.views`)
// once the ingest has read its own label maps (`build.on_labels_read`, which it
// chains): `plan` and `demo` alike.
BuiltEnvironment buildCaseEnvironment(const CaseFile& case_file, EnvironmentBuildOptions build,
                                      CaseOutputOptions& outputs);

struct CaseOutputSummary {
  nlohmann::json results;  // as written to FOLDER/results.json
  int unplanned = 0;       // targets without a plan
  bool rendered = false;
  std::size_t export_files = 0;
};

// The one sequence that writes a planned case's outputs into FOLDER (a
// StagedOutput's dir()), for `plan` and `demo` alike: FOLDER/plans/, results.json,
// renders/, report.html and exports/. A missing OpenGL context is a warning, every
// other failure throws (InputError, OutputError) and leaves FOLDER to be discarded.
// It takes the environment: once results.json is written, the distance field and
// the structure masks are released (when nothing else holds them) before the views
// are rendered, which need only the insertion surface: about 0.5 GB on a Med-RAD
// lung, that would otherwise sit under the render's own peak.
CaseOutputSummary writeCaseOutputs(const std::filesystem::path& folder, const CaseFile& case_file,
                                   BuiltEnvironment environment, const PlanJobOptions& options,
                                   const std::vector<TargetOutcome>& outcomes,
                                   const CaseOutputOptions& output_options = {});

}  // namespace bullseye::pipeline
