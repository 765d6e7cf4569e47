#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "env/voxel_grid.hpp"
#include "geometry/triangle_mesh.hpp"
#include "ingest/case_file.hpp"
#include "ingest/environment_builder.hpp"

namespace bullseye::pipeline {

// The environment cache (docs/environment-cache.md). What it keeps is the part of a
// built environment that depends on the anatomy alone, not on the targets, the
// needle or the safety margin: a planning team changing those plans again without
// reading, checking, cropping and meshing the images again.
struct CachedAnatomy {
  GridGeometry reference_grid;
  std::vector<ImageSummary> images;  // the anatomy maps and the CT, not the target maps
  // On the domain grid (cropped). The distance field is not kept: it is the
  // obstacles' distance transform, recomputed bit for bit in about 2 s on a Med-RAD
  // lung, where reading it back (4 bytes a voxel, some 300 MB) would take longer.
  LabelVolume lung;
  LabelVolume structures;  // env/structure_mask.hpp; the obstacles are some of its bits
  std::vector<LobeSummary> lobes;
  LabelVolume lobe_territories;  // empty without lobes
  TriangleMesh surface;          // the insertion surface
  SurfaceSummary surface_summary;
  std::size_t lung_voxels = 0;
  std::size_t obstacle_voxels = 0;
  double obstacle_volume_ml = 0.0;
  AirwayTree airway_tree;  // no nodes where the domain holds no lumen
};

// What the planning views take from the anatomy besides the insertion surface (which
// CachedAnatomy holds): the overview's lung and vessel meshes and the slice view's
// labels (render::slice_label bits on the lung map's grid). `bullseye render` and
// the render step of `plan` read this instead of reading and meshing the label maps
// again.
struct CachedViewAnatomy {
  TriangleMesh lung_mesh;
  TriangleMesh vessel_mesh;
  LabelVolume slice_labels;
};

// A target label map (from_label) as the ingest keeps it: its summary, and its voxels
// cropped to their bounding box. A few KB, where reading the map is about 0.5 s on
// Med-RAD; keyed apart from the anatomy so that another target misses only this.
struct CachedTargetMap {
  ImageSummary image;
  LabelVolume voxels;
};

// SHA-256 over every byte of every anatomy input (the CT, every segmentation except
// the targets', the insertion surface mesh, detached data files, a DICOM folder's
// files), every case key and build option that shapes the anatomy, and bullseye's
// version and commit. Throws InputError for an input that cannot be read.
std::string anatomyCacheKey(const CaseFile& case_file, const EnvironmentBuildOptions& options);

// The key of a case's view anatomy: its anatomy key (every input byte, the version)
// and the settings of the view meshes.
std::string viewAnatomyCacheKey(const std::string& anatomy_key, double lung_edge_mm,
                                double vessel_edge_mm);

// The key of a target map: the anatomy key (the reference grid it is conformed to,
// the version), the target's role ("targets[0]") and every byte of its file.
std::string targetMapCacheKey(const std::string& anatomy_key, const std::string& role,
                              const LabelSource& label);

// $XDG_CACHE_HOME/bullseye/environments, else $HOME/.cache/bullseye/environments;
// empty when neither is set.
std::filesystem::path defaultEnvironmentCacheDir();

// Entries are KEY.bullseye-anatomy, KEY.bullseye-views and KEY.bullseye-target files
// in one folder;
// nothing else there is ever touched. Safe to share between processes: an entry is written whole
// beside its place and renamed.
class EnvironmentCache {
 public:
  EnvironmentCache(std::filesystem::path dir, std::uint64_t max_bytes);

  // The entry of `key`, checked whole (format, key, size, CRC-32 of the payload, and
  // every count against its grid); nullopt on a miss. A damaged entry is removed and
  // what was wrong with it is put in `problem`.
  std::optional<CachedAnatomy> load(const std::string& key, std::string* problem) const;

  // Writes the entry, then removes the least recently used entries until the folder's
  // entries hold at most max_bytes (the new one is kept even when larger). Throws
  // OutputError when it cannot be written.
  void store(const std::string& key, const CachedAnatomy& anatomy) const;

  // The same for the view anatomy (KEY from viewAnatomyCacheKey).
  std::optional<CachedViewAnatomy> loadViews(const std::string& key, std::string* problem) const;
  void storeViews(const std::string& key, const CachedViewAnatomy& views) const;

  std::filesystem::path entryPath(const std::string& key) const;
  std::filesystem::path viewsEntryPath(const std::string& key) const;

  // The same for a target map (KEY from targetMapCacheKey).
  std::optional<CachedTargetMap> loadTargetMap(const std::string& key, std::string* problem) const;
  void storeTargetMap(const std::string& key, const CachedTargetMap& map) const;
  std::filesystem::path targetMapEntryPath(const std::string& key) const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  enum class Kind { Anatomy, Views, TargetMap };
  struct KindFormat {
    const char* magic;  // 16 bytes
    std::uint32_t version;
    const char* suffix;
    const char* name;
  };
  static KindFormat formatOf(Kind kind);
  std::filesystem::path pathOf(Kind kind, const std::string& key) const;
  // The payload of an entry whose header, key, size and CRC-32 all check, decoded
  // by `decode`; a damaged entry is removed and described in `problem`.
  template <typename T, typename Decode>
  std::optional<T> loadEntry(Kind kind, const std::string& key, std::string* problem,
                             Decode decode) const;
  void storeEntry(Kind kind, const std::string& key, const std::string& payload) const;
  void evict(const std::filesystem::path& keep) const;
  std::filesystem::path dir_;
  std::uint64_t max_bytes_;
};

}  // namespace bullseye::pipeline
