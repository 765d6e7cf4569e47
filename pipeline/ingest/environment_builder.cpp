#include "ingest/environment_builder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "env/distance_field.hpp"
#include "env/lobes.hpp"
#include "env/morphology.hpp"
#include "env/volume_ops.hpp"
#include "env/voxel_cube_clearance.hpp"
#ifdef BULLSEYE_HAVE_NANOFLANN
#include "env/kdtree_clearance.hpp"
#include "geometry/mesh_refinement.hpp"
#endif
#include "env/airway_tree.hpp"
#include "env/scope_reach.hpp"
#include "env/structure_mask.hpp"
#include "env/wall_routes.hpp"
#include "errors.hpp"
#include "formats/mesh_io.hpp"
#include "ingest/environment_cache.hpp"
#include "ingest/image_io.hpp"
#include "ingest/lobe_maps.hpp"
#include "ingest/resample.hpp"
#include "ingest/surface_tools.hpp"
#include "parallel_for.hpp"

namespace bullseye::pipeline {

namespace {

std::size_t countNonZero(const LabelVolume& v) {
  std::size_t n = 0;
  for (std::uint8_t x : v.data)
    n += x != 0 ? 1 : 0;
  return n;
}

LabelVolume readLabelSource(const LabelSource& source, const ImageReadOptions& options) {
  return source.segment.empty() ? readLabelVolume(source.file, options)
                                : readSegment(source.file, source.segment, options);
}

// Reads the label maps of one case onto one reference grid.
class LabelReader {
 public:
  LabelReader(const CaseFile& c, const EnvironmentBuildOptions& o, BuiltEnvironment& out)
      : case_(c), options_(o), out_(out) {
    read_.max_voxels = c.limits.max_voxels;
  }

  void setReference(const GridGeometry& grid, const std::string& source) {
    reference_ = grid;
    reference_source_ = source;
    has_reference_ = true;
  }
  bool hasReference() const { return has_reference_; }
  const GridGeometry& reference() const { return reference_; }

  // Checks a label map against the reference grid (the first one becomes it), or
  // resamples it onto the reference when the case asks for that.
  LabelVolume conform(LabelVolume v, const LabelSource& source, const std::string& role,
                      bool require_nonzero, double seconds) {
    ImageSummary summary{role, source.describe(), v.grid, 0, false, seconds};
    if (!has_reference_) {
      setReference(v.grid, source.describe());
    } else if (!v.grid.matches(reference_, options_.grid_tolerance_mm)) {
      if (case_.resample != ResampleMode::Nearest) {
        throw InputError(source.describe() + ": " + role + " grid (" + v.grid.describe() +
                         ") does not match the reference grid of " + reference_source_ + " (" +
                         reference_.describe() + "); set 'resample: nearest' to resample");
      }
      v = resampleNearest(v, reference_);
      summary.resampled = true;
      if (require_nonzero && countNonZero(v) == 0) {
        throw InputError(source.describe() + ": " + role +
                         " has no non-zero voxel after resampling onto the reference grid");
      }
    }
    summary.nonzero = countNonZero(v);
    out_.images.push_back(summary);
    return v;
  }

  const ImageReadOptions& readOptions() const { return read_; }

