#include "formats/exports.hpp"

#include <cctype>
#include <set>

#include "errors.hpp"
#include "formats/file_names.hpp"
#include "formats/results_document.hpp"
#include "formats/staged_output.hpp"
#include "geometry/tube_mesh.hpp"
#include "palette.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kMarkupsSchema =
    "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/"
    "Schema/markups-schema-v1.0.3.json#";

// Plan points every `step` mm plus every section joint and the end, no duplicates.
std::vector<Eigen::Vector3d> planPoints(const Plan& plan, double step) {
  std::vector<Eigen::Vector3d> points;
  for (const PlanSample& s : plan.sample(step)) {
    if (points.empty() || (s.pose.position - points.back()).norm() > 1e-3)
      points.push_back(s.pose.position);
  }
  return points;
}

void writeJson(const fs::path& file, const json& doc) {
  writeFileAtomically(file, doc.dump(2) + "\n");
}

}  // namespace

json markupsDocument(const std::string& type, const std::string& name,
                     const std::vector<MarkupPoint>& points, const std::array<double, 3>& colour) {
  json control_points = json::array();
  int id = 0;
  for (const MarkupPoint& p : points) {
    control_points.push_back({{"id", std::to_string(++id)},
                              {"label", p.label},
                              {"description", p.description},
                              {"associatedNodeID", ""},
                              {"position", {p.position.x(), p.position.y(), p.position.z()}},
                              {"orientation", {-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0}},
                              {"selected", false},
                              {"locked", true},
                              {"visibility", true},
                              {"positionStatus", "defined"}});
  }
  json markup = {{"type", type},
                 {"name", name},
                 {"coordinateSystem", "RAS"},
                 {"coordinateUnits", "mm"},
                 {"locked", true},
                 {"fixedNumberOfControlPoints", true},
                 {"labelFormat", "%N-%d"},
                 {"lastUsedControlPointNumber", id},
                 {"controlPoints", control_points},
                 {"measurements", json::array()},
                 {"display",
                  {{"visibility", true},
                   {"opacity", 1.0},
                   {"color", colour},
                   {"selectedColor", colour},
                   {"propertiesLabelVisibility", true},
                   {"pointLabelsVisibility", type == "Fiducial"},
                   {"textScale", 3.0},
                   {"glyphType", "Sphere3D"},
                   {"glyphScale", 2.0},
                   {"lineThickness", 0.3}}}};
  return {{"@schema", kMarkupsSchema}, {"markups", json::array({markup})}};
}

std::vector<fs::path> writeExports(const fs::path& dir, const json& results,
                                   const TriangleMesh* airway, const std::string& source) {
  const ResultsDocument document = readResultsDocument(results, source);
  fs::create_directories(dir);
  std::vector<fs::path> written;
  if (airway && !airway->triangles.empty()) {
    writeMeshFile(dir / "airway.ply", *airway);
    written.push_back(dir / "airway.ply");
  }
  const double needle_radius = 0.5 * document.needle.diameter_mm.value_or(1.0);
  std::vector<std::string> names;
  for (const TargetRecord& target : document.targets)
    names.push_back(target.name);
  const std::vector<std::string> stems = uniqueFileStems(names);
  for (std::size_t index = 0; index < document.targets.size(); ++index) {
    const TargetRecord& target = document.targets[index];
    const std::string& name = target.name;
    const std::string& stem = stems[index];

    std::vector<MarkupPoint> points = {
        {name + " target", "biopsy target, RAS mm", target.target_ras}};
    if (target.evaluation)
      points.push_back({name + " insertion", "planned insertion point p_1, RAS mm",
                        target.evaluation->insertion_point});
    const fs::path points_file = dir / (stem + ".points.mrk.json");
    writeJson(points_file,
              markupsDocument("Fiducial", name + " points", points, palette::kMarkupPoints));
    written.push_back(points_file);

    if (!target.plan)
      continue;
    const Plan& plan = target.plan->plan;
    const std::vector<Eigen::Vector3d> centreline = planPoints(plan, 2.0);
    std::vector<MarkupPoint> curve;
    for (std::size_t i = 0; i < centreline.size(); ++i)
      curve.push_back({name + " plan " + std::to_string(i + 1), "", centreline[i]});
    const fs::path curve_file = dir / (stem + ".plan.mrk.json");
    writeJson(curve_file, markupsDocument("Curve", name + " plan", curve, palette::kMarkupPlan));
    written.push_back(curve_file);

    if (centreline.size() >= 2) {
      const fs::path tube = dir / (stem + ".plan-tube.ply");
      writeMeshFile(tube, tubeMesh(tubeRingsThrough(planPoints(plan, 1.0), {needle_radius}), 12,
                                   TubeEnds::Capped));
      written.push_back(tube);
    }
    if (!target.evaluation)
      continue;

    // The funnel: its discs (every ~1 mm), radius kept above zero so no ring collapses.
    const std::vector<FunnelDiscRecord>& discs = target.evaluation->discs;
    std::vector<Eigen::Vector3d> centres;
    std::vector<double> radii;
    for (std::size_t i = 0; i < discs.size(); ++i) {
      const bool last = i + 1 == discs.size();
      if (!centres.empty() && (discs[i].centre - centres.back()).norm() < (last ? 1e-3 : 1.0))
        continue;
      centres.push_back(discs[i].centre);
      radii.push_back(std::max(discs[i].radius_mm, 0.02));
    }
    if (centres.size() >= 2) {
      const fs::path funnel = dir / (stem + ".funnel.ply");
      writeMeshFile(funnel, tubeMesh(tubeRingsThrough(centres, radii), 24, TubeEnds::Capped));
      written.push_back(funnel);
    }

    if (airway && !target.evaluation->valid_triangles.empty()) {
      const ColouredMesh u = validSurfaceMesh(*airway, *target.evaluation, target.where);
      const fs::path file = dir / (stem + ".valid-surface.ply");
      writeMeshFile(file, u.mesh, u.colours);
      written.push_back(file);
    }
    if (airway && target.start_region &&
        !(target.start_region->surface.valid_triangles.empty() &&
          target.start_region->surface.valid_pieces.empty())) {
      const ColouredMesh region = startRegionMesh(*airway, *target.start_region, target.where);
      const fs::path file = dir / (stem + ".start-region.ply");
      writeMeshFile(file, region.mesh, region.colours);
      written.push_back(file);
    }
  }
  return written;
}

}  // namespace bullseye::pipeline
