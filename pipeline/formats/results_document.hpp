#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "formats/plan_json.hpp"
#include "formats/plan_options.hpp"

namespace bullseye::pipeline {

// results.json as its readers see it (docs/results-format.md): the one reader of the
// "bullseye-results/1" document that the planning job writes. The report, the views,
// the exports and verify take what they show or check from here, never from the JSON.
// Every coordinate is RAS mm.
//
// Reading is strict: a key the format defines must have its type wherever it appears,
// and one error names the file, the target and the key:
//   "run/results.json: targets[nodule-1].evaluation.heading_robustness[1].
//    robustness_radius_mm: must be a number".
// What every consumer needs is required; what only the report shows may be absent or
// null (written by an older bullseye, or not measured), and reads as "unknown".

inline constexpr const char* kResultsFormat = "bullseye-results/1";

struct ResultsSoftware {
  std::string name, version, commit;
  std::vector<std::pair<std::string, std::string>> libraries;  // name, version
};

struct ResultsNeedle {
  std::optional<double> r_min_mm, max_length_mm, diameter_mm;
};

struct ResultsEnvironment {
  std::optional<std::size_t> surface_triangles;  // U's triangle ids index this surface
  std::string obstacle_voxel_model = "centre";   // results before the choice: the centres
};

struct ResultsWarningThresholds {
  double vessel_clearance_mm = 0.0;  // 0: off
  double pleura_distance_mm = 0.0;   // 0: off
  bool fissure_crossing = false;
};

struct HistoryRecord {
  double seconds = 0.0;
  double best_radius_mm = 0.0;
};

struct FunnelDiscRecord {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();
  double radius_mm = 0.0;
};

struct ValidPieceRecord {
  std::array<Eigen::Vector3d, 3> corners;
  double boundary_distance_mm = 0.0;
};

// One R(alpha): the heading error, its radius and U(alpha).
struct HeadingRecord {
  double heading_error_deg = 0.0;
  double radius_mm = 0.0;
  std::optional<double> valid_area_mm2;
  std::vector<int> valid_triangles;
};

struct EvaluationRecord {
  double radius_mm = 0.0;
  std::string radius_limited_by;
  Eigen::Vector3d insertion_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d insertion_normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d insertion_direction = Eigen::Vector3d::UnitZ();
  std::optional<double> insertion_angle_deg;  // between the direction and n_1
  std::optional<double> funnel_radius_at_insertion_mm;
  std::optional<double> valid_area_mm2;
  std::vector<int> valid_triangles;
  std::vector<double> boundary_distance_mm;  // one per valid triangle
  std::optional<std::vector<int>> partial_triangles;
  std::vector<ValidPieceRecord> valid_pieces;
  std::vector<HeadingRecord> heading;  // increasing alpha
  bool plan_collides = false;
  std::optional<double> min_plan_clearance_mm;
  std::vector<FunnelDiscRecord> discs;
};

// U* (start_region; issue 33): every piece names the plan of `plans` that certifies it.
struct RegionPieceRecord {
  int triangle = -1;
  int plan = 0;
  std::array<Eigen::Vector3d, 3> corners;  // to 0.1 um, for drawing
};

struct RegionSurfaceRecord {
  double radius_mm = 0.0;  // R* (or R*(alpha))
  std::string radius_limited_by;
  bool centre_plan_own = false;  // U* and R* are the centre plan's own
  std::optional<double> valid_area_mm2;
  std::vector<int> valid_triangles;
  std::vector<int> triangle_plans;  // one per valid triangle
  std::vector<int> partial_triangles;
  std::vector<RegionPieceRecord> valid_pieces;
};

struct RegionHeadingRecord {
  double heading_error_deg = 0.0;
  RegionSurfaceRecord surface;
};

struct RegionPlanRecord {
  double radius_mm = 0.0;  // the plan's own R
  Eigen::Vector3d insertion_point = Eigen::Vector3d::Zero();
  std::string file;  // its plan file, relative to the output folder
  PlanFile plan;
};

struct StartRegionRecord {
  RegionSurfaceRecord surface;
  int centre_plan = 0;  // index into plans: c is its p_1
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_normal = Eigen::Vector3d::UnitZ();
  int start_triangle = -1;
  std::vector<RegionPlanRecord> plans;
  std::vector<RegionHeadingRecord> heading;  // increasing alpha
  std::optional<double> seconds;
  std::optional<long long> candidates;
  // The most any start region about c can promise (ceiling.radius_mm; absent in
  // results from before it, or where the bound does not apply), and what bounds it.
  std::optional<double> ceiling_mm;
  std::string ceiling_limited_by;
};

// One obstacle kind's distance from the plan (path.clearances[]).
struct ClearanceRecord {
  std::string structure;
  bool obstacle = false;
  std::optional<double> clearance_mm, at_mm, more_than_mm, min_diameter_mm;
};

// Where a plan crosses a fissure, and between which lobes when the case has them.
struct FissureCrossingRecord {
  double at_mm = 0.0;
  std::string from_lobe, to_lobe;  // empty: no lobes, or none named there
};

struct PathRecord {
  std::vector<ClearanceRecord> clearances;
  bool fissures_segmented = false;
  std::string fissures_from;            // "segmentation", "lobes", or "" (none; older files)
  std::string entry_lobe, target_lobe;  // "" without lobes
  std::vector<FissureCrossingRecord> fissure_crossings;
  std::optional<bool> target_across_fissure;
  std::optional<double> parenchyma_depth_mm;
  std::string error;  // the mask could not measure the plan
};

// The scope's way to p_1 along the airway tree (targets[i].route).
struct RouteRecord {
  bool found = false;
  int generation = 0;
  double length_mm = 0.0;
  double narrowest_lumen_diameter_mm = 0.0;
  std::optional<double> tightest_bend_radius_mm;  // none: straighter than its span
  Eigen::Vector3d arrival_direction = Eigen::Vector3d::Zero();
  double scope_to_needle_angle_deg = 0.0;
  std::optional<bool> scope_fits;  // none: the case sets no bronchoscope
  // The centreline from the trachea's top to the exit's node, and its forks: the
  // index of the first point of each new generation, and that generation (empty in
  // results from before them).
  std::vector<Eigen::Vector3d> centreline;
  struct Fork {
    int index = 0;
    int generation = 0;
  };
  std::vector<Fork> forks;
};

struct WarningRecord {
  std::string code, reason;
};

struct TargetRecord {
  std::string name;
  std::string where;  // "FILE: targets[NAME]", for the errors of what reads it further
  Eigen::Vector3d target_ras = Eigen::Vector3d::Zero();
  std::string status;
  std::string target_source;
  std::string target_problem;  // empty: the target was plannable
  std::optional<double> target_clearance_mm;
  std::optional<long long> plans_found;
  double best_radius_mm = 0.0;
  std::optional<double> first_plan_seconds, seconds;
  std::vector<HistoryRecord> history;
  std::optional<PlanFile> plan;
  std::optional<EvaluationRecord> evaluation;
  std::optional<StartRegionRecord> start_region;  // absent before issue 33
  std::optional<PathRecord> path;
  std::optional<RouteRecord> route;  // absent before issue 34
  std::vector<WarningRecord> warnings;
  std::optional<double> insertion_airway_width_mm, target_pleura_distance_mm, ceiling_mm,
      radius_over_ceiling;
  std::string target_lobe;  // "" without lobes (segmentations.lobes)
};

struct ResultsDocument {
  std::string source;  // the file, as errors name it
  std::string case_id;
  std::string case_file;  // absolute path of the case's YAML; empty when not written
  std::string created_utc;
  ResultsSoftware software;
  std::optional<PlanJobOptions> options;
  ResultsNeedle needle;
  double safety_margin_mm = 0.0;
  ResultsEnvironment environment;
  std::optional<double> placement_tolerance_mm;
  ResultsWarningThresholds warning_thresholds;
  std::vector<TargetRecord> targets;
};

// Throws bullseye::InputError "<source>: <key path>: <problem>" for the first field
// that breaks the format.
ResultsDocument readResultsDocument(const nlohmann::json& results, const std::string& source);
// The same for a file (missing, not JSON, or not this format).
ResultsDocument readResultsFile(const std::filesystem::path& file);

}  // namespace bullseye::pipeline