 private:
  const CaseFile& case_;
  const EnvironmentBuildOptions& options_;
  BuiltEnvironment& out_;
  ImageReadOptions read_;
  GridGeometry reference_;
  std::string reference_source_;
  bool has_reference_ = false;
};

std::string formatPoint(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

}  // namespace

std::string lobeNameAt(const BuiltEnvironment& built, const Eigen::Vector3d& ras) {
  constexpr double kLobeSearchMm = 10.0;
  if (!built.lobe_territories)
    return "";
  const std::uint8_t lobe = nearestTerritory(*built.lobe_territories, ras, kLobeSearchMm);
  return lobe == 0 || lobe > built.lobes.size() ? "" : built.lobes[lobe - 1].name;
}

SurfaceSummary summarizeMesh(const TriangleMesh& mesh) {
  SurfaceSummary s;
  s.triangles = mesh.triangleCount();
  s.vertices = mesh.vertices.size();
  if (mesh.triangles.empty())
    return s;
  s.area_mm2 = mesh.totalArea();
  s.mean_edge_mm = meanEdgeLength(mesh);
  const MeshAdjacency adjacency(mesh);
  s.open_edges = adjacency.openEdgeCount();
  s.non_manifold_edges = adjacency.nonManifoldEdgeCount();
  s.bounds_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  s.bounds_max = -s.bounds_min;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    weighted += mesh.area(t) * mesh.centroid(t);
    for (int c = 0; c < 3; ++c) {
      s.bounds_min = s.bounds_min.cwiseMin(mesh.corner(t, c));
      s.bounds_max = s.bounds_max.cwiseMax(mesh.corner(t, c));
    }
  }
  if (s.area_mm2 > 0.0)
    s.centroid = weighted / s.area_mm2;
  return s;
}

namespace {

// One label map of the case, read on a worker thread, checked in case order.
struct LabelJob {
  const LabelSource* source;
  std::string role;  // "airways", "lung", "vessels", "fissures", "extra_obstacles[i]", a target key
  bool required;
  LabelVolume volume;
  double seconds = 0.0;
  std::exception_ptr error;
};

bool isTargetJob(const LabelJob& job) {
  return job.role.rfind("targets", 0) == 0;
}

bool isLobeJob(const LabelJob& job) {
  return job.role.rfind("lobes", 0) == 0;
}

// The airway map is always the first job; the lung map, when the case has one, the
// second.
constexpr std::size_t kAirwaysJob = 0;

LabelJob* findJob(std::vector<LabelJob>& jobs, const std::string& role) {
  const auto found =
      std::find_if(jobs.begin(), jobs.end(), [&](const LabelJob& j) { return j.role == role; });
  return found == jobs.end() ? nullptr : &*found;
}

// The role of the job reading the lobes' s-th distinct source.
std::string lobeRole(std::size_t source) {
  return "lobes[" + std::to_string(source) + "]";
}

void readCt(const CaseFile& c, LabelReader& reader, BuiltEnvironment& out) {
  ImageReadOptions ro = reader.readOptions();
  ro.dicom_series_uid = c.ct_series_uid;
  const ScalarVolume ct = readScalarVolume(*c.ct, ro);
  reader.setReference(ct.grid, c.ct->string());
  out.images.push_back({"ct", c.ct->string(), ct.grid, 0, false, 0.0});
}

std::vector<LabelJob> labelJobs(const CaseFile& c) {
  std::vector<LabelJob> jobs;
  jobs.push_back({&c.airways, "airways", true, {}, 0.0, nullptr});
  if (c.lung)
    jobs.push_back({&*c.lung, "lung", true, {}, 0.0, nullptr});
  jobs.push_back({&c.vessels, "vessels", true, {}, 0.0, nullptr});
  if (c.fissures)
    jobs.push_back({&*c.fissures, "fissures", false, {}, 0.0, nullptr});
  for (std::size_t i = 0; i < c.extra_obstacles.size(); ++i) {
    jobs.push_back({&c.extra_obstacles[i],
                    "extra_obstacles[" + std::to_string(i) + "]",
                    false,
                    {},
                    0.0,
                    nullptr});
  }
  const LobeReads lobes = lobeReads(c.lobes.lobes);
  for (std::size_t s = 0; s < lobes.sources.size(); ++s)
    jobs.push_back({lobes.sources[s], lobeRole(s), true, {}, 0.0, nullptr});
  for (const TargetSpec& spec : c.targets) {
    if (spec.kind == TargetSpec::Kind::FromLabel)
      jobs.push_back({&spec.label, spec.key, true, {}, 0.0, nullptr});
  }
  return jobs;
}

// Every label map is read in parallel (decompression dominates), then checked
// against the reference grid in case order.
std::vector<LabelJob> readLabelMaps(std::vector<LabelJob> jobs,
                                    const EnvironmentBuildOptions& options, LabelReader& reader) {
  // Each job keeps its own error so that the one reported is the first in case order,
  // whatever thread finished first.
  parallelFor(jobs.size(), options.threads, [&](std::size_t j) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      ImageReadOptions ro = reader.readOptions();
      ro.require_nonzero = jobs[j].required;
      jobs[j].volume = readLabelSource(*jobs[j].source, ro);
    } catch (...) {
      jobs[j].error = std::current_exception();
    }
    jobs[j].seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  for (const LabelJob& job : jobs) {
    if (job.error)
      std::rethrow_exception(job.error);
  }
  for (LabelJob& job : jobs) {
    job.volume =
        reader.conform(std::move(job.volume), *job.source, job.role, job.required, job.seconds);
    // A target map is held until the targets are resolved, which need only its
    // voxels: its bounding box is a few thousand voxels where the map is a CT's
    // (about 100 MB on Med-RAD, under the ingest's peak otherwise).
    if (isTargetJob(job)) {
      if (const auto bounds = nonZeroBounds(job.volume))
        job.volume = cropVolume(job.volume, bounds->first, bounds->second);
    }
  }
  return jobs;
}

// The planning domain: the lung's bounding box plus a margin, on which every volume
// is cropped.
struct Domain {
  Eigen::Vector3i lo;
  Eigen::Vector3i hi;
  LabelVolume lung;
  LabelVolume lobes;  // env/lobes.hpp territories: the lobe of every lung voxel (empty without)
  std::vector<LobeSummary> lobe_summaries;
  LabelVolume airways;
  LabelVolume structures;  // env/structure_mask.hpp: what each voxel is
  LabelVolume obstacles;   // the structures' obstacle bits: vessels, outside the lung,
                           // extra obstacles [, fissures]
};

// A segmentation with nothing near the lung is of another patient, another frame, or
// the wrong file: refused, not planned around.
void requireNearLung(const LabelVolume& cropped, const LabelJob& job, double margin_mm) {
  if (countNonZero(cropped) != 0)
    return;
  std::ostringstream margin;
  margin << margin_mm;
  throw InputError(job.source->describe() + ": segmentations." + job.role +
                   " has no voxel within " + margin.str() +
                   " mm of the lung (segmentations.lung): another patient, another "
                   "frame, or the wrong file?");
}

// Lung voxels on the domain's outermost layer get kImageEdge: the domain is the lung's
// box plus a margin, so there the lung met the image's edge.
void markImageEdge(LabelVolume& structures) {
  const Eigen::Vector3i n = structures.grid.size;
  const auto mark = [&](int i, int j, int k) {
    std::uint8_t& v = structures.at(i, j, k);
    if ((v & structure::kOutsideLung) == 0)
      v |= structure::kImageEdge;
  };
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j) {
      const bool face = k == 0 || j == 0 || k + 1 == n.z() || j + 1 == n.y();
      for (int i = 0; i < n.x(); i += face ? 1 : std::max(1, n.x() - 1))
        mark(i, j, k);
    }
}

// The case's lobes in one map on the reference grid (empty without lobes); the lobe
// source maps are freed once painted.
LabelVolume paintLobes(const CaseFile& c, std::vector<LabelJob>& jobs,
                       std::vector<LobeSummary>& summaries) {
  if (c.lobes.lobes.empty())
    return {};
  const LobeReads reads = lobeReads(c.lobes.lobes);
  LabelVolume lobes(findJob(jobs, lobeRole(0))->volume.grid, 0);
  for (std::size_t k = 0; k < c.lobes.lobes.size(); ++k) {
    const LabelJob* source = findJob(jobs, lobeRole(reads.source_of[k]));
    summaries.push_back(paintLobe(lobes, source->volume, c.lobes.lobes[k], k));
  }
  for (LabelJob& job : jobs)
    if (isLobeJob(job))
      job.volume = LabelVolume();
  return lobes;
}

// Crops the lung and airways, and marks the obstacles; the obstacle label maps are
// freed once marked (target label maps are kept for the targets).
Domain cropAndMarkObstacles(const CaseFile& c, const EnvironmentBuildOptions& options,
                            std::vector<LabelJob>& jobs) {
  Domain d;
  LabelJob* lung_job = findJob(jobs, "lung");
  const LabelVolume lobes = paintLobes(c, jobs, d.lobe_summaries);
  // The domain is the lung's box plus the margin; a lung built from the lobes reaches at
  // most twice the closing radius past them (env/lobes.hpp), and its closing must not
  // meet the domain's edge.
  const LabelVolume& extent = lung_job ? lung_job->volume : lobes;
  const auto bounds = nonZeroBounds(extent);  // non-empty: checked on read
  for (int a = 0; a < 3; ++a) {
    const double spacing = extent.grid.spacing[a];
    const double margin_mm = lung_job ? options.crop_margin_mm
                                      : std::max(options.crop_margin_mm,
                                                 2.0 * c.lobes.closing_radius_mm + 2.0 * spacing);
    const int margin = static_cast<int>(std::ceil(margin_mm / spacing));
    d.lo[a] = bounds->first[a] - margin;
    d.hi[a] = bounds->second[a] + margin;
  }
  d.airways = cropVolume(jobs[kAirwaysJob].volume, d.lo, d.hi);
  jobs[kAirwaysJob].volume = LabelVolume();
  if (lung_job) {
    d.lung = cropVolume(lung_job->volume, d.lo, d.hi);
    lung_job->volume = LabelVolume();
  }
  LabelVolume lobes_cropped;
  if (!lobes.data.empty())
    lobes_cropped = cropVolume(lobes, d.lo, d.hi);
  // Every segmented vessel, thin ones too, is inside the lung it runs through.
  const LabelVolume vessels = cropVolume(findJob(jobs, "vessels")->volume, d.lo, d.hi);
  if (!lung_job) {
    LungFromLobesOptions from_lobes;
    from_lobes.closing_radius_mm = c.lobes.closing_radius_mm;
    from_lobes.threads = options.threads;
    d.lung = lungFromLobes(lobes_cropped, d.airways, vessels, from_lobes);
  }
  requireNearLung(d.airways, jobs[kAirwaysJob], options.crop_margin_mm);
  d.structures = LabelVolume(d.lung.grid, 0);
  for (std::size_t i = 0; i < d.lung.data.size(); ++i) {
    d.structures.data[i] =
        static_cast<std::uint8_t>((d.lung.data[i] == 0 ? structure::kOutsideLung : 0) |
                                  (d.airways.data[i] != 0 ? structure::kAirway : 0));
  }
  if (!lobes_cropped.data.empty()) {
    d.lobes = lobeTerritories(lobes_cropped, d.lung);
    if (!c.fissures) {
      // Without segmented fissures, the fissures are where the lobes meet; not in the
      // airway lumen or a vessel, which lie in no lobe.
      LabelVolume excluded(d.lung.grid, 0);
      for (std::size_t i = 0; i < excluded.data.size(); ++i)
        excluded.data[i] = d.airways.data[i] != 0 || vessels.data[i] != 0 ? 1 : 0;
      const LabelVolume fissures = lobeBoundaries(d.lobes, excluded);
      for (std::size_t i = 0; i < fissures.data.size(); ++i)
        if (fissures.data[i] != 0)
          d.structures.data[i] |= structure::kFissure;
    }
  }
  for (std::size_t j = kAirwaysJob + 1; j < jobs.size(); ++j) {
    if (isTargetJob(jobs[j]) || isLobeJob(jobs[j]) || jobs[j].role == "lung")
      continue;
    LabelVolume cropped = cropVolume(jobs[j].volume, d.lo, d.hi);
    if (countNonZero(jobs[j].volume) != 0)  // an empty optional map is not misplaced
      requireNearLung(cropped, jobs[j], options.crop_margin_mm);
    if (jobs[j].role == "vessels" && c.obstacles.min_vessel_diameter_mm > 0.0)
      cropped = openWithBall(cropped, 0.5 * c.obstacles.min_vessel_diameter_mm, options.threads);
    const std::uint8_t bit = jobs[j].role == "vessels"    ? structure::kVessel
                             : jobs[j].role == "fissures" ? structure::kFissure
                                                          : structure::kExtraObstacle;
    for (std::size_t i = 0; i < cropped.data.size(); ++i) {
      if (cropped.data[i] != 0)
        d.structures.data[i] |= bit;
    }
    jobs[j].volume = LabelVolume();  // free it
  }
  markImageEdge(d.structures);
  d.obstacles = structureMask(d.structures, obstacleBits(c.obstacles.fissures_are_obstacles));
  return d;
}

std::shared_ptr<const ClearanceField> centreClearance(const LabelVolume& obstacles,
                                                      const EnvironmentBuildOptions& options) {
  if (options.clearance == ClearanceKind::KdTree) {
#ifdef BULLSEYE_HAVE_NANOFLANN
    return std::make_shared<KdTreeClearance>(obstacles);
#else
    throw InputError("the k-d tree clearance needs nanoflann, which this build lacks");
#endif
  }
  return makeDistanceFieldClearance(obstacles, options.threads);
}

// The clearance to the obstacle voxels as the case models them: their cells (the
// default), or their centres.
std::shared_ptr<const ClearanceField> buildClearance(const LabelVolume& obstacles,
                                                     const EnvironmentBuildOptions& options,
                                                     VoxelModel model) {
  std::shared_ptr<const ClearanceField> centres = centreClearance(obstacles, options);
  if (model == VoxelModel::Centre)
    return centres;
  return std::make_shared<VoxelCubeClearance>(std::move(centres), obstacles.grid.spacing);
}

// The wall a bronchoscope of the case's size brings the needle to, along the airway
// tree (env/scope_reach.hpp), and the kept triangles' routes; none of it is an input
// error naming the key.
TriangleMesh keepWallTheScopeReaches(TriangleMesh wall, const CaseFile& c, const AirwayTree& tree,
                                     WallRoutes& routes) {
  const ScopeSize scope{c.bronchoscope.outer_diameter_mm, c.bronchoscope.min_bend_radius_mm};
  std::ostringstream size;
  const bool by_diameter = scope.outer_diameter_mm > 0.0;
  size << (by_diameter ? scope.outer_diameter_mm : scope.min_bend_radius_mm);
  const std::string key = caseName(c) + ": bronchoscope." +
                          (by_diameter ? "outer_diameter_mm" : "min_bend_radius_mm") + ": a " +
                          size.str() + " mm scope ";
  if (tree.nodes.empty())
    throw InputError(key + "needs the airway lumen (segmentations.airways) inside the lung");
  const ScopeReach reach = scopeReach(tree, routes, scope);
  if (!reach.fits_trachea)
    throw InputError(key + "does not fit the airway lumen at its superior end (the trachea)");
  if (reach.reached_triangles == 0)
    throw InputError(key + "reaches none of the airway wall inside the lung along the airways");
  routes = routes.kept(reach.reached);
  return keepTriangles(wall, reach.reached);
}

// The airway tree of the lumen in the domain (the trachea enters at the domain's top);
// empty where the domain holds no lumen (a case whose insertion surface is a mesh).
AirwayTree airwayTreeOfDomain(const Domain& d) {
  if (countNonZero(d.airways) == 0)
    return {};
  return extractAirwayTree(d.airways);
}

// The airway wall inside the lung (read, or extracted from the airway labels), normals
// out of the lumen, triangles capped in size; fills out.surface.
TriangleMesh buildInsertionSurface(const CaseFile& c, const EnvironmentBuildOptions& options,
                                   const Domain& d, const AirwayTree& tree, WallRoutes& routes,
                                   BuiltEnvironment& out) {
  TriangleMesh m;
  if (c.insertion_surface) {
    m = readTriangleMesh(*c.insertion_surface);
    out.surface.source = c.insertion_surface->string();
    out.surface.raw_triangles = m.triangleCount();
  } else {
    LabelSurfaceStats stats;
    m = extractLabelSurface(d.airways, options.surface, &stats);
    out.surface.source = c.airways.describe() + " (VTK discrete flying edges)";
    out.surface.raw_triangles = stats.raw_triangles;
    m = keepTrianglesInside(m, d.lung);
  }
  const std::string named =
      c.insertion_surface ? c.insertion_surface->string() : c.airways.describe();
  if (m.triangles.empty())
    throw InputError(named + ": no airway wall inside the lung (check segmentations.lung)");
  // The probe must leave the boundary voxel: at least 0.6 of the coarsest spacing.
  const double probe = std::max(options.normal_probe_mm, 0.6 * d.airways.grid.spacing.maxCoeff());
  const OrientationResult orientation = orientOutOfLumen(m, d.airways, probe);
  if (orientation.outward_fraction < options.min_outward_fraction) {
    std::ostringstream s;
    s << named << ": only " << std::fixed << std::setprecision(1)
      << 100.0 * orientation.outward_fraction
      << "% of the surface normals point out of the airway lumen; is the surface the airway "
         "wall?";
    throw InputError(s.str());
  }
  // R must not depend on the mesher: cap the triangle size, tied to the voxel size.
  const double max_edge = options.surface_max_edge_mm > 0.0
                              ? options.surface_max_edge_mm
                              : 2.0 * d.airways.grid.spacing.minCoeff();
  m = subdivideLongEdges(std::move(m), max_edge);
  const double area_before_scope = summarizeMesh(m).area_mm2;
  if (!tree.nodes.empty())
    routes = wallRoutes(tree, m, {}, options.threads);
  const ScopeSize scope{c.bronchoscope.outer_diameter_mm, c.bronchoscope.min_bend_radius_mm};
  if (scope.limited())
    m = keepWallTheScopeReaches(std::move(m), c, tree, routes);
  const std::size_t raw = out.surface.raw_triangles;
  const std::string source = out.surface.source;
  out.surface = summarizeMesh(m);
  out.surface.raw_triangles = raw;
  out.surface.source = source;
  out.surface.outward_fraction = orientation.outward_fraction;
  out.surface.flipped = orientation.flipped;
  out.surface.scope_outer_diameter_mm = c.bronchoscope.outer_diameter_mm;
  out.surface.area_before_scope_mm2 = area_before_scope;
  return m;
}

// The targets one case entry names: a point, the components of a label map, or
// random free points in the lung.
std::vector<Target> targetsOf(const TargetSpec& spec, const CaseFile& c,
                              const std::vector<LabelJob>& jobs, const Domain& d,
                              const ClearanceField& clearance, double min_clearance) {
  std::vector<Target> resolved;
  if (spec.kind == TargetSpec::Kind::Point) {
    resolved.push_back({spec.name, spec.ras, 0.0, "ras", 0, {}});
  } else if (spec.kind == TargetSpec::Kind::FromLabel) {
    const auto job = std::find_if(jobs.begin(), jobs.end(),
                                  [&](const LabelJob& j) { return j.role == spec.key; });
    const auto components = connectedComponents26(job->volume);
    for (std::size_t i = 0; i < components.size(); ++i) {
      resolved.push_back({spec.name_prefix + "-" + std::to_string(i + 1),
                          components[i].centroid_ras,
                          0.0,
                          "label " + spec.label.describe(),
                          components[i].voxels,
                          {}});
    }
  } else {
    const auto points = sampleFreePoints(d.lung, &d.airways, clearance, spec.count, spec.seed,
                                         min_clearance, caseName(c) + ": " + spec.key);
    for (std::size_t i = 0; i < points.size(); ++i) {
      resolved.push_back({spec.name_prefix + "-" + std::to_string(i + 1),
                          points[i],
                          0.0,
                          "random seed " + std::to_string(spec.seed),
                          0,
                          {}});
    }
  }
  return resolved;
}

void requireUniqueTargetNames(const CaseFile& c, const std::vector<Target>& targets) {
  for (std::size_t i = 0; i < targets.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (targets[i].name == targets[j].name) {
        throw InputError(caseName(c) + ": two targets are named '" + targets[i].name + "' (at " +
                         formatPoint(targets[j].ras) + " and " + formatPoint(targets[i].ras) + ")");
      }
    }
  }
}

