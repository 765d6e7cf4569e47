#include <iostream>
#include <memory>
#include <string>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "errors.hpp"
#include "formats/results_document.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "jobs/result_check.hpp"

namespace bullseye::cli {

namespace {

struct VerifyOptions {
  std::string result;
  pipeline::ResultCheckOptions check;
  CacheFlags cache;
};

int runVerify(const VerifyOptions& o) {
  const pipeline::ResultsDocument results = pipeline::readResultsFile(o.result);
  if (results.case_file.empty())
    throw InputError(o.result + ": case_file: missing (verify reloads the case it names)");
  const pipeline::CaseFile case_file = pipeline::loadCaseFile(results.case_file);
  // The file's U and R are recomputed from its plan in the environment the planner
  // used (the distance field); the witnesses are checked against an independent
  // clearance: the exact k-d tree over obstacle voxels.
  const pipeline::BuiltEnvironment planned =
      pipeline::buildEnvironment(case_file, o.cache.options());
  reportCacheProblems(planned);
  pipeline::EnvironmentBuildOptions build;
  build.clearance = pipeline::ClearanceKind::KdTree;
  const pipeline::BuiltEnvironment exact = pipeline::buildEnvironment(case_file, build);
  const pipeline::ResultCheck check =
      pipeline::checkResults(results, planned, exact, o.check, std::cout);
  if (check.failures() > 0) {
    std::cerr << "bullseye: verify: the guarantee failed for " << check.failures()
              << " target(s)\n";
    return kExitInternalError;
  }
  return kExitOk;
}

}  // namespace

void addVerifyCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<VerifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Check a result: recompute U and R from its plans, find a witness plan from "
      "sampled points of U (by area and on its rim), and check the circle R promises: "
      "sampled wall points within R of p1 must be certified and have a witness; the "
      "same for the start region of many plans (U* and R*, recomputed from its plans), "
      "each point by the plan it names");
  cmd->add_option("result", o->result, "Result file written by evaluate or plan")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--samples", o->check.samples, "Points of U to sample per target (by area)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--rim-samples", o->check.rim_samples,
                  "More points on U's rim (the triangles next to its frontier)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--circle-samples", o->check.circle_samples,
                  "Wall points to sample inside the circle of R, R* and each R(alpha) and "
                  "R*(alpha): each must be certified and have a witness")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--seed", o->check.seed, "Sampling seed")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--monte-carlo", o->check.monte_carlo,
                "Also estimate U, R and each U(alpha), R(alpha) by Monte Carlo (the wall searched "
                "from p1 triangle by triangle, headings sampled, a witness sought from each) and "
                "compare");
  cmd->add_option("--monte-carlo-headings", o->check.monte_carlo_options.headings,
                  "Headings tried per wall point for --monte-carlo")
      ->check(CLI::Range(1, 10000));
  o->cache.add(*cmd);
  cmd->callback([o, &exit_code] { exit_code = runVerify(*o); });
}

}  // namespace bullseye::cli
