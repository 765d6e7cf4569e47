#include "report/view_anatomy.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "errors.hpp"
#include "ingest/airway_surface.hpp"
#include "ingest/image_io.hpp"
#include "ingest/lobe_maps.hpp"
#include "ingest/resample.hpp"
#include "parallel_for.hpp"

namespace bullseye::pipeline {

namespace {

LabelVolume readLabel(const LabelSource& source, const ImageReadOptions& options) {
  return source.segment.empty() ? readLabelVolume(source.file, options)
                                : readSegment(source.file, source.segment, options);
}

// Decimation is most of a view mesh's time and runs on one core per slab
// (LabelSurfaceOptions::slabs): the vessel tree, about three times the lung's work,
// in four. Fixed numbers, so the meshes do not depend on the thread count.
constexpr int kVesselSlabs = 4;
constexpr int kLungSlabs = 2;

// The vessel or airway map folded into the slice labels as `bit`, and freed. A map on
// another grid (a case with `resample: nearest`) is resampled onto the lung's first,
// as the slice view would sample it by its nearest voxel anyway.
void foldIntoSliceLabels(LabelVolume& map, std::uint8_t bit, LabelVolume& slice_labels,
                         double grid_tolerance_mm) {
  if (!map.grid.matches(slice_labels.grid, grid_tolerance_mm))
    map = resampleNearest(map, slice_labels.grid);
  for (std::size_t i = 0; i < slice_labels.data.size(); ++i)
    if (map.data[i] != 0)
      slice_labels.data[i] |= bit;
  map = LabelVolume();
}

// The view anatomy from the case: its lung, vessel and airway maps read into the
// slice labels, and the lung and vessels meshed. `everything` also builds what the
// options do not ask for (to fill the cache). In the background (`stop` set) the
// maps are read one at a time and the airways, which only the slices need, after
// the meshes: that keeps its memory low while the ingest's is high.
CachedViewAnatomy buildViewAnatomy(const CaseFile& case_file, const RenderInputOptions& options,
                                   bool everything, const std::atomic<bool>* stop) {
  namespace bit = render::slice_label;
  const auto poll = [stop] {
    if (stop && stop->load())
      throw ViewAnatomyStopped();
  };
  ImageReadOptions read;
  read.max_voxels = case_file.limits.max_voxels;
  CachedViewAnatomy views;
  const bool volumes = everything || options.load_volumes;
  const bool meshes = everything || options.build_meshes;
  // The lung map becomes the slice labels, its voxels turned into the lung's bit in
  // place; the vessel and airway maps are folded into it as they are read, and both
  // meshes are made from it: one map held, not three.
  LabelVolume& lung = views.slice_labels;
  LabelVolume vessels;
  LabelVolume airways;
  // Without a lung map the lobes drawn together are the lung (null source).
  const std::vector<std::pair<const LabelSource*, LabelVolume*>> maps = {
      {case_file.lung ? &*case_file.lung : nullptr, &lung},
      {&case_file.vessels, &vessels},
      {&case_file.airways, &airways}};
  const bool background = stop != nullptr;
  const auto readMaps = [&](std::size_t first, std::size_t last) {
    poll();
    parallelFor(last - first, background ? 1 : options.environment.threads, [&](std::size_t i) {
      const LabelSource* source = maps[first + i].first;
      *maps[first + i].second = source ? readLabel(*source, read) : readLobeUnion(case_file, read);
    });
  };
  // The lung and vessel maps always (the meshes need them), the airways for slices.
  readMaps(0, volumes && !background ? 3 : 2);
  for (std::uint8_t& voxel : lung.data)
    voxel = voxel != 0 ? bit::kLung : 0;
  const double tolerance = options.environment.grid_tolerance_mm;
  foldIntoSliceLabels(vessels, bit::kVessel, lung, tolerance);
  if (!airways.data.empty())
    foldIntoSliceLabels(airways, bit::kAirway, lung, tolerance);
  if (meshes) {
    poll();
    // A translucent context surface at ~2 mm edges. Contour blocks of 1.4 edges
    // (4 x 4 x 4 voxels on Med-RAD) already give triangles that coarse, so there is
    // nothing to decimate: decimation was 3.5 of the lung's 4 CPU seconds on a
    // Med-RAD lung, and parts thinner than half a block (1.4 mm) are not context.
    // Blocks finer than the edge (single voxels on the small phantom) are still
    // decimated toward it.
    LabelSurfaceOptions lung_mesh;
    lung_mesh.max_reduction = 0.97;
    const double voxel_mm = std::cbrt(lung.grid.spacing.prod());
    lung_mesh.sample_step =
        std::clamp(static_cast<int>(std::floor(1.4 * options.lung_edge_mm / voxel_mm)), 1, 32);
    lung_mesh.target_edge_mm =
        lung_mesh.sample_step * voxel_mm < options.lung_edge_mm ? options.lung_edge_mm : 0.0;
    lung_mesh.slabs = kLungSlabs;
    lung_mesh.label_bits = bit::kLung;
    LabelSurfaceOptions vessel_mesh;
    vessel_mesh.target_edge_mm = options.vessel_edge_mm;
    vessel_mesh.slabs = kVesselSlabs;
    vessel_mesh.label_bits = bit::kVessel;
    std::vector<TriangleMesh> surfaces = extractLabelSurfaces(
        {{&lung, vessel_mesh}, {&lung, lung_mesh}}, options.environment.threads, poll);
    views.vessel_mesh = std::move(surfaces[0]);
    views.lung_mesh = std::move(surfaces[1]);
  }
  if (!volumes) {
    views.slice_labels = LabelVolume();
    return views;
  }
  if (background) {
    readMaps(2, 3);
    foldIntoSliceLabels(airways, bit::kAirway, lung, tolerance);
  }
  return views;
}

}  // namespace

CachedViewAnatomy loadViewAnatomy(const CaseFile& case_file, const RenderInputOptions& options,
                                  std::vector<std::string>& cache_problems,
                                  const std::atomic<bool>* stop) {
  const EnvironmentBuildOptions& environment = options.environment;
  if (environment.cache_dir.empty())
    return buildViewAnatomy(case_file, options, false, stop);
  const EnvironmentCache cache(environment.cache_dir, environment.cache_max_bytes);
  const std::string key = viewAnatomyCacheKey(anatomyCacheKey(case_file, environment),
                                              options.lung_edge_mm, options.vessel_edge_mm);
  std::string problem;
  std::optional<CachedViewAnatomy> cached = cache.loadViews(key, &problem);
  if (!problem.empty())
    cache_problems.push_back(problem);
  if (cached)
    return std::move(*cached);
  CachedViewAnatomy views = buildViewAnatomy(case_file, options, true, stop);
  // A cache that cannot be written only costs the next run.
  try {
    cache.storeViews(key, views);
  } catch (const OutputError&) {
    // Not stored: the next render reads and meshes again, this one is complete.
  }
  return views;
}

namespace {

// The calling thread, and the threads it starts, to the idle scheduling class; else
// to the lowest priority. Neither needs privileges; failing both, it runs as it is.
void yieldToEveryOtherThread() {
#ifdef __linux__
  sched_param idle{};
  idle.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle) == 0)
    return;
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
#endif
}

