#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "env/wall_potential.hpp"
#include "formats/file_names.hpp"
#include "formats/plan_json.hpp"
#include "formats/results_document.hpp"
#include "geometry/angles.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"
#include "ingest/image_io.hpp"
#include "ingest/phantom.hpp"
#include "ingest/surface_tools.hpp"
#include "jobs/planning_job.hpp"
#include "jobs/result_check.hpp"
#include "pipeline_test_support.hpp"
#include "planning/start_region.hpp"
#include "robustness/guarantee_check.hpp"
#include "robustness/heading_certificate.hpp"
#include "support/circle_check.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;

// The phantom, planned with iteration budgets: reproducible on any machine.
class PhantomPlanning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<testing::TempDir>("planning-job");
    writePhantom(generatePhantom({}), dir_->path() / "phantom", PhantomOptions{});
    case_ = std::make_unique<CaseFile>(loadCaseFile(dir_->path() / "phantom" / "case.yaml"));
    env_ = std::make_unique<BuiltEnvironment>(buildEnvironment(*case_));
    EnvironmentBuildOptions exact;
    exact.clearance = ClearanceKind::KdTree;
    oracle_ = std::make_unique<BuiltEnvironment>(buildEnvironment(*case_, exact));
  }
  static void TearDownTestSuite() {
    oracle_.reset();
    env_.reset();
    case_.reset();
    dir_.reset();
  }

  static PlanJobOptions options(PlannerKind planner, EvaluatorKind evaluator, long iterations) {
    PlanJobOptions o;
    o.planner = planner;
    o.evaluator = evaluator;
    o.budget_s = 600.0;
    o.max_iterations = iterations;
    o.seed = 5;
    o.threads = 2;
    o.sampling.max_iterations = 4000;
    return o;
  }

  static std::unique_ptr<testing::TempDir> dir_;
  static std::unique_ptr<CaseFile> case_;
  static std::unique_ptr<BuiltEnvironment> env_;
  static std::unique_ptr<BuiltEnvironment> oracle_;
};

std::unique_ptr<testing::TempDir> PhantomPlanning::dir_;
std::unique_ptr<CaseFile> PhantomPlanning::case_;
std::unique_ptr<BuiltEnvironment> PhantomPlanning::env_;
std::unique_ptr<BuiltEnvironment> PhantomPlanning::oracle_;

TEST_F(PhantomPlanning, ContractForBothPlannersAndBothEvaluators) {
  const Environment& exact = oracle_->environment;
  for (PlannerKind planner : {PlannerKind::Rrt, PlannerKind::AoRrt}) {
    for (EvaluatorKind evaluator : {EvaluatorKind::Funnel, EvaluatorKind::Sampling}) {
      SCOPED_TRACE(toString(planner) + " + " + toString(evaluator));
      const auto outcomes = planTargets(*env_, options(planner, evaluator, 1500));
      ASSERT_EQ(outcomes.size(), env_->targets.size());
      int planned = 0;
      for (const TargetOutcome& o : outcomes) {
        if (!o.search.best_plan)
          continue;
        ++planned;
        const Plan& plan = *o.search.best_plan;
        EXPECT_NO_THROW(plan.validate(exact.needle, PlanTolerances{1e-6, 1e-6, 1e-6, 1e-6}));
        EXPECT_LT(exact.surface->closestPoint(plan.insertionPose().position).distance, 1e-6);
        EXPECT_LT((plan.target() - o.target.ras).norm(), 1e-6);
        // Collision-free by the exact k-d tree clearance, every 0.1 mm.
        double worst = 1e9;
        for (const PlanSample& s : plan.sample(0.1))
          worst = std::min(worst, exact.clearance->clearance(s.pose.position));
        // The planner decides with the field's certified lower bound and covers the
        // stretch between its samples: the exact distance is never below the radius.
        EXPECT_GE(worst, exact.needle.radius_mm() - 1e-9) << o.target.name;
        EXPECT_GT(o.search.best_radius_mm, 0.0) << o.target.name;
      }
      EXPECT_GT(planned, 0);
    }
  }
}

TEST_F(PhantomPlanning, ResultDoesNotDependOnTheThreadCount) {
  PlanJobOptions one = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 2500);
  one.threads = 1;
  PlanJobOptions two = one;
  two.threads = 2;
  const auto a = planTargets(*env_, one);
  const auto b = planTargets(*env_, two);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].search.plans_found, b[i].search.plans_found);
    EXPECT_EQ(a[i].search.best_radius_mm, b[i].search.best_radius_mm);
    ASSERT_EQ(a[i].search.best_plan.has_value(), b[i].search.best_plan.has_value());
    if (a[i].search.best_plan) {
      EXPECT_EQ(planToJson(*a[i].search.best_plan, env_->environment.needle, a[i].target.ras),
                planToJson(*b[i].search.best_plan, env_->environment.needle, b[i].target.ras));
      ASSERT_TRUE(a[i].search.start_region && b[i].search.start_region);
      EXPECT_EQ(a[i].search.start_region->region.radius.radius_mm,
                b[i].search.start_region->region.radius.radius_mm);
      EXPECT_EQ(a[i].search.start_region->region.surface.triangle_members,
                b[i].search.start_region->region.surface.triangle_members);
    }
  }
}

