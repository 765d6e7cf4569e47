#include "ingest/inspect_report.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <vector>

#include "env/wall_potential.hpp"

namespace bullseye::pipeline {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// Clearance at the centroid of every insertion-surface triangle, sorted. Both
// robustness evaluations are bounded by the clearance at the start point, so this
// says how large R can get on a case before any planning.
std::vector<double> sortedWallClearances(const BuiltEnvironment& env) {
  const TriangleMesh& mesh = env.environment.surface->mesh();
  std::vector<double> values(mesh.triangleCount());
  for (std::size_t t = 0; t < values.size(); ++t)
    values[t] = env.environment.clearance->clearance(mesh.centroid(t));
  std::sort(values.begin(), values.end());
  return values;
}

std::vector<double> sortedWallPotential(const BuiltEnvironment& env) {
  std::vector<double> values = wallPotential(env.environment);
  std::sort(values.begin(), values.end());
  return values;
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty())
    return 0.0;
  const auto i = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(i, sorted.size() - 1)];
}

}  // namespace

nlohmann::json gridJson(const GridGeometry& g) {
  nlohmann::json direction = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    direction.push_back({g.direction(r, 0), g.direction(r, 1), g.direction(r, 2)});
  return {{"size", {g.size.x(), g.size.y(), g.size.z()}},
          {"spacing_mm", vec(g.spacing)},
          {"origin_ras", vec(g.origin)},
          {"direction_ras", direction}};
}

nlohmann::json inspectJson(const CaseFile& c, const BuiltEnvironment& env) {
  nlohmann::json j;
  j["case_id"] = c.case_id;
  j["case_file"] = c.source.string();
  j["reference_grid"] = gridJson(env.reference_grid);
  j["domain_grid"] = gridJson(env.domain_grid);
  nlohmann::json images = nlohmann::json::array();
  for (const auto& im : env.images) {
    images.push_back({{"role", im.role},
                      {"source", im.source},
                      {"grid", gridJson(im.grid)},
                      {"nonzero_voxels", im.nonzero},
                      {"resampled", im.resampled}});
  }
  j["images"] = images;
  j["lung_voxels"] = env.lung_voxels;
  j["lung_from"] = c.lung ? "segmentations.lung" : "segmentations.lobes";
  j["lobes"] = lobesJson(env.lobes);
  j["obstacles"] = {{"voxels", env.obstacle_voxels},
                    {"volume_ml", env.obstacle_volume_ml},
                    {"fissures_are_obstacles", c.obstacles.fissures_are_obstacles},
                    {"safety_margin_mm", c.obstacles.safety_margin_mm},
                    {"min_vessel_diameter_mm", c.obstacles.min_vessel_diameter_mm},
                    {"voxel_model", toString(c.obstacles.voxel_model)}};
  j["clearance"] = {{"kind", env.environment.clearance->name()},
                    {"resolution_mm", env.environment.clearance->resolution()}};
  const SurfaceSummary& s = env.surface;
  j["surface"] = {{"source", s.source},
                  {"raw_triangles", s.raw_triangles},
                  {"triangles", s.triangles},
                  {"vertices", s.vertices},
                  {"area_mm2", s.area_mm2},
                  {"mean_edge_mm", s.mean_edge_mm},
                  {"open_edges", s.open_edges},
                  {"non_manifold_edges", s.non_manifold_edges},
                  {"outward_normal_fraction", s.outward_fraction},
                  {"winding_flipped", s.flipped},
                  {"bounds_min_ras", vec(s.bounds_min)},
                  {"bounds_max_ras", vec(s.bounds_max)},
                  {"centroid_ras", vec(s.centroid)}};
  if (s.scope_outer_diameter_mm > 0.0) {
    j["surface"]["bronchoscope"] = {{"outer_diameter_mm", s.scope_outer_diameter_mm},
                                    {"area_before_mm2", s.area_before_scope_mm2},
                                    {"reached_fraction", s.area_mm2 / s.area_before_scope_mm2}};
  }
  const std::vector<double> wall = sortedWallClearances(env);
  j["surface"]["clearance_mm"] = {{"median", quantile(wall, 0.5)},
                                  {"p90", quantile(wall, 0.9)},
                                  {"p99", quantile(wall, 0.99)},
                                  {"max", quantile(wall, 1.0)}};
  const std::vector<double> potential = sortedWallPotential(env);
  j["surface"]["potential_mm"] = {{"median", quantile(potential, 0.5)},
                                  {"p90", quantile(potential, 0.9)},
                                  {"p99", quantile(potential, 0.99)},
                                  {"max", quantile(potential, 1.0)}};
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : env.targets) {
    const TargetCeiling ceiling = targetCeiling(env.environment, t.ras);
    targets.push_back(
        {{"name", t.name},
         {"ras", vec(t.ras)},
         {"clearance_mm", t.clearance_mm},
         {"source", t.source},
         {"voxels", t.voxels},
         {"ceiling_mm",
          ceiling.triangle >= 0 ? nlohmann::json(ceiling.ceiling_mm) : nlohmann::json(nullptr)},
         {"problem", t.unplannable_reason.empty() ? nlohmann::json(nullptr)
                                                  : nlohmann::json(t.unplannable_reason)}});
  }
  j["targets"] = targets;
  j["needle"] = {{"r_min_mm", c.needle.min_radius_mm},
                 {"max_length_mm", c.needle.max_length_mm},
                 {"diameter_mm", c.needle.diameter_mm}};
  j["planner"] = c.planner;
  j["output"] = c.output.string();
  nlohmann::json stages = nlohmann::json::array();
  double peak = 0.0;
  for (const auto& st : env.stages) {
    stages.push_back({{"name", st.name}, {"seconds", st.seconds}, {"peak_rss_mb", st.peak_rss_mb}});
    peak = std::max(peak, st.peak_rss_mb);
  }
  j["stages"] = stages;
  j["environment_cache"] = {{"outcome", toString(env.cache.outcome)},
                            {"entry", env.cache.entry.string()},
                            {"note", env.cache.note}};
  j["total_seconds"] = env.total_seconds;
  j["peak_rss_mb"] = peak;
  return j;
}