// Every target of the case, each checked (inside the image and the lung, outside the
// obstacles); one closer to an obstacle than its entry allows is kept, with the reason
// it will not be planned.
std::vector<Target> resolveTargets(const CaseFile& c, const std::vector<LabelJob>& jobs,
                                   const Domain& d, const BuiltEnvironment& out) {
  const double needed = out.environment.collisionDistance();
  const ClearanceField& clearance = *out.environment.clearance;
  std::vector<Target> targets;
  for (const TargetSpec& spec : c.targets) {
    const double min_clearance =
        spec.kind == TargetSpec::Kind::Random ? std::max(needed, spec.min_clearance_mm) : needed;
    for (Target& t : targetsOf(spec, c, jobs, d, clearance, min_clearance)) {
      try {
        checkTarget(t, out.reference_grid, d.lung, &d.airways, &d.obstacles, clearance,
                    min_clearance);
      } catch (const InputError& e) {
        throw InputError(caseName(c) + ": " + spec.key + ": " + e.what());
      }
      targets.push_back(t);
    }
  }
  requireUniqueTargetNames(c, targets);
  return targets;
}

}  // namespace

namespace {

// The anatomy of a finished build, as the cache keeps it.
// The domain's lung and structure masks are moved into the entry, not copied (160 MB
// on a Med-RAD lung, the ingest's peak): give them back with returnMasks.
CachedAnatomy anatomyOf(const BuiltEnvironment& out, Domain& domain) {
  CachedAnatomy a;
  a.reference_grid = out.reference_grid;
  for (const ImageSummary& image : out.images) {
    if (image.role.rfind("targets", 0) != 0)
      a.images.push_back(image);
  }
  a.lung = std::move(domain.lung);
  a.structures = std::move(domain.structures);
  a.lobes = domain.lobe_summaries;
  a.lobe_territories = std::move(domain.lobes);
  a.surface = out.environment.surface->mesh();
  a.surface_summary = out.surface;
  if (out.airway_tree)
    a.airway_tree = *out.airway_tree;
  a.lung_voxels = out.lung_voxels;
  a.obstacle_voxels = out.obstacle_voxels;
  a.obstacle_volume_ml = out.obstacle_volume_ml;
  return a;
}

void returnMasks(CachedAnatomy& anatomy, Domain& domain) {
  domain.lung = std::move(anatomy.lung);
  domain.structures = std::move(anatomy.structures);
  domain.lobes = std::move(anatomy.lobe_territories);
}

// The environment from a cache entry; what the anatomy does not hold (the target
// label maps, the needle, the safety margin) is read from the case as always, and
// the distance field is computed from the obstacles as in a build.
Domain useCachedAnatomy(CachedAnatomy anatomy, const CaseFile& c,
                        const EnvironmentBuildOptions& options, BuiltEnvironment& out) {
  out.reference_grid = anatomy.reference_grid;
  out.domain_grid = anatomy.lung.grid;
  out.images = std::move(anatomy.images);
  out.lung_voxels = anatomy.lung_voxels;
  out.obstacle_voxels = anatomy.obstacle_voxels;
  out.obstacle_volume_ml = anatomy.obstacle_volume_ml;
  out.surface = anatomy.surface_summary;
  Domain d;
  d.lung = std::move(anatomy.lung);
  d.lobes = std::move(anatomy.lobe_territories);
  d.lobe_summaries = std::move(anatomy.lobes);
  d.obstacles = structureMask(anatomy.structures, obstacleBits(c.obstacles.fissures_are_obstacles));
  // The lumen, as the build cropped it: random targets are drawn outside it and every
  // target is checked against it, so a hit must give the targets a build gives.
  d.airways = structureMask(anatomy.structures, structure::kAirway);
  d.structures = std::move(anatomy.structures);
  out.environment.clearance = timeStage(out.stages, "clearance", [&] {
    return buildClearance(d.obstacles, options, c.obstacles.voxel_model);
  });
  out.environment.surface = timeStage(out.stages, "surface index", [&] {
    return std::make_shared<const InsertionSurface>(std::move(anatomy.surface));
  });
  out.airway_tree = std::make_shared<const AirwayTree>(std::move(anatomy.airway_tree));
  if (!out.airway_tree->nodes.empty())
    out.wall_routes = timeStage(out.stages, "wall routes", [&] {
      return std::make_shared<const WallRoutes>(
          wallRoutes(*out.airway_tree, out.environment.surface->mesh(), {}, options.threads));
    });
  out.environment.needle = c.needle;
  out.environment.safety_margin_mm = c.obstacles.safety_margin_mm;
  return d;
}

// The label maps only the targets need (from_label), read onto the cached reference.
std::vector<LabelJob> readTargetLabelMaps(const CaseFile& c, const EnvironmentBuildOptions& options,
                                          LabelReader& reader) {
  std::vector<LabelJob> jobs;
  for (const TargetSpec& spec : c.targets) {
    if (spec.kind == TargetSpec::Kind::FromLabel)
      jobs.push_back({&spec.label, spec.key, true, {}, 0.0, nullptr});
  }
  return readLabelMaps(jobs, options, reader);
}

// Each target map the jobs hold, with its summary, into the cache; a map that cannot be
// stored is a note, as for the anatomy entry.
void storeTargetMaps(const EnvironmentCache& cache, const std::string& anatomy_key,
                     const std::vector<LabelJob>& jobs, BuiltEnvironment& out) {
  for (const LabelJob& job : jobs) {
    if (!isTargetJob(job))
      continue;
    const auto image = std::find_if(out.images.begin(), out.images.end(),
                                    [&](const ImageSummary& i) { return i.role == job.role; });
    if (image == out.images.end())
      continue;
    try {
      cache.storeTargetMap(targetMapCacheKey(anatomy_key, job.role, *job.source),
                           {*image, job.volume});
    } catch (const OutputError& e) {
      out.cache.note += std::string(out.cache.note.empty() ? "" : "; ") + "not stored: " + e.what();
    }
  }
}

// On an anatomy hit: the target maps from their entries when the cache holds every one
// (their summaries in case order, as reading them gives), else read and stored. A
// damaged entry is a note and is read again.
std::vector<LabelJob> targetMapsThroughCache(const CaseFile& c,
                                             const EnvironmentBuildOptions& options,
                                             LabelReader& reader, const EnvironmentCache& cache,
                                             const std::string& anatomy_key,
                                             BuiltEnvironment& out) {
  const auto label_targets = static_cast<std::size_t>(std::count_if(
      c.targets.begin(), c.targets.end(),
      [](const TargetSpec& spec) { return spec.kind == TargetSpec::Kind::FromLabel; }));
  std::vector<LabelJob> jobs;
  std::vector<ImageSummary> images;
  for (const TargetSpec& spec : c.targets) {
    if (spec.kind != TargetSpec::Kind::FromLabel)
      continue;
    std::string problem;
    std::optional<CachedTargetMap> cached =
        cache.loadTargetMap(targetMapCacheKey(anatomy_key, spec.key, spec.label), &problem);
    if (!problem.empty())
      out.cache.note += std::string(out.cache.note.empty() ? "" : "; ") + problem;
    if (!cached)
      break;
    images.push_back(std::move(cached->image));
    jobs.push_back({&spec.label, spec.key, true, std::move(cached->voxels), 0.0, nullptr});
  }
  if (jobs.size() == label_targets) {
    out.images.insert(out.images.end(), images.begin(), images.end());
    return jobs;
  }
  jobs = readTargetLabelMaps(c, options, reader);
  storeTargetMaps(cache, anatomy_key, jobs, out);
  return jobs;
}

}  // namespace