TEST_F(PhantomPlanning, GuaranteeHoldsForEveryBestPlan) {
  const auto outcomes = planTargets(*env_, options(PlannerKind::Rrt, EvaluatorKind::Funnel, 4000));
  int checked = 0;
  for (const TargetOutcome& o : outcomes) {
    if (!o.search.best_evaluation || o.search.best_evaluation->surface.valid_triangles.empty())
      continue;
    GuaranteeCheckOptions check;
    check.samples = 200;
    const GuaranteeReport report = checkGuarantee(
        *o.search.best_plan, o.search.best_evaluation->surface, *oracle_->environment.surface,
        *oracle_->environment.clearance, oracle_->environment.needle, check);
    EXPECT_EQ(report.witnessed, report.sampled) << o.target.name;
    EXPECT_GE(report.worst_witness_clearance_mm, oracle_->environment.needle.radius_mm())
        << o.target.name;
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// R's claim on real anatomy: every wall point of the circle (to 0.05 mm) is
// certified, for R and R(alpha). The wall search once stopped at triangles that
// failed whole and R reached past wall it never classified (issue 31: nodule-1,
// seed 1, 2000 iterations, R 11.69 mm over a triangle outside the funnel).
TEST_F(PhantomPlanning, EveryPointOfTheCircleOfRIsCertified) {
  PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 2000);
  o.seed = 1;
  o.threads = 1;
  const auto outcomes = planTargets(*env_, o);
  int checked = 0;
  for (const TargetOutcome& t : outcomes) {
    if (!t.search.best_evaluation)
      continue;
    const PlanEvaluation& e = *t.search.best_evaluation;
    SCOPED_TRACE(t.target.name);
    ASSERT_GT(e.radius.radius_mm, 0.0);
    EXPECT_GT(bullseye::testing::expectCircleCertified(
                  e, *env_->environment.surface, e.radius.radius_mm, 0.05, o.evaluation.surface),
              100);
    for (const HeadingRobustness& h : e.heading) {
      LandingCertificate landing(e.funnel);
      HeadingCertificate heading(landing, degreesToRadians(h.heading_error_deg));
      bullseye::testing::expectCircleCertified(e, *env_->environment.surface, h.radius.radius_mm,
                                               0.05, o.evaluation.surface, &heading, "R(alpha)");
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST_F(PhantomPlanning, PlanFileRoundTripAndValidation) {
  const auto outcomes = planTargets(*env_, options(PlannerKind::Rrt, EvaluatorKind::Funnel, 1500));
  ASSERT_TRUE(outcomes.front().search.best_plan);
  const PlanFile written{env_->environment.needle, outcomes.front().target.ras,
                         *outcomes.front().search.best_plan};
  const fs::path file = dir_->path() / "roundtrip.plan.json";
  writePlanFile(file, written);
  const PlanFile read = readPlanFile(file);
  EXPECT_EQ(planToJson(read.plan, read.needle, read.target_ras),
            planToJson(written.plan, written.needle, written.target_ras));

  nlohmann::json broken = planToJson(written.plan, written.needle, written.target_ras);
  broken["sections"][0]["radius_mm"] = 50.0;
  testing::expectInputError([&] { planFromJson(broken, "p.json"); },
                            {"p.json", "sections", "r_min"});
  broken = planToJson(written.plan, written.needle, written.target_ras);
  broken["coordinate_system"] = "LPS";
  testing::expectInputError([&] { planFromJson(broken, "p.json"); },
                            {"p.json", "coordinate_system", "RAS"});
  broken = planToJson(written.plan, written.needle, written.target_ras);
  broken["target_ras"][0] = broken["target_ras"][0].get<double>() + 1.0;
  testing::expectInputError([&] { planFromJson(broken, "p.json"); }, {"p.json", "target_ras"});
  broken = planToJson(written.plan, written.needle, written.target_ras);
  broken["sections"][0].erase("pose");
  testing::expectInputError([&] { planFromJson(broken, "p.json"); },
                            {"p.json", "sections[0].pose", "missing"});
}

// plan and demo write through one sequence: plans, results.json, report and exports,
// with the staging folder's paths named as the final folder's.
// Every target says whether its R reaches the case's placement tolerance; the
// summary counts them, at the default and at a tolerance between the targets' R.
TEST_F(PhantomPlanning, ResultsJudgeEveryTargetAgainstThePlacementTolerance) {
  const PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 800);
  const auto outcomes = planTargets(*env_, o);
  ASSERT_GE(outcomes.size(), 2U);
  std::vector<double> radii;
  for (const TargetOutcome& outcome : outcomes) {
    ASSERT_TRUE(outcome.search.best_plan) << "the phantom's targets are all reachable";
    radii.push_back(outcome.search.best_radius_mm);
  }
  std::sort(radii.begin(), radii.end());
  CaseFile tolerant = *case_;
  for (const double tolerance : {2.7, 0.5 * (radii.front() + radii.back()), radii.front()}) {
    SCOPED_TRACE(tolerance);
    tolerant.report.placement_tolerance_mm = tolerance;
    nlohmann::json results = resultsJson(tolerant, *env_, o, outcomes);
    EXPECT_EQ(results["placement_tolerance_mm"], tolerance);
    int reaching = 0;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const nlohmann::json& t = results["targets"][i];
      const double width = env_->environment.surface->lumenWidth(
          outcomes[i].search.best_plan->insertionPose().position);
      ASSERT_TRUE(std::isfinite(width));
      EXPECT_GT(width, 0.0);
      EXPECT_EQ(t["insertion_airway_width_mm"], width) << "the airway's width at p_1";
      const TargetCeiling ceiling = targetCeiling(env_->environment, outcomes[i].target.ras);
      ASSERT_GE(ceiling.triangle, 0);
      EXPECT_EQ(t["ceiling_mm"], ceiling.ceiling_mm);
      EXPECT_EQ(t["insertion_potential_mm"],
                pointPotential(env_->environment,
                               outcomes[i].search.best_plan->insertionPose().position));
      EXPECT_EQ(t["radius_over_ceiling"], outcomes[i].search.best_radius_mm / ceiling.ceiling_mm);
      const bool reaches = t["best_radius_mm"].get<double>() >= tolerance;
      EXPECT_EQ(t["reaches_placement_tolerance"], reaches) << t["name"];
      reaching += reaches ? 1 : 0;
    }
    EXPECT_EQ(results["summary"]["targets"], outcomes.size());
    EXPECT_EQ(results["summary"]["planned"], outcomes.size());
    EXPECT_EQ(results["summary"]["reaching_placement_tolerance"], reaching);
    if (tolerance == radii.front()) {
      EXPECT_EQ(reaching, static_cast<int>(outcomes.size()));
    }
    // A target without a plan never reaches it.
    results["targets"][0]["plan"] = nullptr;
    summarizeTargets(results);
    EXPECT_EQ(results["targets"][0]["reaches_placement_tolerance"], false);
    EXPECT_EQ(results["summary"]["planned"], outcomes.size() - 1);
  }
}

// The exact distance from the plan (densely sampled) to the nearest voxel centre of
// a label map read from its file, 0 inside one of its voxels: independent of the
// structure mask the path risks are measured on.
double exactDistanceToLabels(const Plan& plan, const LabelVolume& labels, bool outside) {
  const auto marked = [&](std::size_t i) { return (labels.data[i] != 0) != outside; };
  std::vector<Eigen::Vector3d> centres;
  const GridGeometry& g = labels.grid;
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i)
        if (marked(g.linearIndex(i, j, k)))
          centres.push_back(g.rasFromIndex(Eigen::Vector3d(i, j, k)));
  double best = std::numeric_limits<double>::infinity();
  for (const PlanSample& sample : plan.sample(0.05)) {
    const Eigen::Vector3d ijk = g.indexFromRas(sample.pose.position).array().round();
    if (g.inBounds(int(ijk.x()), int(ijk.y()), int(ijk.z())) &&
        marked(g.linearIndex(int(ijk.x()), int(ijk.y()), int(ijk.z()))))
      return 0.0;
    for (const Eigen::Vector3d& c : centres)
      best = std::min(best, (c - sample.pose.position).squaredNorm());
  }
  return std::sqrt(best);
}

const nlohmann::json& clearanceOf(const nlohmann::json& target, const std::string& structure) {
  for (const nlohmann::json& c : target["path"]["clearances"])
    if (c["structure"] == structure)
      return c;
  throw std::runtime_error("no clearance to " + structure);
}

// Issue 16: the clearance to each structure against the exact distance to its label
// map, a fissure built across a plan reported as crossed, each warning at its threshold.
// A target beside a vessel (outside its voxels, closer than the needle's radius plus
// the margin) is a fact of the anatomy, not a bad input: the case loads, that target
// is reported with the reason, and the others are planned as usual.
TEST_F(PhantomPlanning, ATargetTooCloseToAVesselIsReportedAndTheOthersArePlanned) {
  // Voxel centres as obstacles leave half a voxel (0.8 mm here) around each vessel voxel:
  // only the cube model puts free points closer than the needle needs.
  CaseFile near = *case_;
  near.obstacles.voxel_model = VoxelModel::Cube;
  const BuiltEnvironment cubes = buildEnvironment(near);
  const Phantom phantom = generatePhantom({});
  const Environment& environment = cubes.environment;
  const double needed = environment.collisionDistance();
  std::optional<Eigen::Vector3d> beside;
  for (const PhantomBranch& vessel : phantom.vessel_branches) {
    const Eigen::Vector3d axis = (vessel.end - vessel.start).normalized();
    const Eigen::Vector3d across = axis.unitOrthogonal();
    const Eigen::Vector3d middle = 0.5 * (vessel.start + vessel.end);
    for (double out = 0.0; out < vessel.radius_mm + 4.0 && !beside; out += 0.02) {
      const Eigen::Vector3d p = middle + out * across;
      const double clearance = environment.clearance->clearance(p);
      if (insideMask(phantom.lung, p) && !insideMask(phantom.vessels, p) && clearance > 0.1 &&
          clearance < needed - 0.1)
        beside = p;
    }
    if (beside)
      break;
  }
  ASSERT_TRUE(beside) << "no point beside a vessel";
  TargetSpec spec;
  spec.key = "targets[" + std::to_string(near.targets.size()) + "]";
  spec.name = "beside-vessel";
  spec.ras = *beside;
  near.targets.push_back(spec);
  const BuiltEnvironment built = buildEnvironment(near);
  ASSERT_EQ(built.targets.size(), cubes.targets.size() + 1);
  for (std::size_t i = 0; i + 1 < built.targets.size(); ++i)
    EXPECT_TRUE(built.targets[i].unplannable_reason.empty()) << built.targets[i].name;
  const Target& target = built.targets.back();
  EXPECT_NE(target.unplannable_reason.find("mm from an obstacle"), std::string::npos)
      << target.unplannable_reason;

  const PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 300);
  const auto outcomes = planTargets(built, o);
  for (std::size_t i = 0; i + 1 < outcomes.size(); ++i)
    EXPECT_TRUE(outcomes[i].search.best_plan) << outcomes[i].target.name;
  EXPECT_EQ(outcomes.back().search.status, PlannerStatus::InvalidTarget);
  EXPECT_FALSE(outcomes.back().search.best_plan);

  const nlohmann::json results = resultsJson(near, built, o, outcomes);
  const nlohmann::json& t = results["targets"].back();
  EXPECT_EQ(t["status"], "invalid_target");
  EXPECT_EQ(t["target_problem"], target.unplannable_reason);
  EXPECT_TRUE(results["targets"].front()["target_problem"].is_null());
  bool warned = false;
  for (const nlohmann::json& w : t["warnings"]) {
    if (w["code"] == "target_not_plannable") {
      warned = true;
      EXPECT_NEAR(w["threshold"].get<double>(), needed, 1e-9);
      EXPECT_NEAR(w["value"].get<double>(), target.clearance_mm, 1e-9);
    }
  }
  EXPECT_TRUE(warned) << t["warnings"].dump();
  EXPECT_EQ(results["summary"]["planned"], outcomes.size() - 1);
}

