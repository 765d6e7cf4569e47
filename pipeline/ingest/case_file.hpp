#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "env/voxel_cube_clearance.hpp"
#include "geometry/needle_parameters.hpp"

namespace bullseye::pipeline {

// A planning case, read from YAML (docs/case-format.md). Paths are resolved
// against the case file's folder after ${VAR} / ${VAR:-default} expansion;
// everything is validated on load and every problem throws bullseye::InputError
// naming the case file, the key and the problem.

// A label map: a file, or one named segment of a 3D Slicer .seg.nrrd.
struct LabelSource {
  std::filesystem::path file;
  std::string segment;  // empty: the file is a plain label map (non-zero = inside)
  std::string describe() const;
};

// One lobe of the lung (docs/case-format.md, "Lobes"): a mask (its non-zero voxels, or
// one segment of a .seg.nrrd), or one label value of a labelled map.
struct LobeSource {
  std::string key;   // where it came from in the case file: "segmentations.lobes[2]"
  std::string name;  // as results and the report name it: "lung_upper_lobe_left"
  LabelSource source;
  int label_value = 0;  // 0: every non-zero voxel of the source; else the voxels of this value
  std::string describe() const;  // the source, and the label value when there is one
};

// How the lung is built from lobe masks when no lung map is given (env/lobes.hpp).
struct LobeSettings {
  std::vector<LobeSource> lobes;  // at most 254, names unique
  double closing_radius_mm = 2.0;
};

struct TargetSpec {
  enum class Kind { Point, FromLabel, Random };
  Kind kind = Kind::Point;
  std::string key;  // where it came from in the case file: "targets[2]"
  // Point: an explicit RAS position (from `ras` or from a three-number `ras_file`).
  std::string name;
  Eigen::Vector3d ras = Eigen::Vector3d::Zero();
  // FromLabel: one target per 26-connected component, at its centroid.
  LabelSource label;
  std::string name_prefix = "nodule";
  // Random: inside the lung, outside obstacles, at least min_clearance_mm away.
  int count = 1;
  std::uint64_t seed = 0;
  double min_clearance_mm = 1.0;
};

enum class ResampleMode { None, Nearest };

struct ObstacleOptions {
  bool fissures_are_obstacles = false;
  double safety_margin_mm = 0.0;
  // Vessels thinner than this are not obstacles (0: every segmented vessel is). The
  // paper keeps only the major vessels; thin ones may be crossed.
  double min_vessel_diameter_mm = 0.0;
  // Obstacle voxels as their whole cells (the default: conservative, a needle cannot
  // pass between two diagonal voxels of one vessel) or as their centres (the paper's);
  // env/voxel_cube_clearance.hpp. A target that abuts a cell is reported as not
  // plannable (Target::unplannable_reason), the case's other targets are planned.
  VoxelModel voxel_model = VoxelModel::Cube;
};

struct CaseLimits {
  std::size_t max_voxels = 400'000'000;
};

// The bronchoscope that brings the needle to the airway wall (docs/case-format.md).
struct BronchoscopeSettings {
  double outer_diameter_mm = 0.0;  // 0: not set, every airway wall is an insertion surface
  // The tightest bend its route may take (results' route.scope_fits); 0: not judged.
  double min_bend_radius_mm = 0.0;
};

// What the report judges a plan by (docs/case-format.md).
struct ReportSettings {
  // The placement error to expect when the physician hands the needle off: an R
  // below it protects little in practice (docs/results-format.md cites the figures).
  double placement_tolerance_mm = 2.7;
  // Warnings on the path (docs/results-format.md, "Path risks"); 0 turns one off.
  // A plan closer than this to a vessel, centre line to the nearest vessel voxel
  // centre (the planner keeps at least the needle's radius plus the safety margin).
  double warn_vessel_clearance_mm = 2.0;
  // A target closer than this to the pleura (outside the lung mask).
  double warn_pleura_distance_mm = 10.0;
  // A plan that crosses a segmented fissure (fissures are not obstacles by default).
  bool warn_fissure_crossing = true;
};

struct CaseFile {
  std::filesystem::path source;  // the case file itself ("" when parsed from text)
  // What messages call the case: the file as it was named, or parseCaseFile's
  // display_name for a case parsed from text.
  std::string display_name;
  std::string case_id;
  std::optional<std::filesystem::path> ct;  // a file or a DICOM folder
  std::string ct_series_uid;                // which DICOM series, when a folder holds several
  LabelSource airways;
  LabelSource vessels;
  std::optional<LabelSource> lung;  // required unless lobes are given
  LobeSettings lobes;
  std::optional<LabelSource> fissures;
  std::vector<LabelSource> extra_obstacles;
  std::optional<std::filesystem::path> insertion_surface;  // a mesh file (assimp), RAS mm
  ResampleMode resample = ResampleMode::None;
  std::vector<TargetSpec> targets;
  NeedleParameters needle;
  // Planner options, kept as text for the planner to parse (keys checked here).
  std::map<std::string, std::string> planner;
  ObstacleOptions obstacles;
  std::filesystem::path output;
  CaseLimits limits;
  ReportSettings report;
  BronchoscopeSettings bronchoscope;
};

CaseFile loadCaseFile(const std::filesystem::path& file);

// What a message calls the case: its file, else its display_name.
std::string caseName(const CaseFile& c);
// `display_name` prefixes messages; `base_dir` resolves relative paths.
CaseFile parseCaseFile(const std::string& yaml_text, const std::filesystem::path& base_dir,
                       const std::string& display_name = "case.yaml");

// ${VAR} and ${VAR:-default} in `text`. BULLSEYE_MEDRAD_DIR defaults to the Med-RAD
// folder beside the source tree (<source>/../shared/data/medrad-lungs). An unset
// variable without a default throws InputError naming `where`.
std::string expandEnvironment(const std::string& text, const std::string& where);

// Levenshtein distance, and the nearest of `candidates` within a small distance
// ("" if none): for "did you mean" hints.
int editDistance(const std::string& a, const std::string& b);
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace bullseye::pipeline
