#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "env/airway_tree.hpp"
#include "env/environment.hpp"
#include "env/voxel_grid.hpp"
#include "env/wall_routes.hpp"
#include "ingest/airway_surface.hpp"
#include "ingest/case_file.hpp"
#include "ingest/lobe_maps.hpp"
#include "ingest/stage_stats.hpp"
#include "ingest/targets.hpp"

namespace bullseye::pipeline {

// Case file -> planning Environment. Stages (each timed, with peak memory):
//   read     every image of the case, checked against the reference grid (the CT's,
//            else the airway map's) or resampled onto it (resample: nearest);
//   crop     the lung's bounding box plus crop_margin_mm: nothing outside the lung
//            is free, so clearance is exact inside the box;
//   obstacles  vessels OR outside the lung [OR fissures] OR extra obstacles; the
//            airway lumen is not an obstacle (the lung mask contains the airways);
//   clearance  distance field (default) or k-d tree over the obstacle voxels;
//   surface  the airway wall inside the lung (VTK), or the case's mesh file, with
//            normals out of the lumen, wrapped in an InsertionSurface;
//   targets  resolved and checked (inside the image and the lung, clear of obstacles).
// Every problem with the input throws bullseye::InputError naming the file or key.

enum class ClearanceKind { DistanceField, KdTree };

struct EnvironmentBuildOptions {
  ClearanceKind clearance = ClearanceKind::DistanceField;
  double crop_margin_mm = 5.0;
  double grid_tolerance_mm = 1e-3;  // spacing/origin (mm) and direction cosines
  LabelSurfaceOptions surface;
  // Longest edge of the insertion surface the funnel search and R see (whatever
  // meshed it): longer edges are bisected. 0 = twice the airway map's finest spacing.
  double surface_max_edge_mm = 0.0;
  double normal_probe_mm = 0.5;       // raised to 0.6 x the coarsest spacing on coarse grids
  double min_outward_fraction = 0.8;  // below this after orientation: refuse the mesh
  int threads = 0;                    // 0 = hardware concurrency
  // The environment cache (environment_cache.hpp, docs/environment-cache.md): the
  // anatomy of a case built once is read back while no input byte and no option
  // that shapes it changes. Empty = off. Only for the distance-field clearance.
  std::filesystem::path cache_dir;
  std::uint64_t cache_max_bytes = 4ULL << 30;  // least recently used entries go first
  // Called on the builder's thread once the label maps are read (or the cache entry
  // is), past the ingest's reading peak: `plan` starts the views' background work
  // then (report/view_anatomy.hpp). Shapes nothing.
  std::function<void()> on_labels_read;
};

// What the cache did for one build.
struct EnvironmentCacheUse {
  enum class Outcome { Off, Hit, Miss, Rebuilt };  // Rebuilt: a damaged entry was replaced
  Outcome outcome = Outcome::Off;
  std::filesystem::path entry;
  std::string note;  // why an entry was rebuilt, or why a new one could not be stored
};
std::string toString(EnvironmentCacheUse::Outcome outcome);

struct ImageSummary {
  std::string
      role;  // "ct", "airways", "vessels", "lung", "fissures", "extra_obstacles[0]", "targets[1]"
  std::string source;
  GridGeometry grid;        // as read (before resampling)
  std::size_t nonzero = 0;  // label maps: voxels with a non-zero label
  bool resampled = false;
  double read_seconds = 0.0;  // reading alone (label maps are read in parallel)
};

struct SurfaceSummary {
  std::string source;  // "airways (VTK flying edges)" or the mesh file
  std::size_t raw_triangles = 0;
  std::size_t triangles = 0;
  std::size_t vertices = 0;
  double area_mm2 = 0.0;
  double mean_edge_mm = 0.0;
  std::size_t open_edges = 0;
  std::size_t non_manifold_edges = 0;
  double outward_fraction = 0.0;
  bool flipped = false;
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // area-weighted
  // With a bronchoscope (case key bronchoscope.outer_diameter_mm; 0 without): the
  // wall area before the walls it cannot reach were dropped.
  double scope_outer_diameter_mm = 0.0;
  double area_before_scope_mm2 = 0.0;
};

struct BuiltEnvironment {
  Environment environment;  // clearance, surface, needle, safety margin
  std::vector<Target> targets;
  GridGeometry reference_grid;  // every label map is on this grid
  GridGeometry domain_grid;     // the cropped grid of the clearance field
  std::vector<ImageSummary> images;
  std::size_t obstacle_voxels = 0;  // inside the domain
  double obstacle_volume_ml = 0.0;
  std::size_t lung_voxels = 0;
  SurfaceSummary surface;
  std::vector<StageRecord> stages;
  double total_seconds = 0.0;
  EnvironmentCacheUse cache;
  std::string anatomy_key;  // anatomyCacheKey, when the cache was used ("" otherwise)
  // On the domain grid: what each voxel is (env/structure_mask.hpp), for the risks
  // along a plan.
  std::shared_ptr<const LabelVolume> structures;
  // With segmentations.lobes: each lobe as read, and on the domain grid the lobe of
  // every lung voxel (env/lobes.hpp lobeTerritories: k for lobes[k - 1], 0 for none).
  // Without a lung map the lung was built from the lobes (lungFromLobes), and without
  // segmented fissures the fissures are where the lobes meet (lobeBoundaries).
  std::vector<LobeSummary> lobes;
  std::shared_ptr<const LabelVolume> lobe_territories;
  // The airway tree of the lumen in the domain (env/airway_tree.hpp; no nodes where the
  // domain holds no lumen), and each insertion-surface triangle's route on it
  // (env/wall_routes.hpp; null without a tree). Cached with the anatomy.
  std::shared_ptr<const AirwayTree> airway_tree;
  std::shared_ptr<const WallRoutes> wall_routes;
};

// The lobe a point lies in (the territory of the nearest lung voxel within 10 mm),
// or "" without lobes or none that near.
std::string lobeNameAt(const BuiltEnvironment& built, const Eigen::Vector3d& ras);

BuiltEnvironment buildEnvironment(const CaseFile& case_file,
                                  const EnvironmentBuildOptions& options = {});

// The insertion surface alone, exactly as buildEnvironment builds it (U's triangle
// ids index it): from the environment cache when it holds the case (no distance
// field, no targets), else from a whole build, which also fills the cache. A damaged
// entry is rebuilt; `cache_problem`, when given, then says what was wrong.
std::shared_ptr<const InsertionSurface> loadInsertionSurface(
    const CaseFile& case_file, const EnvironmentBuildOptions& options = {},
    std::string* cache_problem = nullptr);

// Summary of an arbitrary mesh (what SurfaceSummary reports), for tests and exports.
SurfaceSummary summarizeMesh(const TriangleMesh& mesh);

}  // namespace bullseye::pipeline