// The one reader of results.json gives back what the planner found, and verify's check
// of it (the same function, the same settings) passes on the planner's own result.
TEST_F(PhantomPlanning, TheResultsDocumentReadsBackWhatThePlannerFound) {
  const PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 800);
  const auto outcomes = planTargets(*env_, o);
  const ResultsDocument d = readResultsDocument(resultsJson(*case_, *env_, o, outcomes), "r.json");
  ASSERT_EQ(d.targets.size(), outcomes.size());
  ASSERT_TRUE(d.options);
  EXPECT_EQ(d.options->max_iterations, 800);
  EXPECT_EQ(d.environment.surface_triangles, env_->environment.surface->triangleCount());
  EXPECT_EQ(d.environment.obstacle_voxel_model, "cube");
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    const TargetRecord& t = d.targets[i];
    const TargetSearchResult& search = outcomes[i].search;
    EXPECT_EQ(t.name, outcomes[i].target.name);
    EXPECT_EQ(t.target_ras, outcomes[i].target.ras);
    ASSERT_TRUE(t.plan && t.evaluation && search.best_evaluation);
    const PlanEvaluation& e = *search.best_evaluation;
    EXPECT_EQ(t.plan->plan.sections().size(), search.best_plan->sections().size());
    EXPECT_NEAR(t.plan->plan.totalLength(), search.best_plan->totalLength(), 1e-9);
    EXPECT_EQ(t.evaluation->radius_mm, e.radius.radius_mm);
    EXPECT_EQ(t.evaluation->valid_triangles, e.surface.valid_triangles);
    EXPECT_EQ(t.evaluation->partial_triangles, e.surface.partial_triangles);
    EXPECT_EQ(t.evaluation->valid_pieces.size(), e.surface.valid_pieces.size());
    EXPECT_EQ(t.evaluation->insertion_point, e.surface.insertion_point);
    EXPECT_EQ(t.evaluation->discs.size(), e.funnel.samples.size());
    ASSERT_EQ(t.evaluation->heading.size(), e.heading.size());
    for (std::size_t k = 0; k < e.heading.size(); ++k) {
      EXPECT_EQ(t.evaluation->heading[k].radius_mm, e.heading[k].radius.radius_mm);
      EXPECT_EQ(t.evaluation->heading[k].valid_triangles, e.heading[k].surface.valid_triangles);
    }
    // The angle the report prints once: between the insertion direction and n_1.
    ASSERT_TRUE(t.evaluation->insertion_angle_deg);
    const double cosine =
        e.funnel.atInsertion().tangent.normalized().dot(e.surface.insertion_normal.normalized());
    EXPECT_NEAR(*t.evaluation->insertion_angle_deg, radiansToDegrees(std::acos(cosine)), 1e-9);
    EXPECT_LE(*t.evaluation->insertion_angle_deg,
              o.evaluation.surface.insertion.max_insertion_angle_deg + 1e-6);
  }
  // U*, R* and R*(alpha), with the plan each piece names.
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    const TargetRecord& t = d.targets[i];
    ASSERT_TRUE(t.start_region && outcomes[i].search.start_region);
    const StartRegion& region = *outcomes[i].search.start_region;
    const StartRegionRecord& r = *t.start_region;
    EXPECT_EQ(r.surface.radius_mm, region.region.radius.radius_mm);
    EXPECT_EQ(r.surface.valid_triangles, region.region.surface.valid_triangles);
    EXPECT_EQ(r.surface.triangle_plans, region.region.surface.triangle_members);
    ASSERT_EQ(r.surface.valid_pieces.size(), region.region.surface.valid_pieces.size());
    for (std::size_t k = 0; k < r.surface.valid_pieces.size(); ++k)
      EXPECT_EQ(r.surface.valid_pieces[k].plan, region.region.surface.valid_pieces[k].member);
    EXPECT_EQ(r.centre_plan, region.region.centre_member);
    EXPECT_EQ(r.centre, region.region.surface.insertion_point);
    ASSERT_EQ(r.plans.size(), region.plans.size());
    for (std::size_t k = 0; k < r.plans.size(); ++k) {
      EXPECT_EQ(r.plans[k].radius_mm, region.plan_radius_mm[k]);
      EXPECT_EQ(r.plans[k].file,
                "plans/region/" + fileStem(t.name) + "-" + std::to_string(k) + ".plan.json");
      EXPECT_NEAR(r.plans[k].plan.plan.totalLength(), region.plans[k].totalLength(), 1e-9);
    }
    ASSERT_EQ(r.heading.size(), region.heading.size());
    for (std::size_t k = 0; k < r.heading.size(); ++k)
      EXPECT_EQ(r.heading[k].surface.radius_mm, region.heading[k].region.radius.radius_mm);
    // The ceiling of any start region about c holds R*, and that about p_1 holds R.
    ASSERT_TRUE(r.ceiling_mm);
    EXPECT_EQ(*r.ceiling_mm, region.ceiling.radius_mm);
    EXPECT_EQ(r.ceiling_limited_by, toString(region.ceiling.limited_by));
    EXPECT_GE(*r.ceiling_mm, r.surface.radius_mm);
    EXPECT_GE(region.candidate_ceiling_mm, region.ceiling.radius_mm);  // c is a candidate's p_1
    const PlanEvaluation& best = *outcomes[i].search.best_evaluation;
    const StartRegionCeiling own =
        startRegionCeiling(*env_->environment.surface, best.surface.insertion_point,
                           outcomes[i].target.ras, env_->environment.needle,
                           o.evaluation.surface.insertion, ceilingObstaclesOf(env_->environment));
    EXPECT_GE(own.radius_mm, best.radius.radius_mm);
  }
  ResultCheckOptions settings;
  settings.samples = 40;
  settings.rim_samples = 20;
  settings.circle_samples = 60;
  std::ostringstream log;
  const ResultCheck check = checkResults(d, *env_, *oracle_, settings, log);
  ASSERT_EQ(check.targets.size(), outcomes.size());
  for (const TargetCheck& t : check.targets) {
    EXPECT_TRUE(t.planned) << t.name;
    EXPECT_TRUE(t.consistent && t.witnessed && t.circle && t.headings && t.region) << t.name << "\n"
                                                                                   << log.str();
  }
  EXPECT_NE(log.str().find("R* "), std::string::npos) << log.str();
  EXPECT_EQ(check.failures(), 0) << log.str();
  EXPECT_NE(log.str().find("R* within the ceiling"), std::string::npos) << log.str();
  // A ceiling lowered in the file is not what the wall gives.
  ResultsDocument lowered = d;
  lowered.targets.resize(1);
  *lowered.targets[0].start_region->ceiling_mm *= 0.5;
  std::ostringstream lowered_log;
  EXPECT_FALSE(checkResults(lowered, *env_, *oracle_, settings, lowered_log).targets[0].region);
  EXPECT_NE(lowered_log.str().find("the ceiling differs from the file"), std::string::npos)
      << lowered_log.str();
  // One raised in the file (as an earlier bullseye, which counted the wall's shape
  // alone, wrote it) is a weaker bound, still true: said, and R* checked against the
  // one recomputed.
  ResultsDocument weaker = d;
  weaker.targets.resize(1);
  *weaker.targets[0].start_region->ceiling_mm += 3.0;
  std::ostringstream weaker_log;
  EXPECT_TRUE(checkResults(weaker, *env_, *oracle_, settings, weaker_log).targets[0].region)
      << weaker_log.str();
  EXPECT_NE(weaker_log.str().find("is above the one recomputed"), std::string::npos)
      << weaker_log.str();
  // An R raised in the file: not what the plan gives, and its circle covers wall
  // that is not certified.
  ResultsDocument inflated = d;
  inflated.targets.resize(1);
  inflated.targets[0].evaluation->radius_mm += 8.0;
  std::ostringstream inflated_log;
  const ResultCheck failed = checkResults(inflated, *env_, *oracle_, settings, inflated_log);
  EXPECT_FALSE(failed.targets[0].consistent);
  EXPECT_FALSE(failed.targets[0].circle) << inflated_log.str();
  EXPECT_EQ(failed.failures(), 1);
  // An R* raised in the file, or a piece of U* credited to another plan: verify
  // recomputes U* from the region's plans and fails the target.
  ResultsDocument raised = d;
  raised.targets.resize(1);
  raised.targets[0].start_region->surface.radius_mm += 3.0;
  std::ostringstream raised_log;
  const ResultCheck raised_check = checkResults(raised, *env_, *oracle_, settings, raised_log);
  EXPECT_FALSE(raised_check.targets[0].region) << raised_log.str();
  EXPECT_NE(raised_log.str().find("U* or R* differs from the file"), std::string::npos)
      << raised_log.str();
  ResultsDocument renamed = d;
  renamed.targets.resize(1);
  StartRegionRecord& region = *renamed.targets[0].start_region;
  if (region.plans.size() > 1 && !region.surface.triangle_plans.empty()) {
    int& named = region.surface.triangle_plans.front();
    named = (named + 1) % static_cast<int>(region.plans.size());
    std::ostringstream renamed_log;
    EXPECT_FALSE(checkResults(renamed, *env_, *oracle_, settings, renamed_log).targets[0].region);
  }
}