std::string toString(EnvironmentCacheUse::Outcome outcome) {
  switch (outcome) {
    case EnvironmentCacheUse::Outcome::Off:
      return "off";
    case EnvironmentCacheUse::Outcome::Hit:
      return "hit";
    case EnvironmentCacheUse::Outcome::Miss:
      return "miss";
    case EnvironmentCacheUse::Outcome::Rebuilt:
      return "rebuilt";
  }
  return "off";
}

std::shared_ptr<const InsertionSurface> loadInsertionSurface(const CaseFile& c,
                                                             const EnvironmentBuildOptions& options,
                                                             std::string* cache_problem) {
  if (!options.cache_dir.empty() && options.clearance == ClearanceKind::DistanceField) {
    const EnvironmentCache cache(options.cache_dir, options.cache_max_bytes);
    std::optional<CachedAnatomy> anatomy = cache.load(anatomyCacheKey(c, options), cache_problem);
    if (anatomy)
      return std::make_shared<const InsertionSurface>(std::move(anatomy->surface));
  }
  return buildEnvironment(c, options).environment.surface;
}

BuiltEnvironment buildEnvironment(const CaseFile& c, const EnvironmentBuildOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  try {
    validateNeedleParameters(c.needle);
  } catch (const std::invalid_argument& e) {
    throw InputError(caseName(c) + ": needle: " + e.what());
  }
  BuiltEnvironment out;
  LabelReader reader(c, options, out);
  auto& stages = out.stages;
  const auto finish = [&](std::vector<LabelJob>& jobs, Domain& domain) {
    out.targets =
        timeStage(stages, "targets", [&] { return resolveTargets(c, jobs, domain, out); });
    out.structures = std::make_shared<const LabelVolume>(std::move(domain.structures));
    out.lobes = std::move(domain.lobe_summaries);
    if (!domain.lobes.data.empty())
      out.lobe_territories = std::make_shared<const LabelVolume>(std::move(domain.lobes));
    out.total_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  std::optional<EnvironmentCache> cache;
  std::string key;
  if (!options.cache_dir.empty() && options.clearance == ClearanceKind::DistanceField) {
    cache.emplace(options.cache_dir, options.cache_max_bytes);
    key = timeStage(stages, "cache key", [&] { return anatomyCacheKey(c, options); });
    out.anatomy_key = key;
    out.cache.entry = cache->entryPath(key);
    std::optional<CachedAnatomy> anatomy =
        timeStage(stages, "cache read", [&] { return cache->load(key, &out.cache.note); });
    if (anatomy) {
      out.cache.outcome = EnvironmentCacheUse::Outcome::Hit;
      reader.setReference(anatomy->reference_grid, c.ct ? c.ct->string() : c.airways.describe());
      Domain domain = useCachedAnatomy(std::move(*anatomy), c, options, out);
      std::vector<LabelJob> jobs = timeStage(stages, "read labels", [&] {
        return targetMapsThroughCache(c, options, reader, *cache, key, out);
      });
      if (options.on_labels_read)
        options.on_labels_read();
      finish(jobs, domain);
      return out;
    }
    out.cache.outcome = out.cache.note.empty() ? EnvironmentCacheUse::Outcome::Miss
                                               : EnvironmentCacheUse::Outcome::Rebuilt;
  }

  // The CT first: it is the reference grid.
  if (c.ct)
    timeStage(stages, "read ct", [&] { readCt(c, reader, out); });
  std::vector<LabelJob> jobs = timeStage(
      stages, "read labels", [&] { return readLabelMaps(labelJobs(c), options, reader); });
  if (options.on_labels_read)
    options.on_labels_read();
  out.reference_grid = reader.reference();

  Domain domain =
      timeStage(stages, "crop + obstacles", [&] { return cropAndMarkObstacles(c, options, jobs); });
  out.domain_grid = domain.lung.grid;
  out.lung_voxels = countNonZero(domain.lung);
  out.obstacle_voxels = countNonZero(domain.obstacles);
  const double voxel_ml = out.domain_grid.spacing.prod() / 1000.0;
  out.obstacle_volume_ml = static_cast<double>(out.obstacle_voxels) * voxel_ml;

  out.environment.clearance = timeStage(stages, "clearance", [&] {
    return buildClearance(domain.obstacles, options, c.obstacles.voxel_model);
  });
  auto tree = std::make_shared<AirwayTree>(
      timeStage(stages, "airway tree", [&] { return airwayTreeOfDomain(domain); }));
  WallRoutes routes;
  TriangleMesh mesh = timeStage(stages, "surface", [&] {
    return buildInsertionSurface(c, options, domain, *tree, routes, out);
  });
  out.airway_tree = std::move(tree);
  if (!out.airway_tree->nodes.empty())
    out.wall_routes = std::make_shared<const WallRoutes>(std::move(routes));
  out.environment.surface = timeStage(stages, "surface index", [&] {
    return std::make_shared<const InsertionSurface>(std::move(mesh));
  });
  out.environment.needle = c.needle;
  out.environment.safety_margin_mm = c.obstacles.safety_margin_mm;

  if (cache) {
    // The cache only saves time: a full disk there costs the next run, not this one.
    timeStage(stages, "cache write", [&] {
      // The target maps first: the anatomy, written last, is the newest entry, which
      // eviction keeps whatever the size limit.
      storeTargetMaps(*cache, key, jobs, out);
      CachedAnatomy anatomy = anatomyOf(out, domain);
      try {
        cache->store(key, anatomy);
      } catch (const OutputError& e) {
        out.cache.note +=
            std::string(out.cache.note.empty() ? "" : "; ") + "not stored: " + e.what();
      }
      returnMasks(anatomy, domain);
    });
  }
  finish(jobs, domain);
  return out;
}

}  // namespace bullseye::pipeline
