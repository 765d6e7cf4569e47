#include "outputs/case_outputs.hpp"

#include "file_output.hpp"
#include "report/render_results.hpp"
#include "report/report.hpp"
#include "report/view_anatomy.hpp"

namespace bullseye::pipeline {

namespace {

// Every string in `j` that names a path under `from` names it under `to` instead.
void relocatePaths(nlohmann::json& j, const std::string& from, const std::string& to) {
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
      s.replace(at, from.size(), to);
    j = s;
  } else if (j.is_structured()) {
    for (auto& item : j)
      relocatePaths(item, from, to);
  }
}

// The render options writeCaseOutputs renders with.
RenderOptions caseRenderOptions(const CaseFile& case_file, const CaseOutputOptions& options) {
  RenderOptions render;
  render.width = options.image_size;
  render.height = options.image_size;
  render.inputs.case_file = case_file.source;
  render.inputs.environment = options.environment;
  render.inputs.views = options.views;
  return render;
}

}  // namespace

std::shared_ptr<ViewAnatomyPrefetch> startViewAnatomy(const CaseFile& case_file,
                                                      const CaseOutputOptions& options) {
  if (!options.render)
    return nullptr;
  RenderInputOptions inputs = caseRenderOptions(case_file, options).inputs;
  inputs.views = nullptr;
  return std::make_shared<ViewAnatomyPrefetch>(case_file, std::move(inputs));
}

BuiltEnvironment buildCaseEnvironment(const CaseFile& case_file, EnvironmentBuildOptions build,
                                      CaseOutputOptions& outputs) {
  outputs.views = startViewAnatomy(case_file, outputs);
  if (outputs.views) {
    build.on_labels_read = [views = outputs.views.get(), chained = build.on_labels_read] {
      views->start();
      if (chained)
        chained();
    };
  }
  BuiltEnvironment environment = buildEnvironment(case_file, build);
  // Should a build not call the hook, the views begin now.
  if (outputs.views)
    outputs.views->start();
  for (const Target& target : environment.targets) {
    if (!target.unplannable_reason.empty() && outputs.on_warning)
      outputs.on_warning("target '" + target.name +
                         "' will not be planned: " + target.unplannable_reason);
  }
  return environment;
}

CaseOutputSummary writeCaseOutputs(const std::filesystem::path& folder, const CaseFile& case_file,
                                   BuiltEnvironment environment, const PlanJobOptions& options,
                                   const std::vector<TargetOutcome>& outcomes,
                                   const CaseOutputOptions& output_options) {
  const auto step = [&](const std::string& name) {
    if (output_options.on_step)
      output_options.on_step(name);
  };
  CaseOutputSummary summary;
  summary.unplanned = writePlanFiles(folder, environment, outcomes);
  summary.results =
      resultsJson(case_file, environment, options, outcomes, output_options.libraries);
  if (!output_options.staging_dir.empty() && !output_options.final_dir.empty()) {
    relocatePaths(summary.results, output_options.staging_dir.string(),
                  output_options.final_dir.string());
  }
  writeFileAtomically(folder / "results.json", summary.results.dump(1) + "\n");
  environment.environment.clearance.reset();
  environment.structures.reset();

  if (output_options.render) {
    step("rendering");
    RenderOptions render = caseRenderOptions(case_file, output_options);
    render.inputs.surface = environment.environment.surface;
    try {
      const nlohmann::json index = renderResults(summary.results, render, folder / "renders");
      summary.rendered = true;
      for (const auto& problem : index["cache_problems"])
        if (output_options.on_warning)
          output_options.on_warning("environment cache: " + problem.get<std::string>());
    } catch (const render::RenderError& e) {
      // The plans stand without pictures: the report says "image not rendered".
      if (output_options.on_warning)
        output_options.on_warning(std::string("no images rendered: ") + e.what());
    }
  }
  if (output_options.report) {
    step("report");
    ReportFolderOptions report;
    if (summary.rendered)
      report.renders = folder / "renders";
    report.airway = &environment.environment.surface->mesh();
    summary.export_files = writeReportFolder(folder, summary.results, report).exports.size();
  }
  return summary;
}

}  // namespace bullseye::pipeline
