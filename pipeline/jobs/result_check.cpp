#include "jobs/result_check.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "errors.hpp"
#include "geometry/angles.hpp"
#include "geometry/random.hpp"
#include "jobs/planning_job.hpp"
#include "planning/start_region.hpp"
#include "robustness/heading_certificate.hpp"
#include "robustness/plan_evaluation.hpp"
#include "robustness/radius_claim.hpp"
#include "robustness/union_region.hpp"

namespace bullseye::pipeline {

namespace {

// The Monte-Carlo baseline for R and each R(alpha) in the file: how much of the
// region it finds the certificate recovers, and what each costs.
void reportMonteCarlo(const std::string& name, const EvaluationRecord& claimed,
                      const PlanEvaluation& again, const Plan& plan, const BuiltEnvironment& env,
                      GuaranteeCheckOptions options, const InsertionLimits& perturbed,
                      const HeadingMonteCarloOptions& mc, std::ostream& log) {
  std::vector<std::tuple<double, double, double>> certified = {
      {0.0, claimed.radius_mm, claimed.valid_area_mm2.value_or(again.surface.valid_area_mm2)}};
  for (const HeadingRecord& h : claimed.heading)
    certified.emplace_back(h.heading_error_deg, h.radius_mm, h.valid_area_mm2.value_or(0.0));
  const double heading_count = static_cast<double>(std::max<std::size_t>(1, again.heading.size()));
  for (const auto& [alpha, radius, area] : certified) {
    // The certificate's time for the same region: U and R, or one R(alpha).
    const double certificate_ms =
        alpha > 0.0 ? again.heading_ms / heading_count : again.search_ms + again.metric_ms;
    if (alpha > 0.0)
      options.insertion = perturbed;
    const HeadingMonteCarloResult r = estimateHeadingRegion(
        plan, again.surface, *env.environment.surface, *env.environment.clearance,
        env.environment.needle, alpha, options, mc);
    log << std::defaultfloat << name << ": Monte-Carlo R(" << alpha << " deg) " << std::fixed
        << std::setprecision(3) << r.radius_mm << " mm, area " << std::setprecision(1) << r.area_mm2
        << " mm2 (" << r.points << " triangles, " << r.headings << " headings, "
        << std::setprecision(2) << r.seconds << " s); certified R " << std::setprecision(3)
        << radius << " mm (" << std::setprecision(0)
        << (r.radius_mm > 0.0 ? 100.0 * radius / r.radius_mm : 0.0) << "%), area "
        << std::setprecision(1) << area << " mm2 (" << std::setprecision(0)
        << (r.area_mm2 > 0.0 ? 100.0 * area / r.area_mm2 : 0.0) << "%), in " << std::setprecision(1)
        << certificate_ms << " ms\n";
  }
}

// The claim R makes, checked at sampled points of the circle itself: every wall point
// within R of p_1 in the insertion plane, reached along the wall inside the circle,
// must be certified (the funnel's test of that point alone) and have a witness. An R
// that reaches past what was certified, or past an open edge of the wall, fails.
bool verifyRadiusCircle(const std::string& label, double radius_mm,
                        const ValidInsertionSurface& surface, LandingCertificate& certificate,
                        HeadingCertificate* heading, const ValidSurfaceOptions& surface_options,
                        const Plan& plan, const BuiltEnvironment& env,
                        const GuaranteeCheckOptions& options, int circle_samples,
                        std::ostream& log) {
  const InsertionSurface& wall = *env.environment.surface;
  const RadiusCircle circle = findRadiusCircle(
      wall, surface.start_triangle,
      InsertionPlane{surface.insertion_point, surface.insertion_normal}, radius_mm);
  const std::vector<CirclePoint> points =
      sampleRadiusCircle(circle, wall, circle_samples, Random::derive(options.seed, 7));
  bool ok = true;
  if (circle.open_edge_point) {
    log << "  " << label << " reaches past the end of the wall: open edge at ("
        << circle.open_edge_point->transpose() << ") RAS mm, "
        << circle.plane.distance(*circle.open_edge_point) << " mm from p1\n";
    ok = false;
  }
  std::vector<WitnessSample> starts;
  int uncertified = 0;
  for (const CirclePoint& p : points) {
    if (!isCertifiedPoint(certificate, p.point, p.triangle, wall.normal(p.triangle),
                          surface_options, heading)) {
      if (++uncertified <= 5)
        log << "  " << label << " covers a point that is not certified: (" << p.point.transpose()
            << ") RAS mm, " << p.projected_mm << " mm from p1, triangle " << p.triangle << "\n";
      continue;
    }
    WitnessSample start;
    start.point = p.point;
    start.triangle = p.triangle;
    starts.push_back(std::move(start));
  }
  const GuaranteeReport report = checkWitnesses(
      plan, std::move(starts), wall, *env.environment.clearance, env.environment.needle, options);
  log << "  " << label << " circle: " << std::setprecision(1) << circle.area_mm2
      << " mm2 of wall in " << circle.triangles.size() << " triangles; "
      << points.size() - static_cast<std::size_t>(uncertified) << " of " << points.size()
      << " sampled points inside it certified, " << report.witnessed << " with a witness\n";
  for (const WitnessSample& s : report.samples)
    if (!s.found)
      log << "  " << label << ": no witness from the circle's point (" << s.point.transpose()
          << ") RAS mm\n";
  return ok && uncertified == 0 && report.witnessed == report.sampled;
}

// U(alpha) and R(alpha) as the file claims them, recomputed; then witnesses from
// sampled points of U(alpha) and headings within alpha of the certified one.
bool verifyHeadingErrors(const std::string& name, const EvaluationRecord& claimed,
                         const PlanEvaluation& again, const Plan& plan, const BuiltEnvironment& env,
                         GuaranteeCheckOptions options, const ValidSurfaceOptions& surface_options,
                         int circle_samples, std::ostream& log) {
  // A result from before heading errors were evaluated has none to check.
  bool ok = true;
  LandingCertificate landing(again.funnel);
  for (const HeadingRecord& entry : claimed.heading) {
    const double alpha = entry.heading_error_deg;
    const std::vector<int>& triangles = entry.valid_triangles;
    const double radius = entry.radius_mm;
    const auto recomputed =
        std::find_if(again.heading.begin(), again.heading.end(),
                     [&](const HeadingRobustness& h) { return h.heading_error_deg == alpha; });
    const bool same = recomputed != again.heading.end() &&
                      recomputed->surface.valid_triangles == triangles &&
                      std::abs(recomputed->radius.radius_mm - radius) <= 1e-6;
    if (!same) {
      log << name << ": U(" << alpha << " deg) or R(" << alpha << " deg) differs from the file ("
          << radius << " mm in the file)\n";
      ok = false;
      continue;
    }
    if (triangles.empty())
      continue;
    HeadingCertificate heading(landing, degreesToRadians(alpha));
    std::size_t hint = 0;
    options.heading_error_deg = alpha;
    options.insertion = surface_options.insertion.perturbed();
    options.certified_heading = [&](const Eigen::Vector3d& point) {
      return heading.certifiedHeadingNear(point, hint);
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
    log << std::defaultfloat << name << ": R(" << alpha << " deg) " << std::fixed
        << std::setprecision(3) << radius << " mm (recomputed: same U and R); " << report.witnessed
        << " of " << report.sampled
        << " sampled points of U(alpha) have a witness from every heading "
        << "tried (" << witnessed << " of " << headings << " headings within alpha)\n";
    if (report.witnessed != report.sampled)
      ok = false;
    std::ostringstream label;
    label << "R(" << alpha << " deg)";
    if (!verifyRadiusCircle(label.str(), radius, recomputed->surface, landing, &heading,
                            surface_options, plan, env, options, circle_samples, log))
      ok = false;
  }
  return ok;
}

// The claim R* (or R*(alpha)) makes, at sampled points of its circle about c: each
// must lie in a piece of U* whose plan certifies it, and have a witness from that
// plan. `landings` (and `headings`, for R*(alpha)) are the region plans' certificates.
bool verifyRegionCircle(const std::string& label, double radius_mm, const ValidInsertionSurface& u,
                        const std::vector<std::unique_ptr<LandingCertificate>>& landings,
                        const std::vector<std::unique_ptr<HeadingCertificate>>& headings,
                        const ValidSurfaceOptions& surface_options, const std::vector<Plan>& plans,
                        const BuiltEnvironment& env, const GuaranteeCheckOptions& options,
                        int circle_samples, std::ostream& log) {
  const InsertionSurface& wall = *env.environment.surface;
  const RadiusCircle circle = findRadiusCircle(
      wall, u.start_triangle, InsertionPlane{u.insertion_point, u.insertion_normal}, radius_mm);
  const std::vector<CirclePoint> points =
      sampleRadiusCircle(circle, wall, circle_samples, Random::derive(options.seed, 11));
  bool ok = true;
  if (circle.open_edge_point) {
    log << "  " << label << " reaches past the end of the wall: open edge at ("
        << circle.open_edge_point->transpose() << ") RAS mm\n";
    ok = false;
  }
  std::vector<std::vector<WitnessSample>> starts(plans.size());
  int uncertified = 0;
  for (const CirclePoint& p : points) {
    const int plan = namedMember(u, p.triangle, p.point);
    const auto k = static_cast<std::size_t>(plan);
    const bool certified =
        plan >= 0 && k < plans.size() &&
        isCertifiedPoint(*landings[k], p.point, p.triangle, wall.normal(p.triangle),
                         surface_options, headings.empty() ? nullptr : headings[k].get());
    if (!certified) {
      if (++uncertified <= 5)
        log << "  " << label << " covers a point that "
            << (plan < 0 ? "no plan of U* holds"
                         : "its plan " + std::to_string(plan) + " does not certify")
            << ": (" << p.point.transpose() << ") RAS mm, " << p.projected_mm
            << " mm from c, triangle " << p.triangle << "\n";
      continue;
    }
    WitnessSample start;
    start.point = p.point;
    start.triangle = p.triangle;
    starts[k].push_back(std::move(start));
  }
  std::size_t sampled = 0;
  std::size_t witnessed = 0;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    if (starts[k].empty())
      continue;
    GuaranteeCheckOptions plan_options = options;
    if (!headings.empty()) {
      std::size_t hint = 0;
      HeadingCertificate& heading = *headings[k];
      plan_options.certified_heading = [&heading, hint](const Eigen::Vector3d& point) mutable {
        return heading.certifiedHeadingNear(point, hint);
      };
    }
    const GuaranteeReport report =
        checkWitnesses(plans[k], std::move(starts[k]), wall, *env.environment.clearance,
                       env.environment.needle, plan_options);
    sampled += report.sampled;
    witnessed += report.witnessed;
    for (const WitnessSample& s : report.samples)
      if (!s.found)
        log << "  " << label << ": no witness from plan " << k << " at the circle's point ("
            << s.point.transpose() << ") RAS mm\n";
  }
  log << "  " << label << " circle: " << std::setprecision(1) << circle.area_mm2
      << " mm2 of wall in " << circle.triangles.size() << " triangles; "
      << points.size() - static_cast<std::size_t>(uncertified) << " of " << points.size()
      << " sampled points inside it certified by the plan U* names, " << witnessed
      << " with a witness\n";
  return ok && uncertified == 0 && witnessed == sampled;
}

bool sameRegion(const RegionSurfaceRecord& claimed, const UnionRegion& again) {
  const ValidInsertionSurface& u = again.surface;
  if (std::abs(claimed.radius_mm - again.radius.radius_mm) > 1e-6 ||
      claimed.valid_triangles != u.valid_triangles ||
      claimed.triangle_plans != u.triangle_members ||
      claimed.partial_triangles != u.partial_triangles ||
      claimed.valid_pieces.size() != u.valid_pieces.size())
    return false;
  for (std::size_t i = 0; i < u.valid_pieces.size(); ++i)
    if (claimed.valid_pieces[i].triangle != u.valid_pieces[i].triangle ||
        claimed.valid_pieces[i].plan != u.valid_pieces[i].member)
      return false;
  return true;
}

// U*, R* and each R*(alpha) of the file, recomputed from its region plans about its
// centre plan, then each circle checked point by point.
bool verifyStartRegion(const std::string& name, const StartRegionRecord& claimed,
                       const BuiltEnvironment& planned, const BuiltEnvironment& exact,
                       const EvaluationOptions& evaluation, GuaranteeCheckOptions options,
                       int circle_samples, std::ostream& log) {
  std::vector<Plan> plans;
  for (const RegionPlanRecord& p : claimed.plans)
    plans.push_back(p.plan.plan);
  std::vector<double> alphas;
  for (const RegionHeadingRecord& h : claimed.heading)
    alphas.push_back(h.heading_error_deg);
  StartRegion again;
  try {
    again = startRegionOf(plans, claimed.centre_plan, planned.environment, evaluation, alphas);
  } catch (const std::invalid_argument& e) {
    log << name << ": the start region cannot be recomputed: " << e.what() << "\n";
    return false;
  }
  bool ok = true;
  if (!sameRegion(claimed.surface, again.region) ||
      (again.region.surface.insertion_point - claimed.centre).norm() > 1e-3) {
    log << name << ": U* or R* differs from the file: R* " << claimed.surface.radius_mm
        << " mm in the file, " << again.region.radius.radius_mm << " mm recomputed from its "
        << plans.size() << " plans\n";
    ok = false;
  }
  for (std::size_t i = 0; i < claimed.heading.size(); ++i) {
    const bool same = i < again.heading.size() &&
                      again.heading[i].heading_error_deg == claimed.heading[i].heading_error_deg &&
                      sameRegion(claimed.heading[i].surface, again.heading[i].region);
    if (!same) {
      log << name << ": U*(" << claimed.heading[i].heading_error_deg << " deg) or R*("
          << claimed.heading[i].heading_error_deg << " deg) differs from the file\n";
      ok = false;
    }
  }
  if (!ok)
    return false;
  log << name << ": R* " << std::fixed << std::setprecision(3) << claimed.surface.radius_mm
      << " mm about plan " << claimed.centre_plan << "'s start, from " << plans.size()
      << " plans (recomputed: same U*, R* and plans named)\n";
  // The ceiling: wall facing away from the target, or nearer an obstacle than the
  // needle may pass, bounds every start region about c, certified or not, so an R*
  // past it claims wall no needle can start from. A file's ceiling below the one
  // recomputed claims a bound the wall does not give; one above it is a weaker bound,
  // still true (an earlier bullseye counted the wall's shape alone).
  const StartRegionCeiling& ceiling = again.ceiling;
  if (claimed.ceiling_mm && *claimed.ceiling_mm < ceiling.radius_mm - 1e-6) {
    log << name << ": the ceiling differs from the file: " << *claimed.ceiling_mm
        << " mm in the file, below the " << ceiling.radius_mm << " mm recomputed\n";
    return false;
  }
  if (claimed.ceiling_mm && *claimed.ceiling_mm > ceiling.radius_mm + 1e-6)
    log << name << ": the file's ceiling, " << *claimed.ceiling_mm
        << " mm, is above the one recomputed, " << ceiling.radius_mm
        << " mm (a weaker bound, still true; the recomputed one is checked)\n";
  double widest = claimed.surface.radius_mm;
  for (const RegionHeadingRecord& h : claimed.heading)
    widest = std::max(widest, h.surface.radius_mm);
  if (widest > ceiling.radius_mm + 1e-9) {
    log << name << ": R* " << widest << " mm exceeds the ceiling " << ceiling.radius_mm
        << " mm about c (" << toString(ceiling.limited_by)
        << "): it claims wall no needle can start from\n";
    return false;
  }
  if (std::isfinite(ceiling.radius_mm))
    log << name << ": R* within the ceiling of any start region about c, " << std::fixed
        << std::setprecision(3) << ceiling.radius_mm << " mm (" << toString(ceiling.limited_by)
        << ")\n";
  std::vector<std::unique_ptr<LandingCertificate>> landings;
  std::vector<PlanEvaluation> evaluations;
  evaluations.reserve(plans.size());
  EvaluationOptions own = evaluation;
  own.heading_errors_deg.clear();
  for (const Plan& plan : plans) {
    evaluations.push_back(evaluatePlan(plan, planned.environment, own));
    landings.push_back(std::make_unique<LandingCertificate>(evaluations.back().funnel));
  }
  ok = verifyRegionCircle("R*", claimed.surface.radius_mm, again.region.surface, landings, {},
                          evaluation.surface, plans, exact, options, circle_samples, log);
  options.insertion = evaluation.surface.insertion.perturbed();
  for (std::size_t i = 0; i < claimed.heading.size(); ++i) {
    const double alpha = claimed.heading[i].heading_error_deg;
    std::vector<std::unique_ptr<HeadingCertificate>> headings;
    for (const auto& landing : landings)
      headings.push_back(std::make_unique<HeadingCertificate>(*landing, degreesToRadians(alpha)));
    GuaranteeCheckOptions perturbed = options;
    perturbed.heading_error_deg = alpha;
    std::ostringstream label;
    label << "R*(" << alpha << " deg) " << std::fixed << std::setprecision(3)
          << claimed.heading[i].surface.radius_mm << " mm";
    if (!verifyRegionCircle(label.str(), claimed.heading[i].surface.radius_mm,
                            again.heading[i].region.surface, landings, headings, evaluation.surface,
                            plans, exact, perturbed, circle_samples, log))
      ok = false;
  }
  return ok;
}

}  // namespace

int ResultCheck::failures() const {
  return static_cast<int>(std::count_if(targets.begin(), targets.end(),
                                        [](const TargetCheck& t) { return !t.passed(); }));
}

ResultCheck checkResults(const ResultsDocument& results, const BuiltEnvironment& planned,
                         const BuiltEnvironment& exact, const ResultCheckOptions& o,
                         std::ostream& log) {
  const std::size_t triangles = planned.environment.surface->triangleCount();
  if (!results.environment.surface_triangles)
    throw InputError(results.source + ": environment.surface_triangles: missing");
  if (*results.environment.surface_triangles != triangles ||
      exact.environment.surface->triangleCount() != triangles) {
    throw InputError(results.source + ": environment.surface_triangles: " +
                     std::to_string(*results.environment.surface_triangles) +
                     " in the result, but the case now gives " + std::to_string(triangles) +
                     " (the case changed)");
  }
  if (!results.options)
    throw InputError(results.source + ": options: missing (needed to score the plans again)");
  // The evaluation the file was scored with, read through the options' declarations.
  EvaluationOptions evaluation = withAimingAxes(*results.options, planned).evaluation;
  evaluation.heading_errors_deg.push_back(evaluation.scored_heading_error_deg);

  ResultCheck check;
  for (const TargetRecord& target : results.targets) {
    TargetCheck& t = check.targets.emplace_back();
    t.name = target.name;
    if (!target.plan || !target.evaluation) {
      log << target.name << ": no plan to verify\n";
      continue;
    }
    t.planned = true;
    const Plan& plan = target.plan->plan;
    const EvaluationRecord& claimed = *target.evaluation;
    // What the file claims, recomputed: the same U and R, or the target fails.
    const PlanEvaluation again = evaluatePlan(plan, planned.environment, evaluation);
    t.consistent = true;
    if (again.surface.valid_triangles != claimed.valid_triangles) {
      log << target.name << ": U differs from the file: " << claimed.valid_triangles.size()
          << " triangles in the file, " << again.surface.valid_triangles.size()
          << " recomputed from its plan\n";
      t.consistent = false;
    }
    if (claimed.partial_triangles &&
        again.surface.partial_triangles != *claimed.partial_triangles) {
      log << target.name << ": U's partly valid triangles differ from the file\n";
      t.consistent = false;
    }
    if (std::abs(again.radius.radius_mm - claimed.radius_mm) > 1e-6) {
      log << target.name << ": R differs from the file: " << claimed.radius_mm
          << " mm in the file, " << again.radius.radius_mm << " mm recomputed from its plan\n";
      t.consistent = false;
    }
    ValidInsertionSurface valid;
    valid.valid_triangles = claimed.valid_triangles;
    GuaranteeCheckOptions options;
    options.samples = o.samples;
    options.rim_samples = o.rim_samples;
    options.seed = o.seed;
    // Without a heading error the needle enters with the certified heading, which
    // the aiming device's cone bounds too.
    options.insertion = evaluation.surface.insertion.nominalOnly();
    options.safety_margin_mm = results.safety_margin_mm;
    options.extension_mm = evaluation.funnel.extension_mm;
    const GuaranteeReport report =
        checkGuarantee(plan, valid, *exact.environment.surface, *exact.environment.clearance,
                       exact.environment.needle, options);
    log << target.name << ": R " << std::fixed << std::setprecision(3) << claimed.radius_mm << " mm"
        << (t.consistent ? " (recomputed: same U and R)" : "") << "; " << report.witnessed << " of "
        << report.sampled << " sampled points of U have a witness (" << std::setprecision(1)
        << 100.0 * report.fraction() << "%; rim " << report.rim_witnessed << " of "
        << report.rim_sampled << "), worst witness clearance " << std::setprecision(3)
        << report.worst_witness_clearance_mm << " mm\n";
    for (const WitnessSample& s : report.samples) {
      if (!s.found) {
        log << "  no witness from (" << s.point.transpose()
            << ") RAS mm; joins rejected: " << s.rejected.behind_or_too_tight << " too tight, "
            << s.rejected.insertion_angle << " insertion angle, " << s.rejected.collision
            << " collision, " << s.rejected.too_long << " too long\n";
      }
    }
    t.witnessed = report.witnessed == report.sampled;
    t.sampled = report.sampled;
    LandingCertificate landing(again.funnel);
    t.circle = verifyRadiusCircle("R", claimed.radius_mm, again.surface, landing, nullptr,
                                  evaluation.surface, plan, exact, options, o.circle_samples, log);
    t.headings = verifyHeadingErrors(target.name, claimed, again, plan, exact, options,
                                     evaluation.surface, o.circle_samples, log);
    t.region =
        !target.start_region || verifyStartRegion(target.name, *target.start_region, planned, exact,
                                                  evaluation, options, o.circle_samples, log);
    if (o.monte_carlo)
      reportMonteCarlo(target.name, claimed, again, plan, exact, options,
                       evaluation.surface.insertion.perturbed(), o.monte_carlo_options, log);
  }
  return check;
}

}  // namespace bullseye::pipeline