// R*'s claim on real anatomy: every wall point of its circle about c (to 0.05 mm) lies
// in a piece of U* whose plan certifies it, for R* and each R*(alpha); R* is never below
// the best plan's R, and the region's plans alone give the same U* again.
TEST_F(PhantomPlanning, EveryPointOfTheCircleOfRStarIsCertifiedByItsPlan) {
  PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 2000);
  o.seed = 1;
  o.threads = 1;
  for (const RegionMode mode : {RegionMode::Single, RegionMode::Union}) {
    o.region.mode = mode;
    SCOPED_TRACE(toString(mode));
    const auto outcomes = planTargets(*env_, o);
    int checked = 0;
    for (const TargetOutcome& t : outcomes) {
      if (!t.search.best_evaluation)
        continue;
      SCOPED_TRACE(t.target.name);
      ASSERT_TRUE(t.search.start_region);
      EXPECT_FALSE(t.search.region_members) << "the kept plans are released";
      const StartRegion& region = *t.search.start_region;
      EXPECT_GE(region.region.radius.radius_mm, t.search.best_evaluation->radius.radius_mm);
      EXPECT_GE(region.region.surface.valid_area_mm2, 0.0);
      EXPECT_LE(region.plans.size(), static_cast<std::size_t>(o.region.max_members));
      if (mode == RegionMode::Union)
        EXPECT_GT(t.search.region_updates, 0);
      else
        EXPECT_EQ(t.search.region_updates, 0);
      std::vector<PlanEvaluation> evaluations;
      std::vector<std::unique_ptr<LandingCertificate>> landings;
      evaluations.reserve(region.plans.size());
      EvaluationOptions funnel_only = o.evaluation;
      funnel_only.heading_errors_deg.clear();
      for (const Plan& plan : region.plans) {
        evaluations.push_back(evaluatePlan(plan, env_->environment, funnel_only));
        landings.push_back(std::make_unique<LandingCertificate>(evaluations.back().funnel));
      }
      std::vector<RegionMember> members;
      for (std::size_t k = 0; k < landings.size(); ++k)
        members.push_back({{landings[k].get(), nullptr}, nullptr, 0.0});
      EXPECT_GT(bullseye::testing::expectUnionCircleCertified(
                    region.region, members, *env_->environment.surface, 0.05, o.evaluation.surface),
                100);
      double previous = region.region.radius.radius_mm;
      for (const StartRegion::Heading& h : region.heading) {
        EXPECT_LE(h.region.radius.radius_mm, previous) << h.heading_error_deg;
        previous = h.region.radius.radius_mm;
        std::vector<std::unique_ptr<HeadingCertificate>> headings;
        std::vector<RegionMember> perturbed;
        for (std::size_t k = 0; k < landings.size(); ++k) {
          headings.push_back(std::make_unique<HeadingCertificate>(
              *landings[k], degreesToRadians(h.heading_error_deg)));
          perturbed.push_back({{landings[k].get(), headings.back().get()}, nullptr, 0.0});
        }
        bullseye::testing::expectUnionCircleCertified(h.region, perturbed,
                                                      *env_->environment.surface, 0.05,
                                                      o.evaluation.surface, "R*(alpha)");
      }
      std::vector<double> alphas;
      for (const StartRegion::Heading& h : region.heading)
        alphas.push_back(h.heading_error_deg);
      const StartRegion again = startRegionOf(region.plans, region.region.centre_member,
                                              env_->environment, o.evaluation, alphas);
      EXPECT_EQ(again.region.radius.radius_mm, region.region.radius.radius_mm);
      EXPECT_EQ(again.region.surface.valid_triangles, region.region.surface.valid_triangles);
      EXPECT_EQ(again.region.surface.triangle_members, region.region.surface.triangle_members);
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
}

TEST_F(PhantomPlanning, PathRisksMatchTheLabelMapsAndWarnAtTheirThresholds) {
  const PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 800);
  const auto outcomes = planTargets(*env_, o);
  const nlohmann::json results = resultsJson(*case_, *env_, o, outcomes);
  const fs::path phantom = dir_->path() / "phantom";
  const LabelVolume vessels = readLabelVolume(phantom / "vessels.nii.gz");
  const LabelVolume lung = readLabelVolume(phantom / "lung.nii.gz");
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    ASSERT_TRUE(outcomes[i].search.best_plan);
    const Plan& plan = *outcomes[i].search.best_plan;
    const nlohmann::json& t = results["targets"][i];
    const double step = t["path"]["sample_step_mm"].get<double>();
    EXPECT_NEAR(t["path"]["length_mm"].get<double>(), plan.totalLength(), 1e-9);
    for (const auto& [structure, labels, outside] :
         {std::make_tuple("vessels", &vessels, false), std::make_tuple("pleura", &lung, true)}) {
      const nlohmann::json& c = clearanceOf(t, structure);
      ASSERT_TRUE(c["clearance_mm"].is_number()) << c.dump();
      // The case's cube obstacle model: the distance to the cells, at least the centre
      // distance less the cells' half diagonal.
      ASSERT_EQ(t["path"]["distance_to"], "voxel cells");
      const double half_diagonal = 0.5 * labels->grid.spacing.norm();
      const double exact =
          std::max(0.0, exactDistanceToLabels(plan, *labels, outside) - half_diagonal);
      EXPECT_LE(c["clearance_mm"].get<double>(), exact + 1e-9) << structure;
      EXPECT_GE(c["clearance_mm"].get<double>() + 0.5 * step + 0.05, exact) << structure;
      EXPECT_GE(c["clearance_mm"].get<double>(), env_->environment.collisionDistance() - 0.5 * step)
          << "the planner keeps the needle clear of every obstacle";
    }
    EXPECT_EQ(clearanceOf(t, "fissures")["segmented"], false);
    EXPECT_TRUE(t["path"]["fissure_crossings"].empty());
    EXPECT_GT(t["path"]["parenchyma_depth_mm"].get<double>(), 0.0);
    EXPECT_LE(t["path"]["parenchyma_depth_mm"].get<double>(), plan.totalLength() + 1e-9);
    const double angle = t["path"]["insertion_angle_deg"].get<double>();
    EXPECT_GE(angle, 0.0);
    EXPECT_LE(angle, o.evaluation.surface.insertion.max_insertion_angle_deg + 1e-6);
    // The target's distance to the pleura: the nearest voxel outside the lung map.
    double pleura = std::numeric_limits<double>::infinity();
    for (int k = 0; k < lung.grid.size.z(); ++k)
      for (int j = 0; j < lung.grid.size.y(); ++j)
        for (int x = 0; x < lung.grid.size.x(); ++x)
          if (lung.at(x, j, k) == 0)
            pleura = std::min(
                pleura,
                (lung.grid.rasFromIndex(Eigen::Vector3d(x, j, k)) - outcomes[i].target.ras).norm());
    EXPECT_NEAR(t["target_pleura_distance_mm"].get<double>(), pleura, 1e-6);
  }

  // Each warning fires just below its threshold, not at or above it.
  const nlohmann::json& first = results["targets"][0];
  const double vessel = clearanceOf(first, "vessels")["clearance_mm"].get<double>();
  const double pleura = first["target_pleura_distance_mm"].get<double>();
  const double r = first["best_radius_mm"].get<double>();
  const auto codes = [&](const CaseFile& c) {
    std::set<std::string> found;
    const nlohmann::json judged = resultsJson(c, *env_, o, outcomes);
    for (const nlohmann::json& w : judged["targets"][0]["warnings"]) {
      EXPECT_FALSE(w["reason"].get<std::string>().empty());
      EXPECT_TRUE(w.contains("value") && w.contains("threshold")) << w.dump();
      found.insert(w["code"].get<std::string>());
    }
    return found;
  };
  CaseFile strict = *case_;
  strict.report.warn_vessel_clearance_mm = vessel + 0.01;
  strict.report.warn_pleura_distance_mm = pleura + 0.01;
  strict.report.placement_tolerance_mm = r + 0.01;
  EXPECT_EQ(codes(strict), (std::set<std::string>{"vessel_clearance", "target_near_pleura",
                                                  "below_placement_tolerance"}));
  CaseFile lenient = *case_;
  lenient.report.warn_vessel_clearance_mm = vessel;
  lenient.report.warn_pleura_distance_mm = pleura;
  lenient.report.placement_tolerance_mm = r;
  EXPECT_TRUE(codes(lenient).empty());

  // A fissure sheet one voxel thick across the first plan, halfway along it, in the
  // case's segmentations (not an obstacle): the plan is reported as crossing it there.
  // A plane through the whole lung puts the target in another lobe; a small disc
  // does not (the lobe goes round it).
  const Plan& plan = *outcomes[0].search.best_plan;
  const double half = 0.5 * plan.totalLength();
  const Pose middle = plan.poseAt(half);
  const auto withFissure = [&](double radius_mm, const std::string& file) {
    LabelVolume fissures(lung.grid, 0);
    const double thickness = 0.5 * lung.grid.spacing.maxCoeff();
    for (int k = 0; k < lung.grid.size.z(); ++k)
      for (int j = 0; j < lung.grid.size.y(); ++j)
        for (int x = 0; x < lung.grid.size.x(); ++x) {
          const Eigen::Vector3d p = lung.grid.rasFromIndex(Eigen::Vector3d(x, j, k));
          if (std::abs((p - middle.position).dot(middle.heading())) <= thickness &&
              (p - middle.position).norm() < radius_mm)
            fissures.at(x, j, k) = 1;
        }
    writeLabelVolume(fissures, phantom / file);
    CaseFile c = *case_;
    c.fissures = LabelSource{phantom / file, ""};
    return c;
  };
  const CaseFile small_fissure = withFissure(6.0, "small-fissure.nii.gz");
  const nlohmann::json round =
      resultsJson(small_fissure, buildEnvironment(small_fissure), o, outcomes)["targets"][0];
  EXPECT_EQ(round["path"]["fissure_crossings"].size(), 1U);
  EXPECT_EQ(round["path"]["target_across_fissure"], false) << "the lobe goes round a small disc";
  CaseFile with_fissure = withFissure(1000.0, "fissures.nii.gz");
  const BuiltEnvironment env = buildEnvironment(with_fissure);
  const nlohmann::json crossed = resultsJson(with_fissure, env, o, outcomes)["targets"][0];
  EXPECT_EQ(crossed["path"]["target_across_fissure"], true);
  EXPECT_TRUE(first["path"]["target_across_fissure"].is_null()) << "no fissures segmented";
  ASSERT_EQ(crossed["path"]["fissure_crossings"].size(), 1U) << crossed["path"].dump();
  EXPECT_NEAR(crossed["path"]["fissure_crossings"][0]["at_mm"].get<double>(), half,
              lung.grid.spacing.maxCoeff());
  EXPECT_EQ(clearanceOf(crossed, "fissures")["clearance_mm"], 0.0);
  EXPECT_EQ(clearanceOf(crossed, "fissures")["obstacle"], false);
  bool warned = false;
  for (const nlohmann::json& w : crossed["warnings"])
    warned = warned || w["code"] == "fissure_crossed";
  EXPECT_TRUE(warned) << crossed["warnings"].dump();
  with_fissure.report.warn_fissure_crossing = false;
  const nlohmann::json quiet = resultsJson(with_fissure, env, o, outcomes);
  for (const nlohmann::json& w : quiet["targets"][0]["warnings"])
    EXPECT_NE(w["code"], "fissure_crossed");
}

}  // namespace
}  // namespace bullseye::pipeline

