#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "formats/plan_json.hpp"
#include "geometry/plan.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::pipeline::testing {

// A two-section plan from (0, 0, 0) heading +z: 20 mm straight, then 30 mm curving.
inline Plan sampleTestPlan() {
  Plan plan;
  const Arc straight{Pose(), kStraight, 20.0, 0.0};
  plan.append(straight);
  plan.append(Arc{straight.end(), 150.0, 30.0, 0.5});
  return plan;
}

// A flat 10 x 10 grid of quads (200 triangles) in the plane z = 0, normal +z.
inline TriangleMesh gridTestMesh() {
  TriangleMesh mesh;
  const int n = 11;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      mesh.vertices.emplace_back(-5.0 + i, -5.0 + j, 0.0);
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      mesh.triangles.push_back({a, a + 1, a + n + 1});
      mesh.triangles.push_back({a, a + n + 1, a + n});
    }
  }
  return mesh;
}

// One target of a results document; radius < 0 means "no plan found".
inline nlohmann::json sampleTarget(const std::string& name, double radius, double clearance) {
  using nlohmann::json;
  const Plan plan = sampleTestPlan();
  const NeedleParameters needle;
  json t = {{"name", name},
            {"target_ras", toJson(plan.target())},
            {"target_source", "label nodules.nii.gz"},
            {"target_clearance_mm", 12.5},
            {"status", radius < 0 ? "no_plan" : "found"},
            {"plans_found", radius < 0 ? 0 : 17},
            {"best_radius_mm", radius < 0 ? 0.0 : radius},
            {"first_plan_seconds", radius < 0 ? json(nullptr) : json(0.25)},
            {"seconds", 5.0},
            {"history",
             json::array({{{"seconds", 0.25}, {"iteration", 10}, {"best_radius_mm", radius}}})}};
  if (radius < 0) {
    t["plan"] = nullptr;
    t["evaluation"] = nullptr;
    return t;
  }
  t["plan"] = planToJson(plan, needle, plan.target());
  json discs = json::array();
  for (double s = -10.0; s <= plan.totalLength() + 1e-9; s += 0.5) {
    const Pose p = plan.poseAt(std::max(s, 0.0));
    const Eigen::Vector3d c =
        s < 0 ? Eigen::Vector3d(p.position + s * p.rotation.col(2)) : p.position;
    discs.push_back({{"centre_ras", toJson(c)},
                     {"tangent", toJson(Eigen::Vector3d(p.rotation.col(2)))},
                     {"radius_mm", std::max(0.0, 6.0 * (1.0 - s / plan.totalLength()))},
                     {"clearance_mm", clearance + 3.0}});
  }
  json valid = json::array();
  json margins = json::array();
  for (int i = 90; i < 110; ++i) {
    valid.push_back(i);
    margins.push_back(1.0);
  }
  t["evaluation"] = {
      {"robustness_radius_mm", radius},
      {"radius_limited_by", "rejected_triangle"},
      {"valid_area_mm2", 10.0 * radius},
      {"insertion_point_ras", {0.0, 0.0, 0.0}},
      {"insertion_normal_ras", {0.0, 0.0, 1.0}},
      {"insertion_direction_ras", {0.0, 0.0, 1.0}},
      {"funnel_radius_at_insertion_mm", 4.0},
      {"valid_triangles", valid},
      {"valid_boundary_distance_mm", margins},
      {"heading_robustness",
       {{{"heading_error_deg", 2.0},
         {"robustness_radius_mm", 0.8 * radius},
         {"radius_limited_by", "rejected_triangle"},
         {"valid_area_mm2", 6.0 * radius},
         {"valid_triangles", {90, 91, 92}}},
        {{"heading_error_deg", 5.0},
         {"robustness_radius_mm", 0.5 * radius},
         {"radius_limited_by", "rejected_triangle"},
         {"valid_area_mm2", 3.0 * radius},
         {"valid_triangles", {90}}}}},
      {"funnel",
       {{"min_plan_clearance_mm", clearance}, {"plan_collides", false}, {"discs", discs}}}};
  // U* of two plans (the same one twice, for the format): plan 0 certifies the even
  // triangles, plan 1 the odd ones and one piece.
  json triangle_plans = json::array();
  for (int i = 90; i < 110; ++i)
    triangle_plans.push_back(i % 2);
  const auto region_plan = [&](int k, double own) {
    return json{{"robustness_radius_mm", own},
                {"insertion_point_ras", {0.0, 0.0, 0.0}},
                {"file", "plans/region/" + name + "-" + std::to_string(k) + ".plan.json"},
                {"plan", planToJson(plan, needle, plan.target())}};
  };
  const json piece = {{"triangle", 110},
                      {"plan", 1},
                      {"corners_ras", {{0.0, 0.0, 0.0}, {0.5, 0.0, 0.0}, {0.0, 0.5, 0.0}}}};
  t["start_region"] = {{"robustness_radius_mm", 1.25 * radius},
                       {"radius_limited_by", "rejected_triangle"},
                       {"centre_plan_own", false},
                       {"valid_area_mm2", 14.0 * radius},
                       {"valid_triangles", valid},
                       {"triangle_plans", triangle_plans},
                       {"partial_triangles", {110}},
                       {"valid_pieces", {piece}},
                       {"centre_plan", 0},
                       {"centre_ras", {0.0, 0.0, 0.0}},
                       {"centre_normal_ras", {0.0, 0.0, 1.0}},
                       {"start_triangle", 100},
                       {"plans", {region_plan(0, radius), region_plan(1, 0.5 * radius)}},
                       {"heading_robustness",
                        {{{"heading_error_deg", 2.0},
                          {"robustness_radius_mm", radius},
                          {"radius_limited_by", "rejected_triangle"},
                          {"centre_plan_own", false},
                          {"valid_area_mm2", 9.0 * radius},
                          {"valid_triangles", {90, 91}},
                          {"triangle_plans", {0, 1}},
                          {"partial_triangles", json::array()},
                          {"valid_pieces", json::array()}}}},
                       {"candidates", 8},
                       {"seconds", 0.05},
                       {"ceiling",
                        {{"radius_mm", 1.5 * radius},
                         {"limited_by", "faces_away"},
                         {"limiting_point_ras", {1.0, 2.0, 3.0}}}}};
  return t;
}

// A results document with three planned targets (R 1.5, 4.2, 3.0 mm) and one without.
inline nlohmann::json sampleResults(const std::string& case_id = "phantom-test") {
  using nlohmann::json;
  return {
      {"format", "bullseye-results/1"},
      {"coordinate_system", "RAS"},
      {"units", "mm"},
      {"case_id", case_id},
      {"case_file", "/data/cases/" + case_id + "/case.yaml"},
      {"created_utc", "2024-05-01T12:00:00Z"},
      {"software",
       {{"name", "bullseye"},
        {"version", "0.1.0"},
        {"commit", "abc123def456"},
        {"libraries", {{"Eigen", "3.4.0"}}}}},
      {"options", {{"planner", "rrt"}, {"evaluator", "funnel"}, {"budget_s", 5.0}, {"seed", 1}}},
      {"needle", {{"r_min_mm", 100.0}, {"max_length_mm", 150.0}, {"diameter_mm", 1.0}}},
      {"safety_margin_mm", 0.0},
      {"targets",
       json::array({sampleTarget("low-r", 1.5, 4.0), sampleTarget("best", 4.2, 0.6),
                    sampleTarget("unreachable", -1.0, 0.0), sampleTarget("middle", 3.0, 5.0)})}};
}

}  // namespace bullseye::pipeline::testing
