#include "formats/result_json.hpp"

#include <algorithm>
#include <cmath>

#include "formats/plan_json.hpp"
#include "geometry/angles.hpp"
#include "version.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

std::string toString(RadiusLimit limit) {
  switch (limit) {
    case RadiusLimit::None:
      return "none";
    case RadiusLimit::RejectedTriangle:
      return "rejected_triangle";
    case RadiusLimit::OpenEdge:
      return "open_edge";
    case RadiusLimit::EmptySurface:
      return "empty_surface";
    case RadiusLimit::WholeComponentValid:
      return "whole_component_valid";
    case RadiusLimit::PlanCollides:
      return "plan_collides";
  }
  return "unknown";
}

json softwareJson(const LibraryVersions& library_versions) {
  json libraries = json::object();
  for (const auto& [name, version] : library_versions)
    libraries[name] = version;
  return {{"name", "bullseye"},
          {"version", softwareVersion()},
          {"commit", softwareCommit()},
          {"libraries", libraries}};
}

namespace {

// For drawing and lookup: corners to 0.1 um keep results.json small (a piece is ~120 bytes).
json drawnPoint(const Eigen::Vector3d& p) {
  json out = json::array();
  for (int i = 0; i < 3; ++i)
    out.push_back(std::round(p[i] * 1e4) / 1e4);
  return out;
}

json unionSurfaceToJson(const UnionRegion& region) {
  const ValidInsertionSurface& u = region.surface;
  json pieces = json::array();
  for (const SurfacePiece& piece : u.valid_pieces)
    pieces.push_back({{"triangle", piece.triangle},
                      {"plan", piece.member},
                      {"corners_ras",
                       {drawnPoint(piece.corners[0]), drawnPoint(piece.corners[1]),
                        drawnPoint(piece.corners[2])}}});
  return {{"robustness_radius_mm", region.radius.radius_mm},
          {"radius_limited_by", toString(region.radius.limited_by)},
          {"centre_plan_own", region.member_own},
          {"valid_area_mm2", u.valid_area_mm2},
          {"valid_triangles", u.valid_triangles},
          {"triangle_plans", u.triangle_members},
          {"partial_triangles", u.partial_triangles},
          {"valid_pieces", pieces}};
}

}  // namespace

json evaluationToJson(const PlanEvaluation& e) {
  json discs = json::array();
  for (const FunnelSample& s : e.funnel.samples) {
    discs.push_back({{"arc_length_mm", s.arc_length},
                     {"section", s.section},
                     {"centre_ras", toJson(s.centre)},
                     {"tangent", toJson(s.tangent)},
                     {"radius_mm", s.radius},
                     {"beta_rad", s.beta},
                     {"clearance_mm", s.clearance},
                     {"shrunk", s.shrunk}});
  }
  const auto drawn = drawnPoint;
  json pieces = json::array();
  for (const SurfacePiece& piece : e.surface.valid_pieces) {
    pieces.push_back(
        {{"triangle", piece.triangle},
         {"corners_ras",
          {drawn(piece.corners[0]), drawn(piece.corners[1]), drawn(piece.corners[2])}},
         {"boundary_distance_mm", std::round(piece.boundary_distance_mm * 1e4) / 1e4}});
  }
  json open_edges = json::array();
  for (const auto& edge : e.surface.open_edges)
    open_edges.push_back({edge[0], edge[1]});
  json heading = json::array();
  for (const HeadingRobustness& h : e.heading) {
    heading.push_back({{"heading_error_deg", h.heading_error_deg},
                       {"robustness_radius_mm", h.radius.radius_mm},
                       {"radius_limited_by", toString(h.radius.limited_by)},
                       {"valid_area_mm2", h.surface.valid_area_mm2},
                       {"valid_triangles", h.surface.valid_triangles},
                       {"partial_triangles", h.surface.partial_triangles}});
  }
  const Eigen::Vector3d direction = e.funnel.atInsertion().tangent;
  // Between the heading at p_1 and n_1; none where the search found no wall.
  const double norms = direction.norm() * e.surface.insertion_normal.norm();
  const json angle = norms > 0.0
                         ? json(radiansToDegrees(std::acos(std::clamp(
                               direction.dot(e.surface.insertion_normal) / norms, -1.0, 1.0))))
                         : json(nullptr);
  return {
      {"robustness_radius_mm", e.radius.radius_mm},
      {"radius_limited_by", toString(e.radius.limited_by)},
      {"limiting_triangle", e.radius.limiting_triangle},
      {"insertion_point_ras", toJson(e.surface.insertion_point)},
      {"insertion_normal_ras", toJson(e.surface.insertion_normal)},
      {"insertion_direction_ras", toJson(direction)},
      {"insertion_angle_deg", angle},
      {"start_triangle", e.surface.start_triangle},
      {"start_offset_mm", e.surface.start_offset_mm},
      {"funnel_radius_at_insertion_mm", e.funnel.atInsertion().radius},
      {"valid_area_mm2", e.surface.valid_area_mm2},
      {"valid_triangles", e.surface.valid_triangles},
      {"valid_boundary_distance_mm", e.surface.boundary_distance_mm},
      {"partial_triangles", e.surface.partial_triangles},
      {"valid_pieces", pieces},
      {"rejected_triangles", e.surface.rejected_triangles},
      {"open_edges", open_edges},
      {"heading_robustness", heading},
      {"funnel",
       {{"extension_length_mm", e.funnel.extension_length},
        {"plan_collides", e.funnel.plan_collides},
        {"min_plan_clearance_mm", e.funnel.min_plan_clearance},
        {"split_sections", e.funnel.split_plan.sections().size()},
        {"discs", discs}}},
      {"timings_ms",
       {{"funnel", e.funnel_ms},
        {"surface_search", e.search_ms},
        {"metric", e.metric_ms},
        {"heading", e.heading_ms}}},
  };
}