namespace bullseye::pipeline {
namespace {

// The phantom's lobe masks instead of its lung map (case-lobes.yaml): every target and
// the plan's entry are named by the lobe the phantom's fissure planes put them in, and
// each change of lobe along the plan is a fissure crossing between those two lobes.
TEST_F(PhantomPlanning, WithLobesEveryPlanSaysItsLobesAndTheFissuresItCrosses) {
  const CaseFile lobes_case = loadCaseFile(dir_->path() / "phantom" / "case-lobes.yaml");
  const BuiltEnvironment env = buildEnvironment(lobes_case);
  const PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 800);
  const auto outcomes = planTargets(env, o);
  const nlohmann::json results = resultsJson(lobes_case, env, o, outcomes);
  EXPECT_EQ(results["environment"]["lung_from"], "segmentations.lobes");
  ASSERT_EQ(results["environment"]["lobes"].size(), 5u);
  const ResultsDocument document = readResultsDocument(results, "results.json");
  const auto lobeName = [](const Eigen::Vector3d& p) {
    const int lobe = phantomLobeOf(p);
    return lobe == 0 ? std::string() : std::string(kPhantomLobes[lobe - 1]);
  };
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    ASSERT_TRUE(outcomes[i].search.best_plan);
    EXPECT_GT(outcomes[i].search.best_radius_mm, 0.0) << "the airway wall has room";
    const Plan& plan = *outcomes[i].search.best_plan;
    const nlohmann::json& t = results["targets"][i];
    const nlohmann::json& path = t["path"];
    EXPECT_EQ(t["target_lobe"], lobeName(outcomes[i].target.ras));
    EXPECT_EQ(path["target_lobe"], t["target_lobe"]);
    EXPECT_EQ(path["fissures_from"], "lobes");
    EXPECT_EQ(clearanceOf(t, "fissures")["segmented"], true);
    // The phantom's lobes along the plan, from p_1.
    std::vector<std::pair<double, std::string>> changes;
    std::string entry;
    std::string current;
    for (const PlanSample& s : plan.sample(0.2)) {
      const std::string here = lobeName(s.pose.position);
      if (here.empty())
        continue;
      if (entry.empty())
        entry = here;
      if (!current.empty() && here != current)
        changes.emplace_back(s.arc_length, current + " > " + here);
      current = here;
    }
    EXPECT_EQ(path["entry_lobe"], entry);
    EXPECT_EQ(path["target_across_fissure"], entry != t["target_lobe"].get<std::string>());
    // Every change of lobe is a crossing there, between those lobes.
    for (const auto& [at, lobes] : changes) {
      bool found = false;
      for (const nlohmann::json& c : path["fissure_crossings"])
        found =
            found ||
            (std::abs(c["at_mm"].get<double>() - at) < 3.0 &&
             c["from_lobe"].get<std::string>() + " > " + c["to_lobe"].get<std::string>() == lobes);
      EXPECT_TRUE(found) << lobes << " at " << at << " mm: " << path["fissure_crossings"].dump();
    }
    EXPECT_GE(path["fissure_crossings"].size(), changes.size());
    // The results reader reads them back.
    const TargetRecord& read = document.targets[i];
    EXPECT_EQ(read.target_lobe, t["target_lobe"]);
    ASSERT_TRUE(read.path);
    EXPECT_EQ(read.path->entry_lobe, entry);
    EXPECT_EQ(read.path->fissures_from, "lobes");
    ASSERT_EQ(read.path->fissure_crossings.size(), path["fissure_crossings"].size());
  }
}

}  // namespace
}  // namespace bullseye::pipeline

