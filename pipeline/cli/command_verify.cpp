#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "case_file.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "environment_builder.hpp"
#include "errors.hpp"
#include "plan_json.hpp"
#include "robustness/guarantee_check.hpp"

namespace bullseye::cli {

namespace {

struct VerifyOptions {
  std::string result;
  int samples = 200;
  long long seed = 1;
};

int runVerify(const VerifyOptions& o) {
  const nlohmann::json result = pipeline::readJsonFile(o.result);
  if (result.value("format", "") != "bullseye-results/1") {
    throw InputError(o.result + ": format: expected \"bullseye-results/1\"");
  }
  const pipeline::CaseFile case_file =
      pipeline::loadCaseFile(result.at("case_file").get<std::string>());
  // The witnesses are checked against an independent clearance: the exact k-d tree
  // over obstacle voxels, not the interpolated field the funnel used.
  pipeline::EnvironmentBuildOptions build;
  build.clearance = pipeline::ClearanceKind::KdTree;
  const pipeline::BuiltEnvironment env = pipeline::buildEnvironment(case_file, build);
  const auto expected_triangles =
      result.at("environment").at("surface_triangles").get<std::size_t>();
  if (env.environment.surface->triangleCount() != expected_triangles) {
    throw InputError(
        o.result + ": environment.surface_triangles: " + std::to_string(expected_triangles) +
        " in the result, but the case now gives " +
        std::to_string(env.environment.surface->triangleCount()) + " (the case changed)");
  }
  const double angle = result.at("options").value("max_insertion_angle_deg", 90.0);

  int failures = 0;
  for (const auto& target : result.at("targets")) {
    const std::string name = target.value("name", "?");
    if (target.at("plan").is_null() || target.at("evaluation").is_null()) {
      std::cout << name << ": no plan to verify\n";
      continue;
    }
    const pipeline::PlanFile plan =
        pipeline::planFromJson(target.at("plan"), o.result + ": " + name + ".plan");
    ValidInsertionSurface valid;
    valid.valid_triangles = target.at("evaluation").at("valid_triangles").get<std::vector<int>>();
    GuaranteeCheckOptions options;
    options.samples = o.samples;
    options.seed = static_cast<std::uint64_t>(o.seed);
    options.max_insertion_angle_deg = angle;
    options.safety_margin_mm = result.value("safety_margin_mm", 0.0);
    const GuaranteeReport report =
        checkGuarantee(plan.plan, valid, *env.environment.surface, *env.environment.clearance,
                       env.environment.needle, options);
    std::cout << name << ": " << report.witnessed << " of " << report.sampled
              << " sampled points of U have a witness (" << std::fixed << std::setprecision(1)
              << 100.0 * report.fraction() << "%), worst witness clearance " << std::setprecision(3)
              << report.worst_witness_clearance_mm << " mm\n";
    for (const WitnessSample& s : report.samples) {
      if (!s.found) {
        std::cout << "  no witness from (" << s.point.transpose()
                  << ") RAS mm; joins rejected: " << s.rejected.behind_or_too_tight
                  << " too tight, " << s.rejected.insertion_angle << " insertion angle, "
                  << s.rejected.collision << " collision, " << s.rejected.too_long << " too long\n";
      }
    }
    if (report.witnessed != report.sampled)
      ++failures;
  }
  if (failures > 0) {
    std::cerr << "bullseye: verify: the guarantee failed for " << failures << " target(s)\n";
    return kExitInternalError;
  }
  return kExitOk;
}

}  // namespace

void addVerifyCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<VerifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Check the funnel's guarantee empirically: a witness plan from sampled points of U");
  cmd->add_option("result", o->result, "Result file written by evaluate or plan")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--samples", o->samples, "Points of U to sample per target")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o->seed, "Sampling seed")->check(CLI::NonNegativeNumber);
  cmd->callback([o, &exit_code] { exit_code = runVerify(*o); });
}

}  // namespace bullseye::cli
