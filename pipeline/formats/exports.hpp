#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "formats/results_document.hpp"
#include "geometry/plan.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::pipeline {

// Files for 3D Slicer and other viewers, all in RAS millimetres:
//   airway.ply                    the airway wall (insertion surface), binary PLY
//   <target>.points.mrk.json      Slicer markups: the target and the planned insertion point
//   <target>.plan.mrk.json        Slicer markups curve: the plan, a point every 2 mm
//   <target>.valid-surface.ply    U with per-vertex bullseye colours (see validSurfaceMesh)
//   <target>.start-region.ply     U*, each triangle and piece coloured by its plan
//                                 (startRegionMesh)
//   <target>.plan-tube.ply        the needle along the plan (diameter of the needle)
//   <target>.funnel.ply           the funnel: its discs lofted into a tube
// Meshes are PLY (indexed, so vertex counts survive; 3D Slicer reads them). Mesh
// headers say SPACE=RAS, which 3D Slicer reads as the frame (it assumes LPS
// otherwise). <target> is the target name with characters other than letters,
// digits, '-' and '_' replaced by '_' (made unique when two names collide).
// Returns every file written. Throws InputError naming `source` and the field for
// results that do not read as bullseye-results/1 (readResultsDocument).
std::vector<std::filesystem::path> writeExports(const std::filesystem::path& dir,
                                                const nlohmann::json& results,
                                                const TriangleMesh* airway,
                                                const std::string& source = "results.json");

// --- pieces (for tests and other writers) --------------------------------------

struct MarkupPoint {
  std::string label;
  std::string description;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // RAS mm
};
// One markups document ("markups-schema-v1.0.3") with one markup of `type`
// ("Fiducial" or "Curve") in RAS mm.
nlohmann::json markupsDocument(const std::string& type, const std::string& name,
                               const std::vector<MarkupPoint>& points,
                               const std::array<double, 3>& colour);

using Rgb = std::array<std::uint8_t, 3>;
struct ColouredMesh {
  TriangleMesh mesh;
  std::vector<Rgb> colours;  // per vertex; empty = no colours
};

// U cut out of the airway mesh (results' valid_triangles), each vertex coloured with
// the bullseye view's map (palette.hpp) by the mean boundary distance of its
// triangles in U: pale at the funnel boundary, deep at the most robust part.
// Throws InputError "<where>.evaluation.valid_triangles: ..." for an id outside `airway`.
ColouredMesh validSurfaceMesh(const TriangleMesh& airway, const EvaluationRecord& evaluation,
                              const std::string& where = "results.json: targets[?]");

// U* (the results' start_region) cut out of the airway mesh: its valid triangles and
// its pieces, each with its own corners coloured by the plan that certifies it
// (palette::regionPlan). Throws InputError "<where>.start_region.valid_triangles: ..."
// for an id outside `airway`.
ColouredMesh startRegionMesh(const TriangleMesh& airway, const StartRegionRecord& region,
                             const std::string& where = "results.json: targets[?]");

// .stl (binary), .ply (binary; ASCII with per-vertex colours when given) or .glb (glTF 2.0),
// through assimp, written beside the destination first and then renamed.
void writeMeshFile(const std::filesystem::path& file, const TriangleMesh& mesh,
                   const std::vector<Rgb>& colours = {});

}  // namespace bullseye::pipeline