#include "env/airway_route.hpp"
#include "jobs/route_report.hpp"

namespace bullseye::pipeline {
namespace {

// Each plan's route: the scope's way along the airway tree to p_1, at the generation
// of p_1's branch, at least as long as the straight line from the trachea's top, and
// judged against the case's bronchoscope.
TEST_F(PhantomPlanning, EveryPlanHasARouteAlongTheAirwayTree) {
  const PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 800);
  const auto outcomes = planTargets(*env_, o);
  ASSERT_TRUE(env_->airway_tree);
  const AirwayTree& tree = *env_->airway_tree;
  ASSERT_FALSE(tree.nodes.empty());
  CaseFile thin = *case_;
  thin.bronchoscope.outer_diameter_mm = 1.0;
  thin.bronchoscope.min_bend_radius_mm = 1.0;
  CaseFile wide = *case_;
  wide.bronchoscope.outer_diameter_mm = 30.0;
  const nlohmann::json results = resultsJson(*case_, *env_, o, outcomes);
  const nlohmann::json thin_results = resultsJson(thin, *env_, o, outcomes);
  const nlohmann::json wide_results = resultsJson(wide, *env_, o, outcomes);
  EXPECT_EQ(results["environment"]["airway_tree"]["branches"], tree.branches.size());
  const ResultsDocument document = readResultsDocument(results, "results.json");
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    ASSERT_TRUE(outcomes[i].search.best_plan);
    const Eigen::Vector3d p1 = outcomes[i].search.best_plan->insertionPose().position;
    const nlohmann::json& route = results["targets"][i]["route"];
    ASSERT_TRUE(route["found"].get<bool>()) << route.dump();
    // p_1's triangle's route (env/wall_routes.hpp), its node near the wall.
    ASSERT_TRUE(env_->wall_routes);
    const int node = env_->wall_routes->nodes.at(
        static_cast<std::size_t>(env_->environment.surface->closestPoint(p1).triangle));
    ASSERT_GE(node, 0);
    const AirwayNode& exit = tree.nodes[static_cast<std::size_t>(node)];
    EXPECT_EQ(route["generation"], tree.branches[static_cast<std::size_t>(exit.branch)].generation);
    const Eigen::Vector3d top = tree.nodes.front().ras;  // the first node is a root
    EXPECT_GE(route["length_mm"].get<double>(), (exit.ras - top).norm() - 1e-9);
    EXPECT_LE(route["exit_offset_mm"].get<double>(), 3.0 + exit.radius_mm + 2.0);
    const Eigen::Vector3d arrival(route["arrival_direction_ras"][0].get<double>(),
                                  route["arrival_direction_ras"][1].get<double>(),
                                  route["arrival_direction_ras"][2].get<double>());
    EXPECT_NEAR(arrival.norm(), 1.0, 1e-9);
    const double angle = route["scope_to_needle_angle_deg"].get<double>();
    EXPECT_NEAR(std::cos(degreesToRadians(angle)),
                arrival.dot(outcomes[i].search.best_plan->insertionPose().heading()), 1e-9);
    EXPECT_TRUE(route["scope_fits"].is_null()) << "the case sets no bronchoscope";
    EXPECT_EQ(thin_results["targets"][i]["route"]["scope_fits"], true);
    EXPECT_EQ(wide_results["targets"][i]["route"]["scope_fits"], false);
    ASSERT_TRUE(document.targets[i].route);
    const RouteRecord& record = *document.targets[i].route;
    EXPECT_EQ(record.generation, route["generation"].get<int>());
    EXPECT_FALSE(record.scope_fits.has_value());
    // The centreline the virtual bronchoscopy follows: one point per node, from a root
    // to the exit's node, its forks in order with growing generations up to p_1's.
    ASSERT_EQ(record.centreline.size(), route["nodes"].get<std::size_t>());
    EXPECT_EQ(record.centreline.front(), tree.nodes.front().ras);
    EXPECT_EQ(record.centreline.back(), exit.ras);
    int previous_index = 0;
    int previous_generation = 0;
    for (const RouteRecord::Fork& fork : record.forks) {
      EXPECT_GT(fork.index, previous_index);
      EXPECT_GT(fork.generation, previous_generation);
      previous_index = fork.index;
      previous_generation = fork.generation;
    }
    EXPECT_EQ(previous_generation, record.generation);
  }
}