std::string inspectText(const CaseFile& c, const BuiltEnvironment& env) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "case " << c.case_id << " (" << c.source.string() << ")\n";
  o << "reference grid: " << env.reference_grid.describe() << "\n";
  o << "domain (lung box + margin): " << env.domain_grid.describe() << "\n";
  o << "images:\n";
  for (const auto& im : env.images) {
    o << "  " << std::left << std::setw(18) << im.role << std::right << " " << im.source << "\n"
      << "      " << im.grid.describe() << "\n";
    if (im.role != "ct") {
      o << "      " << im.nonzero << " non-zero voxels"
        << (im.resampled ? " (resampled, nearest)" : "") << "\n";
    }
  }
  o << "lung: " << env.lung_voxels << " voxels\n";
  o << "obstacles: " << env.obstacle_voxels << " voxels, " << env.obstacle_volume_ml
    << " mL in the domain" << (c.obstacles.fissures_are_obstacles ? " (fissures included)" : "")
    << "\n";
  if (c.obstacles.min_vessel_diameter_mm > 0.0) {
    o << "  vessels thinner than " << c.obstacles.min_vessel_diameter_mm
      << " mm are not obstacles\n";
  }
  o << "clearance: " << env.environment.clearance->name() << ", resolution "
    << env.environment.clearance->resolution() << " mm\n";
  const SurfaceSummary& s = env.surface;
  o << "insertion surface: " << s.triangles << " triangles (" << s.raw_triangles
    << " before smoothing/decimation/"
    << "restriction), " << s.vertices << " vertices, area " << s.area_mm2 << " mm^2, mean edge "
    << s.mean_edge_mm << " mm\n"
    << "  open edges " << s.open_edges << ", non-manifold edges " << s.non_manifold_edges
    << ", normals out of the lumen " << 100.0 * s.outward_fraction << "%"
    << (s.flipped ? " (winding flipped)" : "") << "\n"
    << "  source: " << s.source << "\n";
  if (s.scope_outer_diameter_mm > 0.0) {
    o << "  bronchoscope: a " << s.scope_outer_diameter_mm << " mm scope reaches " << s.area_mm2
      << " of " << s.area_before_scope_mm2 << " mm^2 of the airway wall ("
      << 100.0 * s.area_mm2 / s.area_before_scope_mm2 << "%)\n";
  }
  const std::vector<double> wall = sortedWallClearances(env);
  o << "  clearance at the triangle centroids: median " << quantile(wall, 0.5) << ", 90% "
    << quantile(wall, 0.9) << ", 99% " << quantile(wall, 0.99) << ", max " << quantile(wall, 1.0)
    << " mm\n";
  const std::vector<double> potential = sortedWallPotential(env);
  o << "  potential (R the wall could offer: clearance less needle and margin, at most the "
       "airway's width): median "
    << quantile(potential, 0.5) << ", 90% " << quantile(potential, 0.9) << ", 99% "
    << quantile(potential, 0.99) << ", max " << quantile(potential, 1.0) << " mm\n";
  o << "targets (" << env.targets.size() << "):\n";
  for (const auto& t : env.targets) {
    const TargetCeiling ceiling = targetCeiling(env.environment, t.ras);
    o << "  " << t.name << " at (" << t.ras.x() << ", " << t.ras.y() << ", " << t.ras.z()
      << ") RAS, clearance " << t.clearance_mm << " mm, ceiling ";
    if (ceiling.triangle >= 0)
      o << ceiling.ceiling_mm << " mm";
    else
      o << "none (no wall within reach)";
    o << "  [" << t.source << (t.voxels ? ", " + std::to_string(t.voxels) + " voxels" : "")
      << "]\n";
    if (!t.unplannable_reason.empty())
      o << "    not plannable: " << t.unplannable_reason << '\n';
  }
  o << "stages:\n";
  for (const auto& st : env.stages) {
    o << "  " << std::left << std::setw(22) << st.name << std::right << std::setw(8) << st.seconds
      << " s   peak " << std::setw(8) << std::setprecision(0) << st.peak_rss_mb
      << std::setprecision(2) << " MiB\n";
  }
  o << "total " << env.total_seconds << " s\n";
  o << "environment cache: " << toString(env.cache.outcome);
  if (!env.cache.entry.empty())
    o << " (" << env.cache.entry.string() << ")";
  if (!env.cache.note.empty())
    o << "; " << env.cache.note;
  o << "\n";
  return o.str();
}

}  // namespace bullseye::pipeline