std::vector<std::string> regionPlanFiles(const std::string& target_stem, std::size_t plans) {
  std::vector<std::string> files;
  for (std::size_t k = 0; k < plans; ++k)
    files.push_back("plans/region/" + target_stem + "-" + std::to_string(k) + ".plan.json");
  return files;
}

json startRegionToJson(const StartRegion& region, const NeedleParameters& needle,
                       const Eigen::Vector3d& target, const std::vector<std::string>& plan_files) {
  json plans = json::array();
  for (std::size_t k = 0; k < region.plans.size(); ++k)
    plans.push_back({{"robustness_radius_mm", region.plan_radius_mm.at(k)},
                     {"insertion_point_ras", toJson(region.plans[k].insertionPose().position)},
                     {"file", plan_files.at(k)},
                     {"plan", planToJson(region.plans[k], needle, target)}});
  json heading = json::array();
  for (const StartRegion::Heading& h : region.heading) {
    json entry = unionSurfaceToJson(h.region);
    entry["heading_error_deg"] = h.heading_error_deg;
    heading.push_back(std::move(entry));
  }
  json out = unionSurfaceToJson(region.region);
  out["centre_plan"] = region.region.centre_member;
  out["centre_ras"] = toJson(region.region.surface.insertion_point);
  out["centre_normal_ras"] = toJson(region.region.surface.insertion_normal);
  out["start_triangle"] = region.region.surface.start_triangle;
  out["plans"] = std::move(plans);
  out["heading_robustness"] = std::move(heading);
  out["candidates"] = region.candidates;
  out["seconds"] = region.seconds;
  out["keep_seconds"] = region.keep_seconds;
  out["kept_bytes"] = region.kept_bytes;
  const StartRegionCeiling& ceiling = region.ceiling;
  const bool bounded = std::isfinite(ceiling.radius_mm);
  const bool pointed = ceiling.hasLimitingPoint();
  out["ceiling"] = {
      {"radius_mm", bounded ? json(ceiling.radius_mm) : json(nullptr)},
      {"limited_by", toString(ceiling.limited_by)},
      {"limiting_point_ras", pointed ? toJson(ceiling.limiting_point) : json(nullptr)}};
  return out;
}

json searchToJson(const TargetSearchResult& r, const NeedleParameters& needle,
                  const Eigen::Vector3d& target) {
  json history = json::array();
  for (const HistoryPoint& h : r.history) {
    history.push_back(
        {{"seconds", h.seconds}, {"iteration", h.iteration}, {"best_radius_mm", h.best_radius_mm}});
  }
  json out = {{"status", toString(r.status)},
              {"plans_found", r.plans_found},
              {"best_radius_mm", r.best_radius_mm},
              {"first_plan_seconds",
               r.first_plan_seconds < 0.0 ? json(nullptr) : json(r.first_plan_seconds)},
              {"seconds", r.seconds},
              {"evaluation_seconds", r.evaluation_seconds},
              {"history", history},
              {"statistics",
               {{"iterations", r.statistics.iterations},
                {"nodes", r.statistics.nodes},
                {"trees", r.statistics.trees},
                {"connections", r.statistics.plans},
                {"collision_rejections", r.statistics.collision_rejections},
                {"pruned", r.statistics.pruned},
                {"skipped_plans", r.statistics.skipped_plans},
                {"direct_attempts", r.statistics.direct_attempts},
                {"direct_plans", r.statistics.direct_plans}}}};
  out["plan"] = r.best_plan ? planToJson(*r.best_plan, needle, target) : json(nullptr);
  out["evaluation"] = r.best_evaluation ? evaluationToJson(*r.best_evaluation) : json(nullptr);
  return out;
}

}  // namespace bullseye::pipeline
