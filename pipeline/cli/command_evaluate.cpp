#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "cli/versions.hpp"
#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "formats/result_json.hpp"
#include "formats/staged_output.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "jobs/planning_job.hpp"

namespace bullseye::cli {

namespace {

struct EvaluateOptions {
  std::string case_file;
  std::string plan;
  std::string out;
  CacheFlags cache;
};

void runEvaluate(const EvaluateOptions& o) {
  const pipeline::CaseFile case_file = pipeline::loadCaseFile(o.case_file);
  const pipeline::PlanFile plan = pipeline::readPlanFile(o.plan);
  const pipeline::BuiltEnvironment env = pipeline::buildEnvironment(case_file, o.cache.options());
  reportCacheProblems(env);
  const pipeline::PlanJobOptions options =
      pipeline::withAimingAxes(pipeline::planJobOptionsFromCase(case_file), env);
  const NeedleParameters& needle = env.environment.needle;
  if (plan.needle.min_radius_mm != needle.min_radius_mm ||
      plan.needle.diameter_mm != needle.diameter_mm ||
      plan.needle.max_length_mm != needle.max_length_mm) {
    throw InputError(o.plan + ": needle: differs from the case's needle in " +
                     case_file.source.string());
  }
  try {
    plan.plan.validate(needle, PlanTolerances{1e-3, 1e-4, 1e-6, 1e-6});
  } catch (const std::invalid_argument& e) {
    throw InputError(o.plan + ": sections: " + e.what());
  }
  const PlanEvaluation evaluation = evaluatePlan(plan.plan, env.environment, options.evaluation);

  nlohmann::json target = {
      {"name", std::filesystem::path(o.plan).stem().string()},
      {"target_ras", pipeline::toJson(plan.target_ras)},
      {"status", "evaluated"},
      {"best_radius_mm", evaluation.funnel.plan_collides ? 0.0 : evaluation.radius.radius_mm},
      {"plan", pipeline::planToJson(plan.plan, needle, plan.target_ras)},
      {"evaluation", pipeline::evaluationToJson(evaluation)}};
  std::vector<pipeline::TargetOutcome> none;
  nlohmann::json result = pipeline::resultsJson(case_file, env, options, none, libraryVersions());
  result["targets"] = nlohmann::json::array({target});
  pipeline::summarizeTargets(result);
  const std::filesystem::path out(o.out);
  if (out.has_parent_path())
    std::filesystem::create_directories(out.parent_path());
  pipeline::writeFileAtomically(out, result.dump(1) + "\n");

  std::cout << std::fixed << std::setprecision(3) << "R = " << evaluation.radius.radius_mm
            << " mm (limited by " << pipeline::toString(evaluation.radius.limited_by)
            << "), U: " << evaluation.surface.valid_triangles.size() << " triangles, "
            << evaluation.surface.valid_area_mm2 << " mm^2; funnel radius at p_1 "
            << evaluation.funnel.atInsertion().radius << " mm\n"
            << "p_1 = (" << evaluation.surface.insertion_point.transpose() << ") RAS mm, "
            << evaluation.funnel_ms << " ms funnel + " << evaluation.search_ms << " ms search + "
            << evaluation.metric_ms << " ms R\n";
  if (evaluation.funnel.plan_collides) {
    std::cout << "warning: the plan itself comes closer to an obstacle than the needle radius (min "
                 "clearance "
              << evaluation.funnel.min_plan_clearance << " mm)\n";
  }
  std::cout << "Wrote " << out.string() << '\n';
}

}  // namespace

void addEvaluateCommand(CLI::App& app) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Compute the funnel, the valid insertion surface U and R for a plan");
  cmd->add_option("case", o->case_file, "Case file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--plan", o->plan, "Plan file (bullseye-plan/1 JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Result file (JSON)")->required();
  o->cache.add(*cmd);
  cmd->callback([o] { runEvaluate(*o); });
}

}  // namespace bullseye::cli
