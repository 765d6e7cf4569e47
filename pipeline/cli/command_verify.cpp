#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>

#include "cli/cache_flags.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "errors.hpp"
#include "formats/plan_json.hpp"
#include "formats/plan_options.hpp"
#include "geometry/angles.hpp"
#include "geometry/random.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "robustness/guarantee_check.hpp"
#include "robustness/heading_certificate.hpp"
#include "robustness/plan_evaluation.hpp"
#include "robustness/radius_claim.hpp"

namespace bullseye::cli {

namespace {

struct VerifyOptions {
  std::string result;
  int samples = 200;
  int rim_samples = 100;
  int circle_samples = 200;
  long long seed = 1;
  bool monte_carlo = false;
  HeadingMonteCarloOptions monte_carlo_options;
  CacheFlags cache;
};

// The Monte-Carlo baseline for R and each R(alpha) in the file: how much of the
// region it finds the certificate recovers, and what each costs.
void reportMonteCarlo(const std::string& name, const nlohmann::json& claimed,
                      const PlanEvaluation& again, const Plan& plan,
                      const pipeline::BuiltEnvironment& env, GuaranteeCheckOptions options,
                      double max_insertion_angle_deg, const HeadingMonteCarloOptions& mc) {
  std::vector<std::tuple<double, double, double>> certified = {
      {0.0, claimed.at("robustness_radius_mm").get<double>(),
       claimed.at("valid_area_mm2").get<double>()}};
  const auto entries = claimed.find("heading_robustness");
  if (entries != claimed.end() && entries->is_array())
    for (const auto& entry : *entries)
      certified.emplace_back(entry.at("heading_error_deg").get<double>(),
                             entry.at("robustness_radius_mm").get<double>(),
                             entry.at("valid_area_mm2").get<double>());
  const double heading_count = static_cast<double>(std::max<std::size_t>(1, again.heading.size()));
  for (const auto& [alpha, radius, area] : certified) {
    // The certificate's time for the same region: U and R, or one R(alpha).
    const double certificate_ms =
        alpha > 0.0 ? again.heading_ms / heading_count : again.search_ms + again.metric_ms;
    if (alpha > 0.0)
      options.max_insertion_angle_deg = max_insertion_angle_deg;
    const HeadingMonteCarloResult r = estimateHeadingRegion(
        plan, again.surface, *env.environment.surface, *env.environment.clearance,
        env.environment.needle, alpha, options, mc);
    std::cout << std::defaultfloat << name << ": Monte-Carlo R(" << alpha << " deg) " << std::fixed
              << std::setprecision(3) << r.radius_mm << " mm, area " << std::setprecision(1)
              << r.area_mm2 << " mm2 (" << r.points << " triangles, " << r.headings << " headings, "
              << std::setprecision(2) << r.seconds << " s); certified R " << std::setprecision(3)
              << radius << " mm (" << std::setprecision(0)
              << (r.radius_mm > 0.0 ? 100.0 * radius / r.radius_mm : 0.0) << "%), area "
              << std::setprecision(1) << area << " mm2 (" << std::setprecision(0)
              << (r.area_mm2 > 0.0 ? 100.0 * area / r.area_mm2 : 0.0) << "%), in "
              << std::setprecision(1) << certificate_ms << " ms\n";
  }
}

// The claim R makes, checked at sampled points of the circle itself: every wall point
// within R of p_1 in the insertion plane, reached along the wall inside the circle,
// must be certified (the funnel's test of that point alone) and have a witness. An R
// that reaches past what was certified, or past an open edge of the wall, fails.
bool verifyRadiusCircle(const std::string& label, double radius_mm,
                        const ValidInsertionSurface& surface, LandingCertificate& certificate,
                        HeadingCertificate* heading, const ValidSurfaceOptions& surface_options,
                        const Plan& plan, const pipeline::BuiltEnvironment& env,
                        const GuaranteeCheckOptions& options, int circle_samples) {
  const InsertionSurface& wall = *env.environment.surface;
  const RadiusCircle circle = findRadiusCircle(
      wall, surface.start_triangle,
      InsertionPlane{surface.insertion_point, surface.insertion_normal}, radius_mm);
  const std::vector<CirclePoint> points =
      sampleRadiusCircle(circle, wall, circle_samples, Random::derive(options.seed, 7));
  bool ok = true;
  if (circle.open_edge_point) {
    std::cout << "  " << label << " reaches past the end of the wall: open edge at ("
              << circle.open_edge_point->transpose() << ") RAS mm, "
              << circle.plane.distance(*circle.open_edge_point) << " mm from p1\n";
    ok = false;
  }
  std::vector<WitnessSample> starts;
  int uncertified = 0;
  for (const CirclePoint& p : points) {
    if (!isCertifiedPoint(certificate, p.point, wall.normal(p.triangle), surface_options,
                          heading)) {
      if (++uncertified <= 5)
        std::cout << "  " << label << " covers a point that is not certified: ("
                  << p.point.transpose() << ") RAS mm, " << p.projected_mm
                  << " mm from p1, triangle " << p.triangle << "\n";
      continue;
    }
    WitnessSample start;
    start.point = p.point;
    start.triangle = p.triangle;
    starts.push_back(std::move(start));
  }
  const GuaranteeReport report = checkWitnesses(
      plan, std::move(starts), wall, *env.environment.clearance, env.environment.needle, options);
  std::cout << "  " << label << " circle: " << std::setprecision(1) << circle.area_mm2
            << " mm2 of wall in " << circle.triangles.size() << " triangles; "
            << points.size() - static_cast<std::size_t>(uncertified) << " of " << points.size()
            << " sampled points inside it certified, " << report.witnessed << " with a witness\n";
  for (const WitnessSample& s : report.samples)
    if (!s.found)
      std::cout << "  " << label << ": no witness from the circle's point (" << s.point.transpose()
                << ") RAS mm\n";
  return ok && uncertified == 0 && report.witnessed == report.sampled;
}

// U(alpha) and R(alpha) as the file claims them, recomputed; then witnesses from
// sampled points of U(alpha) and headings within alpha of the certified one.
bool verifyHeadingErrors(const std::string& name, const nlohmann::json& claimed,
                         const PlanEvaluation& again, const Plan& plan,
                         const pipeline::BuiltEnvironment& env, GuaranteeCheckOptions options,
                         const ValidSurfaceOptions& surface_options, int circle_samples) {
  const double max_insertion_angle_deg = surface_options.max_insertion_angle_deg;
  const auto entries = claimed.find("heading_robustness");
  if (entries == claimed.end() || !entries->is_array())
    return true;  // a result from before heading errors were evaluated
  bool ok = true;
  LandingCertificate landing(again.funnel);
  for (const auto& entry : *entries) {
    const double alpha = entry.at("heading_error_deg").get<double>();
    const auto triangles = entry.at("valid_triangles").get<std::vector<int>>();
    const double radius = entry.at("robustness_radius_mm").get<double>();
    const auto recomputed =
        std::find_if(again.heading.begin(), again.heading.end(),
                     [&](const HeadingRobustness& h) { return h.heading_error_deg == alpha; });
    const bool same = recomputed != again.heading.end() &&
                      recomputed->surface.valid_triangles == triangles &&
                      std::abs(recomputed->radius.radius_mm - radius) <= 1e-6;
    if (!same) {
      std::cout << name << ": U(" << alpha << " deg) or R(" << alpha
                << " deg) differs from the file (" << radius << " mm in the file)\n";
      ok = false;
      continue;
    }
    if (triangles.empty())
      continue;
    HeadingCertificate heading(landing, degreesToRadians(alpha));
    const Funnel& funnel = again.funnel;
    std::size_t hint = 0;
    options.heading_error_deg = alpha;
    options.max_insertion_angle_deg = max_insertion_angle_deg;
    options.certified_heading = [&](const Eigen::Vector3d& point) {
      hint = locateInFunnel(funnel, point, hint).sample;
      // The disc the point lies in, or the nearest certified one beside it.
      for (std::size_t step = 0; step < funnel.samples.size(); ++step) {
        for (const std::size_t k : {hint + step, hint >= step ? hint - step : hint})
          if (k < funnel.samples.size() && heading.disc(k).landing >= 0)
            return heading.certifiedHeading(k, point);
      }
      return funnel.samples[hint].tangent;
    };
    ValidInsertionSurface valid;
    valid.valid_triangles = triangles;
    const GuaranteeReport report =
        checkGuarantee(plan, valid, *env.environment.surface, *env.environment.clearance,
                       env.environment.needle, options);
    int headings = 0;
    int witnessed = 0;
    for (const WitnessSample& s : report.samples) {
      headings += s.headings_checked;
      witnessed += s.headings_witnessed;
    }
    std::cout << std::defaultfloat << name << ": R(" << alpha << " deg) " << std::fixed
              << std::setprecision(3) << radius << " mm (recomputed: same U and R); "
              << report.witnessed << " of " << report.sampled
              << " sampled points of U(alpha) have a witness from every heading "
              << "tried (" << witnessed << " of " << headings << " headings within alpha)\n";
    if (report.witnessed != report.sampled)
      ok = false;
    std::ostringstream label;
    label << "R(" << alpha << " deg)";
    if (!verifyRadiusCircle(label.str(), radius, recomputed->surface, landing, &heading,
                            surface_options, plan, env, options, circle_samples))
      ok = false;
  }
  return ok;
}

int runVerify(const VerifyOptions& o) {
  const nlohmann::json result = pipeline::readJsonFile(o.result);
  if (result.value("format", "") != "bullseye-results/1") {
    throw InputError(o.result + ": format: expected \"bullseye-results/1\"");
  }
  const pipeline::CaseFile case_file =
      pipeline::loadCaseFile(result.at("case_file").get<std::string>());
  // The file's U and R are recomputed from its plan in the environment the planner
  // used (the distance field); the witnesses are checked against an independent
  // clearance: the exact k-d tree over obstacle voxels.
  const pipeline::BuiltEnvironment planned =
      pipeline::buildEnvironment(case_file, o.cache.options());
  reportCacheProblems(planned);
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
  // The evaluation the file was scored with, read through the options' declarations.
  EvaluationOptions evaluation =
      pipeline::planOptionsFromJson(result.at("options"), o.result).evaluation;
  evaluation.heading_errors_deg.push_back(evaluation.scored_heading_error_deg);

  int failures = 0;
  for (const auto& target : result.at("targets")) {
    const std::string name = target.value("name", "?");
    if (target.at("plan").is_null() || target.at("evaluation").is_null()) {
      std::cout << name << ": no plan to verify\n";
      continue;
    }
    const pipeline::PlanFile plan =
        pipeline::planFromJson(target.at("plan"), o.result + ": " + name + ".plan");
    const nlohmann::json& claimed = target.at("evaluation");
    // What the file claims, recomputed: the same U and R, or the target fails.
    const PlanEvaluation again = evaluatePlan(plan.plan, planned.environment, evaluation);
    const auto claimed_triangles = claimed.at("valid_triangles").get<std::vector<int>>();
    const double claimed_radius = claimed.at("robustness_radius_mm").get<double>();
    bool consistent = true;
    if (again.surface.valid_triangles != claimed_triangles) {
      std::cout << name << ": U differs from the file: " << claimed_triangles.size()
                << " triangles in the file, " << again.surface.valid_triangles.size()
                << " recomputed from its plan\n";
      consistent = false;
    }
    const auto claimed_partial = claimed.find("partial_triangles");
    if (claimed_partial != claimed.end() &&
        again.surface.partial_triangles != claimed_partial->get<std::vector<int>>()) {
      std::cout << name << ": U's partly valid triangles differ from the file\n";
      consistent = false;
    }
    if (std::abs(again.radius.radius_mm - claimed_radius) > 1e-6) {
      std::cout << name << ": R differs from the file: " << claimed_radius << " mm in the file, "
                << again.radius.radius_mm << " mm recomputed from its plan\n";
      consistent = false;
    }
    ValidInsertionSurface valid;
    valid.valid_triangles = claimed_triangles;
    GuaranteeCheckOptions options;
    options.samples = o.samples;
    options.rim_samples = o.rim_samples;
    options.seed = static_cast<std::uint64_t>(o.seed);
    // Without a heading error the needle enters with the certified heading, which
    // the aiming device's cone bounds too.
    options.max_insertion_angle_deg = evaluation.surface.nominalHeadingLimitDeg();
    options.aiming_max_angle_deg = evaluation.surface.nominalHeadingLimitDeg();
    options.safety_margin_mm = result.value("safety_margin_mm", 0.0);
    options.extension_mm = evaluation.funnel.extension_mm;
    const GuaranteeReport report =
        checkGuarantee(plan.plan, valid, *env.environment.surface, *env.environment.clearance,
                       env.environment.needle, options);
    std::cout << name << ": R " << std::fixed << std::setprecision(3) << claimed_radius << " mm"
              << (consistent ? " (recomputed: same U and R)" : "") << "; " << report.witnessed
              << " of " << report.sampled << " sampled points of U have a witness ("
              << std::setprecision(1) << 100.0 * report.fraction() << "%; rim "
              << report.rim_witnessed << " of " << report.rim_sampled
              << "), worst witness clearance " << std::setprecision(3)
              << report.worst_witness_clearance_mm << " mm\n";
    for (const WitnessSample& s : report.samples) {
      if (!s.found) {
        std::cout << "  no witness from (" << s.point.transpose()
                  << ") RAS mm; joins rejected: " << s.rejected.behind_or_too_tight
                  << " too tight, " << s.rejected.insertion_angle << " insertion angle, "
                  << s.rejected.collision << " collision, " << s.rejected.too_long << " too long\n";
      }
    }
    LandingCertificate landing(again.funnel);
    const bool circle_ok =
        verifyRadiusCircle("R", claimed_radius, again.surface, landing, nullptr, evaluation.surface,
                           plan.plan, env, options, o.circle_samples);
    if (report.witnessed != report.sampled || !consistent || !circle_ok)
      ++failures;
    if (!verifyHeadingErrors(name, claimed, again, plan.plan, env, options, evaluation.surface,
                             o.circle_samples))
      ++failures;
    if (o.monte_carlo)
      reportMonteCarlo(name, claimed, again, plan.plan, env, options,
                       evaluation.surface.max_insertion_angle_deg, o.monte_carlo_options);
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
      "Check a result: recompute U and R from its plans, find a witness plan from "
      "sampled points of U (by area and on its rim), and check the circle R promises: "
      "sampled wall points within R of p1 must be certified and have a witness");
  cmd->add_option("result", o->result, "Result file written by evaluate or plan")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--samples", o->samples, "Points of U to sample per target (by area)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--rim-samples", o->rim_samples,
                  "More points on U's rim (the triangles next to its frontier)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--circle-samples", o->circle_samples,
                  "Wall points to sample inside the circle of R (and of each R(alpha)): each "
                  "must be certified and have a witness")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--seed", o->seed, "Sampling seed")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--monte-carlo", o->monte_carlo,
                "Also estimate U, R and each U(alpha), R(alpha) by Monte Carlo (the wall searched "
                "from p1 triangle by triangle, headings sampled, a witness sought from each) and "
                "compare");
  cmd->add_option("--monte-carlo-headings", o->monte_carlo_options.headings,
                  "Headings tried per wall point for --monte-carlo")
      ->check(CLI::Range(1, 10000));
  o->cache.add(*cmd);
  cmd->callback([o, &exit_code] { exit_code = runVerify(*o); });
}

}  // namespace bullseye::cli
