#include "formats/plan_options.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "errors.hpp"
#include "ingest/case_file.hpp"
#include "jobs/planning_job.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

using testing::expectInputError;

std::string text(const nlohmann::json& value) {
  if (value.is_string())
    return value.get<std::string>();
  std::ostringstream s;
  s << value.get<double>();
  return s.str();
}

// docs/case-format.md lists every option as the declaration says it: its values, its
// default and its meaning. Adding an option without its row fails here.
TEST(PlanOptions, TheCaseFormatDocumentsEveryOptionAsDeclared) {
  std::ifstream in(std::string(BULLSEYE_SOURCE_DIR) + "/docs/case-format.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(doc.empty());
  const nlohmann::json defaults = planOptionsJson(PlanJobOptions{});
  for (const PlanOption& o : planOptions()) {
    const std::string row = "| `planner." + o.key + "` | " + o.range() + " | " +
                            text(defaults.at(o.json_key)) + " | " + o.meaning + " |";
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/case-format.md lacks:\n" << row;
  }
}

// Every declared option can be set from a case file, and reaches PlanJobOptions.
TEST(PlanOptions, ACaseFileSetsEveryOption) {
  const std::string yaml =
      "case_id: t\nsegmentations: {airways: a.nii.gz, vessels: v.nii.gz, lung: l.nii.gz}\n"
      "planner:\n  algorithm: aorrt\n  evaluator: sampling\n  budget_s: 2.5\n"
      "  iterations: 123456\n  seed: 18446744073709551615\n  threads: 3\n  goal_bias: 0.3\n"
      "  goal_sampling: potential\n  direct_connections: off\n  region: union\n"
      "  region_plans: 16\n"
      "  new_tree_probability: 0.1\n  max_step_mm: 4.5\n  max_insertion_angle_deg: 60\n"
      "  extension_mm: 7\n  funnel_step_mm: 0.25\n  heading_tolerance_deg: 1.5\n"
      "  aiming_max_angle_deg: 45\n  aiming_reference: scope_axis\n"
      "  heading_ring_inner_deg: 3\n  heading_ring_outer_deg: 0\n";
  const CaseFile c = parseCaseFile(yaml, ".", "case.yaml");
  EXPECT_EQ(c.planner.size(), planOptions().size()) << "a key of the table is missing above";
  const PlanJobOptions o = planJobOptionsFromCase(c);
  EXPECT_EQ(o.planner, PlannerKind::AoRrt);
  EXPECT_EQ(o.evaluator, EvaluatorKind::Sampling);
  EXPECT_EQ(o.budget_s, 2.5);
  EXPECT_EQ(o.max_iterations, 123456);
  EXPECT_EQ(o.seed, std::numeric_limits<std::uint64_t>::max()) << "a seed keeps its 64 bits";
  EXPECT_EQ(o.threads, 3);
  EXPECT_EQ(o.planner_options.goal_bias, 0.3);
  EXPECT_EQ(o.planner_options.goal_sampling, GoalSampling::Potential);
  EXPECT_FALSE(o.planner_options.direct_connections);
  EXPECT_EQ(o.region.mode, RegionMode::Union);
  EXPECT_EQ(o.region.max_members, 16);
  EXPECT_EQ(o.planner_options.new_tree_probability, 0.1);
  EXPECT_EQ(o.planner_options.max_step_mm, 4.5);
  EXPECT_EQ(o.evaluation.surface.insertion.max_insertion_angle_deg, 60.0);
  EXPECT_EQ(o.evaluation.funnel.extension_mm, 7.0);
  EXPECT_EQ(o.evaluation.funnel.step_mm, 0.25);
  EXPECT_EQ(o.evaluation.scored_heading_error_deg, 1.5);
  EXPECT_EQ(o.evaluation.surface.insertion.aiming_max_angle_deg, 45.0);
  EXPECT_EQ(o.aiming_reference, AimingReference::ScopeAxis);
  EXPECT_EQ(o.evaluation.surface.insertion.aiming_max_angle_deg, 45.0);
  EXPECT_EQ(o.evaluation.heading_errors_deg, (std::vector<double>{3.0, 0.0}));
  EXPECT_EQ(PlanJobOptions{}.evaluation.heading_errors_deg, (std::vector<double>{2.0, 5.0}));
  // results.json records them all, and verify reads the same values back.
  const PlanJobOptions back = planOptionsFromJson(planOptionsJson(o), "results.json");
  EXPECT_EQ(planOptionsJson(back), planOptionsJson(o));
  EXPECT_EQ(back.seed, o.seed);
}

TEST(PlanOptions, BadValuesNameTheKeyTheRuleAndTheValue) {
  const auto parse = [](const std::string& planner) {
    return parseCaseFile(
        "case_id: t\nsegmentations: {airways: a.nii.gz, vessels: v.nii.gz, lung: l.nii.gz}\n"
        "planner: {" +
            planner + "}\n",
        ".", "case.yaml");
  };
  expectInputError([&] { parse("goal_bias: 1.5"); },
                   {"case.yaml", "planner.goal_bias", "a number in [0, 1]", "(got '1.5')"});
  expectInputError([&] { parse("budget_s: 0"); }, {"planner.budget_s", "(0, 86400]", "'0'"});
  expectInputError([&] { parse("seed: -1"); }, {"planner.seed", "an integer >= 0", "'-1'"});
  expectInputError([&] { parse("seed: 1.5"); }, {"planner.seed", "'1.5'"});
  expectInputError([&] { parse("seed: 18446744073709551616"); }, {"planner.seed"});
  expectInputError([&] { parse("threads: 300"); }, {"planner.threads", "[0, 256]"});
  expectInputError([&] { parse("iterations: 1e3"); }, {"planner.iterations", "an integer"});
  expectInputError([&] { parse("algorithm: prm"); }, {"planner.algorithm", "rrt or aorrt", "prm"});
  expectInputError([&] { parse("goal_sampling: best"); },
                   {"planner.goal_sampling", "uniform or potential", "'best'"});
  expectInputError([&] { parse("max_step_mm: nan"); }, {"planner.max_step_mm", "'nan'"});
  expectInputError([&] { parse("goal_bais: 0.1"); }, {"planner", "goal_bais", "goal_bias"});
  PlanJobOptions o;
  expectInputError([&] { setPlanOption(o, "budget_s", "ten", "--budget: planner."); },
                   {"--budget: planner.budget_s: must be a number in (0, 86400] (got 'ten')"});
}

}  // namespace
}  // namespace bullseye::pipeline
