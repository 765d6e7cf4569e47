#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "errors.hpp"
#include "formats/results_document.hpp"
#include "pipeline_test_support.hpp"
#include "test_report_support.hpp"

namespace bullseye::pipeline {
namespace {

using nlohmann::json;

TEST(ResultsDocument, ReadsEveryFieldItsConsumersUse) {
  const json written = testing::sampleResults();
  const ResultsDocument d = readResultsDocument(written, "r.json");
  EXPECT_EQ(d.source, "r.json");
  EXPECT_EQ(d.case_id, "phantom-test");
  EXPECT_EQ(d.software.commit, "abc123def456");
  ASSERT_EQ(d.software.libraries.size(), 1u);
  EXPECT_EQ(d.software.libraries[0].first, "Eigen");
  ASSERT_TRUE(d.options);
  EXPECT_EQ(d.options->budget_s, 5.0);
  EXPECT_EQ(d.needle.diameter_mm, 1.0);
  EXPECT_FALSE(d.placement_tolerance_mm);  // not written: the report's default applies
  EXPECT_EQ(d.environment.obstacle_voxel_model, "centre");
  ASSERT_EQ(d.targets.size(), 4u);
  const TargetRecord& best = d.targets[1];
  EXPECT_EQ(best.name, "best");
  EXPECT_EQ(best.where, "r.json: targets[best]");
  EXPECT_EQ(best.status, "found");
  EXPECT_EQ(best.plans_found, 17);
  ASSERT_TRUE(best.plan);
  EXPECT_NEAR(best.plan->plan.totalLength(), 50.0, 1e-9);
  ASSERT_TRUE(best.evaluation);
  const EvaluationRecord& e = *best.evaluation;
  EXPECT_EQ(e.radius_mm, 4.2);
  EXPECT_EQ(e.valid_triangles.size(), 20u);
  EXPECT_EQ(e.valid_triangles.front(), 90);
  EXPECT_EQ(e.boundary_distance_mm.size(), 20u);
  EXPECT_EQ(e.insertion_normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(e.min_plan_clearance_mm, 0.6);
  ASSERT_EQ(e.heading.size(), 2u);
  EXPECT_EQ(e.heading[1].heading_error_deg, 5.0);
  EXPECT_NEAR(e.heading[1].radius_mm, 2.1, 1e-12);
  EXPECT_EQ(e.heading[1].valid_triangles, std::vector<int>{90});
  EXPECT_EQ(e.discs.size(), written["targets"][1]["evaluation"]["funnel"]["discs"].size());
  EXPECT_EQ(e.discs.front().radius_mm,
            written["targets"][1]["evaluation"]["funnel"]["discs"][0]["radius_mm"].get<double>());
  ASSERT_TRUE(best.start_region);
  const StartRegionRecord& r = *best.start_region;
  EXPECT_NEAR(r.surface.radius_mm, 5.25, 1e-12);
  EXPECT_EQ(r.surface.valid_triangles.size(), 20u);
  EXPECT_EQ(r.surface.triangle_plans[1], 1);
  ASSERT_EQ(r.surface.valid_pieces.size(), 1u);
  EXPECT_EQ(r.surface.valid_pieces[0].plan, 1);
  EXPECT_EQ(r.surface.valid_pieces[0].corners[1], Eigen::Vector3d(0.5, 0.0, 0.0));
  EXPECT_EQ(r.centre_plan, 0);
  EXPECT_EQ(r.start_triangle, 100);
  ASSERT_EQ(r.plans.size(), 2u);
  EXPECT_NEAR(r.plans[1].radius_mm, 2.1, 1e-12);
  EXPECT_EQ(r.plans[1].file, "plans/region/best-1.plan.json");
  EXPECT_NEAR(r.plans[1].plan.plan.totalLength(), 50.0, 1e-9);
  ASSERT_EQ(r.heading.size(), 1u);
  EXPECT_EQ(r.heading[0].surface.triangle_plans, (std::vector<int>{0, 1}));
  const TargetRecord& unreachable = d.targets[2];
  EXPECT_FALSE(unreachable.plan);
  EXPECT_FALSE(unreachable.evaluation);
  EXPECT_FALSE(unreachable.start_region);
  EXPECT_FALSE(unreachable.first_plan_seconds);  // null in the file
}

// A field damaged by hand: one error, naming the file, the target by name and the key.
struct Damage {
  std::string pointer;  // JSON pointer into sampleResults()
  json value;           // what it is set to; discarded: the key is removed
  std::string message;
};

TEST(ResultsDocument, EveryDamagedFieldIsNamedWithItsTargetAndKey) {
  const json discarded = json::value_t::discarded;
  const std::vector<Damage> damages = {
      {"/format", "bullseye-results/0",
       "r.json: format: expected \"bullseye-results/1\", got \"bullseye-results/0\""},
      {"/format", discarded, "r.json: format: missing"},
      {"/targets", json::object(), "r.json: targets: must be a list"},
      {"/targets", discarded, "r.json: targets: missing"},
      {"/targets/1/evaluation/heading_robustness/1/robustness_radius_mm", "wide",
       "r.json: targets[best].evaluation.heading_robustness[1].robustness_radius_mm: must be a "
       "number"},
      {"/targets/1/evaluation/heading_robustness/0/valid_triangles/2", -4,
       "r.json: targets[best].evaluation.heading_robustness[0].valid_triangles[2]: must be a "
       "triangle index >= 0"},
      {"/targets/1/evaluation/robustness_radius_mm", discarded,
       "r.json: targets[best].evaluation.robustness_radius_mm: missing"},
      {"/targets/1/evaluation/insertion_point_ras", json::array({1, 2}),
       "r.json: targets[best].evaluation.insertion_point_ras: must be three numbers"},
      {"/targets/1/evaluation/valid_boundary_distance_mm/0", discarded,
       "r.json: targets[best].evaluation.valid_boundary_distance_mm: must have one distance per "
       "valid triangle (19 for 20)"},
      {"/targets/1/evaluation/funnel/discs/3/radius_mm", -1.0,
       "r.json: targets[best].evaluation.funnel.discs[3].radius_mm: must be >= 0"},
      {"/targets/1/evaluation/funnel/plan_collides", "no",
       "r.json: targets[best].evaluation.funnel.plan_collides: must be true or false"},
      {"/targets/0/target_ras", "here", "r.json: targets[low-r].target_ras: must be three numbers"},
      {"/targets/0/status", 3, "r.json: targets[low-r].status: must be a string"},
      {"/targets/0/history/0/seconds", discarded,
       "r.json: targets[low-r].history[0].seconds: missing"},
      {"/targets/0/plan/sections", discarded, "r.json: targets[low-r].plan: sections"},
      {"/targets/2/evaluation", json::object(),
       "r.json: targets[unreachable].evaluation: an evaluation without a plan"},
      {"/targets/3/name", 7, "r.json: targets[3].name: must be a string"},
      {"/targets/3", "middle", "r.json: targets[3]: must be an object"},
      {"/software/libraries", json::array(),
       "r.json: software.libraries: must be an object (library name -> version)"},
      {"/options/budget_s", "soon", "r.json: options.budget_s"},
      {"/needle/diameter_mm", "thin", "r.json: needle.diameter_mm: must be a number"},
      {"/targets/1/start_region/triangle_plans/3", 2,
       "r.json: targets[best].start_region.triangle_plans[3]: must name one of the region's 2 "
       "plans (0 to 2 - 1)"},
      {"/targets/1/start_region/triangle_plans/0", discarded,
       "r.json: targets[best].start_region.triangle_plans: must name one plan per valid triangle "
       "(19 for 20)"},
      {"/targets/1/start_region/valid_pieces/0/plan", -1,
       "r.json: targets[best].start_region.valid_pieces[0].plan: must name one of the region's 2 "
       "plans (0 to 2 - 1)"},
      {"/targets/1/start_region/robustness_radius_mm", -0.5,
       "r.json: targets[best].start_region.robustness_radius_mm: must be >= 0"},
      {"/targets/1/start_region/centre_plan", 5,
       "r.json: targets[best].start_region.centre_plan: must name one of the region's 2 plans (0 "
       "to 2 - 1)"},
      {"/targets/1/start_region/plans", json::array(),
       "r.json: targets[best].start_region.plans: must hold at least the centre's plan"},
      {"/targets/1/start_region/plans/1/file", discarded,
       "r.json: targets[best].start_region.plans[1].file: missing"},
      {"/targets/1/start_region/heading_robustness/0/heading_error_deg", 0.0,
       "r.json: targets[best].start_region.heading_robustness[0].heading_error_deg: must be above "
       "0"},
      {"/targets/1/start_region/centre_ras", "c",
       "r.json: targets[best].start_region.centre_ras: must be three numbers"},
  };
  for (const Damage& d : damages) {
    SCOPED_TRACE(d.pointer);
    json damaged = testing::sampleResults();
    const json::json_pointer pointer(d.pointer);
    json& parent = damaged[pointer.parent_pointer()];
    if (d.value.is_discarded() && parent.is_array())
      parent.erase(std::stoul(pointer.back()));
    else if (d.value.is_discarded())
      parent.erase(pointer.back());
    else
      damaged[pointer] = d.value;
    testing::expectInputError([&] { readResultsDocument(damaged, "r.json"); }, {d.message});
  }
}

TEST(ResultsDocument, WhatOnlyTheReportShowsMayBeAbsentOrNull) {
  json sparse = testing::sampleResults();
  sparse.erase("software");
  sparse.erase("options");
  sparse["needle"] = nullptr;
  for (json& t : sparse["targets"]) {
    t.erase("target_source");
    t["target_clearance_mm"] = nullptr;
    t.erase("history");
    if (t["evaluation"].is_object()) {
      t["evaluation"].erase("heading_robustness");
      t["evaluation"].erase("valid_area_mm2");
    }
  }
  const ResultsDocument d = readResultsDocument(sparse, "r.json");
  EXPECT_FALSE(d.options);
  EXPECT_FALSE(d.needle.diameter_mm);
  EXPECT_TRUE(d.targets[1].evaluation->heading.empty());
  EXPECT_FALSE(d.targets[1].evaluation->valid_area_mm2);
  EXPECT_FALSE(d.targets[1].target_clearance_mm);
}

}  // namespace
}  // namespace bullseye::pipeline