RenderInputOptions everything(RenderInputOptions options) {
  options.load_volumes = true;
  options.build_meshes = true;
  options.views = nullptr;
  options.environment.on_labels_read = nullptr;
  return options;
}

}  // namespace

ViewAnatomyPrefetch::ViewAnatomyPrefetch(CaseFile case_file, RenderInputOptions options)
    : case_file_(std::move(case_file)), options_(everything(std::move(options))) {
  thread_ = std::thread([this] {
    yieldToEveryOtherThread();
    {
      std::unique_lock<std::mutex> lock(start_mutex_);
      start_signal_.wait(lock, [this] { return started_ || stop_.load(); });
    }
    if (stop_)
      return;
    try {
      result_ = loadViewAnatomy(case_file_, options_, problems_, &stop_);
    } catch (...) {
      error_ = std::current_exception();
    }
  });
}

ViewAnatomyPrefetch::~ViewAnatomyPrefetch() {
  {
    const std::lock_guard<std::mutex> lock(start_mutex_);
    stop_ = true;
  }
  start_signal_.notify_all();
  if (thread_.joinable())
    thread_.join();
}

void ViewAnatomyPrefetch::start() {
  {
    const std::lock_guard<std::mutex> lock(start_mutex_);
    started_ = true;
  }
  start_signal_.notify_all();
}

CachedViewAnatomy ViewAnatomyPrefetch::take(std::vector<std::string>& cache_problems) {
  if (taken_)
    throw std::logic_error("ViewAnatomyPrefetch::take called twice");
  taken_ = true;
  start();
  thread_.join();
  cache_problems.insert(cache_problems.end(), problems_.begin(), problems_.end());
  if (error_)
    std::rethrow_exception(error_);
  return std::move(result_);
}

}  // namespace bullseye::pipeline
