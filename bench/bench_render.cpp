// Time per planning view at 1024x1024 on the seed-1 phantom with an iteration-budget
// plan (llvmpipe on a CPU machine; the GPU through EGL's device platform elsewhere).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/phantom.hpp"
#include "jobs/planning_job.hpp"
#include "offscreen_context.hpp"
#include "report/render_inputs.hpp"
#include "views.hpp"

namespace {

using namespace bullseye;

struct World {
  std::unique_ptr<render::OffscreenContext> context;
  pipeline::RenderInputs inputs;
};

World& world() {
  static World* w = [] {
    unsetenv("DISPLAY");
    auto* out = new World;
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / "bullseye-bench-render-phantom";
    pipeline::PhantomOptions phantom_options;
    phantom_options.write_dicom = false;
    phantom_options.write_nrrd = false;
    pipeline::writePhantom(pipeline::generatePhantom(phantom_options), dir, phantom_options);
    const pipeline::CaseFile case_file = pipeline::loadCaseFile(dir / "case.yaml");
    const pipeline::BuiltEnvironment built = pipeline::buildEnvironment(case_file);
    pipeline::PlanJobOptions options = pipeline::planJobOptionsFromCase(case_file);
    options.max_iterations = 3000;
    options.budget_s = 1000.0;
    const auto results =
        pipeline::resultsJson(case_file, built, options, pipeline::planTargets(built, options));
    out->inputs = pipeline::loadRenderInputs(results);
    out->context = render::OffscreenContext::create(1024, 1024);
    return out;
  }();
  return *w;
}

void BM_Bullseye(benchmark::State& state) {
  World& w = world();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        render::renderBullseye(*w.context, w.inputs.anatomy, w.inputs.targets.front()));
}
void BM_Overview(benchmark::State& state) {
  World& w = world();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        render::renderOverview(*w.context, w.inputs.anatomy, w.inputs.targets.front()));
}
void BM_Slices(benchmark::State& state) {
  World& w = world();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        render::renderSlices(*w.context, w.inputs.anatomy, w.inputs.targets.front()));
}
void BM_Chart(benchmark::State& state) {
  World& w = world();
  for (auto _ : state)
    benchmark::DoNotOptimize(render::renderConvergence(*w.context, w.inputs.targets.front()));
}

BENCHMARK(BM_Bullseye)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Overview)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Slices)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Chart)->Unit(benchmark::kMillisecond);

}  // namespace