// planner.aiming_reference: scope_axis, end to end: every plan starts within the
// aiming cone of the scope's arrival direction at p_1's triangle (the route results.json
// reports), the options say so, and verify, which reads them back, passes.
TEST_F(PhantomPlanning, AimingAboutTheScopeKeepsEveryPlanInItsConeAndVerifies) {
  PlanJobOptions o = options(PlannerKind::Rrt, EvaluatorKind::Funnel, 800);
  o.aiming_reference = AimingReference::ScopeAxis;
  o.evaluation.surface.insertion.aiming_max_angle_deg = 85.0;
  const auto outcomes = planTargets(*env_, o);
  const nlohmann::json results = resultsJson(*case_, *env_, o, outcomes);
  EXPECT_EQ(results["options"]["aiming_reference"], "scope_axis");
  int planned = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    SCOPED_TRACE(outcomes[i].target.name);
    if (!outcomes[i].search.best_plan)
      continue;
    ++planned;
    const nlohmann::json& route = results["targets"][i]["route"];
    ASSERT_TRUE(route["found"].get<bool>()) << route.dump();
    EXPECT_LE(route["scope_to_needle_angle_deg"].get<double>(), 85.0 + 1e-6);
  }
  EXPECT_GE(planned, 1);
  ResultCheckOptions settings;
  settings.samples = 40;
  settings.rim_samples = 20;
  settings.circle_samples = 60;
  std::ostringstream log;
  const ResultCheck check =
      checkResults(readResultsDocument(results, "results.json"), *env_, *oracle_, settings, log);
  for (const TargetCheck& t : check.targets)
    EXPECT_TRUE(t.passed()) << t.name << "\n" << log.str();
  EXPECT_EQ(check.failures(), 0);
  // A case with no airway lumen has no axes to aim about.
  BuiltEnvironment no_tree;
  no_tree.environment = env_->environment;
  testing::expectInputError([&] { withAimingAxes(o, no_tree); },
                            {"planner.aiming_reference", "scope_axis", "airway"});
  EXPECT_FALSE(withAimingAxes(options(PlannerKind::Rrt, EvaluatorKind::Funnel, 1), no_tree)
                   .evaluation.surface.insertion.aboutScope());
}

}  // namespace
}  // namespace bullseye::pipeline
