#include "ingest/environment_cache.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "errors.hpp"
#include "file_output.hpp"
#include "ingest/cache_codec.hpp"
#include "ingest/image_completeness.hpp"
#include "sha256.hpp"
#include "version.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {

// Every kind of entry shares one header: 16 magic bytes naming the kind, the format,
// a byte-order mark, the key, the payload's size and its CRC-32.
constexpr std::size_t kMagicLength = 16;
constexpr const char* kAnatomyMagic = "BULLSEYE-ANATOMY";
constexpr const char* kViewsMagic = "BULLSEYE-VIEWS--";
constexpr const char* kTargetMapMagic = "BULLSEYE-TARGET-";
constexpr std::uint32_t kFormatVersion = 5;       // 2: the bronchoscope's reach; 3: structures; 4:
                                                  // lobes; 5: the airway tree
constexpr std::uint32_t kViewsFormatVersion = 2;  // 2: one slice label map
constexpr std::uint32_t kTargetMapFormatVersion = 1;
constexpr std::uint32_t kByteOrderMark = 0x01020304;
constexpr const char* kAnatomySuffix = ".bullseye-anatomy";
constexpr const char* kViewsSuffix = ".bullseye-views";
constexpr const char* kTargetMapSuffix = ".bullseye-target";
constexpr std::size_t kKeyLength = 64;  // SHA-256, hex
constexpr std::size_t kHeaderSize = kMagicLength + 4 + 4 + kKeyLength + 8 + 4;

// ---- the key -----------------------------------------------------------------

std::string fileSha256(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw InputError(file.string() + ": cannot open to compute the cache key");
  Sha256 h;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h.update(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad())
    throw InputError(file.string() + ": read error while computing the cache key");
  return h.hexDigest();
}

// A file's bytes, and those of the data file its header names (.nhdr, .mhd); a
// folder's (a DICOM series): every regular file in it, by name.
std::string contentKey(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.is_regular_file(ec))
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    std::string key = "folder";
    for (const fs::path& f : files)
      key += " " + f.filename().string() + "=" + fileSha256(f);
    return key;
  }
  std::string key = fileSha256(path);
  try {
    const ImageDataLayout layout = imageDataLayout(path);
    if (!layout.data_file.empty() && layout.data_file != path && fs::exists(layout.data_file, ec))
      key += " data=" + fileSha256(layout.data_file);
  } catch (const InputError&) {
    // Not an image header (a mesh): its own bytes are the whole content.
  }
  return key;
}

std::string labelKey(const LabelSource& source) {
  return "segment=" + source.segment + " " + contentKey(source.file);
}

std::string exact(double value) {
  std::ostringstream s;
  s << std::hexfloat << value;
  return s.str();
}

void putImage(ByteWriter& w, const ImageSummary& image) {
  w.text(image.role);
  w.text(image.source);
  w.grid(image.grid);
  w.put<std::uint64_t>(image.nonzero);
  w.put<std::uint8_t>(image.resampled ? 1 : 0);
  w.put(image.read_seconds);
}

ImageSummary getImage(ByteReader& r) {
  ImageSummary image;
  image.role = r.text();
  image.source = r.text();
  image.grid = r.grid();
  image.nonzero = static_cast<std::size_t>(r.get<std::uint64_t>());
  image.resampled = r.get<std::uint8_t>() != 0;
  image.read_seconds = r.get<double>();
  return image;
}

void putTree(ByteWriter& w, const AirwayTree& tree) {
  w.put<std::uint8_t>(tree.nodes.empty() ? 0 : 1);
  if (tree.nodes.empty())
    return;
  w.grid(tree.grid);
  w.put<std::uint64_t>(tree.nodes.size());
  for (const AirwayNode& n : tree.nodes) {
    w.vector3(n.ras);
    w.put(n.radius_mm);
    w.put(n.path_mm);
    w.put(n.far_mm);
    w.put<std::int32_t>(n.parent);
    w.put<std::int32_t>(n.branch);
    w.put<std::uint64_t>(n.voxels);
  }
  w.put<std::uint64_t>(tree.branches.size());
  for (const AirwayBranch& b : tree.branches) {
    w.put<std::int32_t>(b.parent);
    w.put<std::int32_t>(b.generation);
    w.array(b.nodes);
    w.put(b.length_mm);
    w.put(b.min_radius_mm);
    w.array(b.children);
  }
  w.array(tree.lumen_voxels);
  w.array(tree.lumen_nodes);
  w.put<std::uint64_t>(tree.traced_voxels);
  w.put<std::uint64_t>(tree.disconnected_voxels);
}

// Every index checked: parents before children, nodes and branches in range, the
// lumen voxels ascending on the tree's grid.
AirwayTree getTree(ByteReader& r) {
  AirwayTree tree;
  if (r.get<std::uint8_t>() == 0)
    return tree;
  tree.grid = r.grid();
  const auto nodes = r.get<std::uint64_t>();
  if (nodes > tree.grid.voxelCount())
    throw std::runtime_error("implausible airway node count");
  tree.nodes.resize(static_cast<std::size_t>(nodes));
  for (AirwayNode& n : tree.nodes) {
    n.ras = r.vector3();
    n.radius_mm = r.get<double>();
    n.path_mm = r.get<double>();
    n.far_mm = r.get<double>();
    n.parent = r.get<std::int32_t>();
    n.branch = r.get<std::int32_t>();
    n.voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
  }
  const auto branches = r.get<std::uint64_t>();
  if (branches > nodes)
    throw std::runtime_error("implausible airway branch count");
  tree.branches.resize(static_cast<std::size_t>(branches));
  const auto valid = [](int index, std::size_t count) {
    return index >= 0 && static_cast<std::size_t>(index) < count;
  };
  for (std::size_t b = 0; b < tree.branches.size(); ++b) {
    AirwayBranch& branch = tree.branches[b];
    branch.parent = r.get<std::int32_t>();
    branch.generation = r.get<std::int32_t>();
    branch.nodes = r.array<int>();
    branch.length_mm = r.get<double>();
    branch.min_radius_mm = r.get<double>();
    branch.children = r.array<int>();
    if (branch.parent >= static_cast<int>(b) || branch.parent < -1)
      throw std::runtime_error("an airway branch comes before its parent");
    for (int n : branch.nodes)
      if (!valid(n, tree.nodes.size()))
        throw std::runtime_error("an airway branch names a node that is not there");
    for (int c : branch.children)
      if (!valid(c, tree.branches.size()))
        throw std::runtime_error("an airway branch names a child that is not there");
  }
  for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
    const AirwayNode& node = tree.nodes[n];
    if (node.parent >= static_cast<int>(n) || node.parent < -1 ||
        !valid(node.branch, tree.branches.size()))
      throw std::runtime_error("an airway node comes before its parent or names no branch");
  }
  tree.lumen_voxels = r.array<std::size_t>();
  tree.lumen_nodes = r.array<std::int32_t>();
  if (tree.lumen_nodes.size() != tree.lumen_voxels.size())
    throw std::runtime_error("the airway lumen voxels and their nodes differ in number");
  for (std::size_t k = 0; k < tree.lumen_voxels.size(); ++k) {
    if (tree.lumen_voxels[k] >= tree.grid.voxelCount() ||
        (k > 0 && tree.lumen_voxels[k] <= tree.lumen_voxels[k - 1]) ||
        !valid(tree.lumen_nodes[k], tree.nodes.size()))
      throw std::runtime_error("an airway lumen voxel is out of order or names no node");
  }
  tree.traced_voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
  tree.disconnected_voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
  return tree;
}

std::string payloadOf(const CachedAnatomy& a) {
  ByteWriter w;
  w.grid(a.reference_grid);
  w.put<std::uint64_t>(a.images.size());
  for (const ImageSummary& image : a.images)
    putImage(w, image);
  putLabels(w, a.lung);
  putLabels(w, a.structures);
  w.put<std::uint64_t>(a.lobes.size());
  for (const LobeSummary& lobe : a.lobes) {
    w.text(lobe.name);
    w.text(lobe.source);
    w.put<std::uint64_t>(lobe.voxels);
    w.put<std::uint64_t>(lobe.overlap_voxels);
  }
  if (!a.lobes.empty())
    putLabels(w, a.lobe_territories);
  putMesh(w, a.surface);
  const SurfaceSummary& s = a.surface_summary;
  w.text(s.source);
  for (std::size_t n :
       {s.raw_triangles, s.triangles, s.vertices, s.open_edges, s.non_manifold_edges})
    w.put<std::uint64_t>(n);
  w.put(s.area_mm2);
  w.put(s.mean_edge_mm);
  w.put(s.outward_fraction);
  w.put<std::uint8_t>(s.flipped ? 1 : 0);
  w.vector3(s.bounds_min);
  w.vector3(s.bounds_max);
  w.vector3(s.centroid);
  w.put(s.scope_outer_diameter_mm);
  w.put(s.area_before_scope_mm2);
  w.put<std::uint64_t>(a.lung_voxels);
  w.put<std::uint64_t>(a.obstacle_voxels);
  w.put(a.obstacle_volume_ml);
  putTree(w, a.airway_tree);
  return std::move(w.bytes());
}

CachedAnatomy anatomyFrom(ByteReader& r) {
  CachedAnatomy a;
  a.reference_grid = r.grid();
  const auto images = r.get<std::uint64_t>();
  if (images > 10000)
    throw std::runtime_error("implausible image count");
  for (std::uint64_t i = 0; i < images; ++i)
    a.images.push_back(getImage(r));
  a.lung = getLabels(r);
  a.structures = getLabels(r);
  if (!a.structures.grid.matches(a.lung.grid, 0.0))
    throw std::runtime_error("the structures are not on the lung's grid");
  const auto lobes = r.get<std::uint64_t>();
  if (lobes > 254)
    throw std::runtime_error("implausible lobe count");
  for (std::uint64_t i = 0; i < lobes; ++i) {
    LobeSummary lobe;
    lobe.name = r.text();
    lobe.source = r.text();
    lobe.voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
    lobe.overlap_voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
    a.lobes.push_back(std::move(lobe));
  }
  if (!a.lobes.empty()) {
    a.lobe_territories = getLabels(r);
    if (!a.lobe_territories.grid.matches(a.lung.grid, 0.0))
      throw std::runtime_error("the lobe territories are not on the lung's grid");
    for (std::uint8_t t : a.lobe_territories.data)
      if (t > a.lobes.size())
        throw std::runtime_error("a voxel names a lobe that is not there");
  }
  a.surface = getMesh(r);
  SurfaceSummary& s = a.surface_summary;
  s.source = r.text();
  for (std::size_t* n :
       {&s.raw_triangles, &s.triangles, &s.vertices, &s.open_edges, &s.non_manifold_edges})
    *n = static_cast<std::size_t>(r.get<std::uint64_t>());
  s.area_mm2 = r.get<double>();
  s.mean_edge_mm = r.get<double>();
  s.outward_fraction = r.get<double>();
  s.flipped = r.get<std::uint8_t>() != 0;
  s.bounds_min = r.vector3();
  s.bounds_max = r.vector3();
  s.centroid = r.vector3();
  s.scope_outer_diameter_mm = r.get<double>();
  s.area_before_scope_mm2 = r.get<double>();
  a.lung_voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
  a.obstacle_voxels = static_cast<std::size_t>(r.get<std::uint64_t>());
  a.obstacle_volume_ml = r.get<double>();
  a.airway_tree = getTree(r);
  if (!r.atEnd())
    throw std::runtime_error("bytes follow the last field");
  return a;
}

std::uint32_t crc32Of(const char* bytes, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = reinterpret_cast<const Bytef*>(bytes);
  for (std::size_t at = 0; at < size;) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(size - at, 1U << 30));
    crc = crc32(crc, p + at, n);
    at += n;
  }
  return static_cast<std::uint32_t>(crc);
}

bool isEntryName(const std::string& name) {
  const auto hasSuffix = [&](const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return name.size() == kKeyLength + n && name.compare(kKeyLength, n, suffix) == 0;
  };
  if (!hasSuffix(kAnatomySuffix) && !hasSuffix(kViewsSuffix) && !hasSuffix(kTargetMapSuffix))
    return false;
  return std::all_of(name.begin(), name.begin() + kKeyLength,
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::string payloadOf(const CachedTargetMap& t) {
  ByteWriter w;
  putImage(w, t.image);
  putLabels(w, t.voxels);
  return std::move(w.bytes());
}

CachedTargetMap targetMapFrom(ByteReader& r) {
  CachedTargetMap t;
  t.image = getImage(r);
  t.voxels = getLabels(r);
  if (t.voxels.data.empty())
    throw std::runtime_error("a target map without voxels");
  if (!r.atEnd())
    throw std::runtime_error("bytes follow the last field");
  return t;
}

std::string payloadOf(const CachedViewAnatomy& v) {
  ByteWriter w;
  putMesh(w, v.lung_mesh);
  putMesh(w, v.vessel_mesh);
  putLabels(w, v.slice_labels);
  return std::move(w.bytes());
}

CachedViewAnatomy viewsFrom(ByteReader& r) {
  CachedViewAnatomy v;
  v.lung_mesh = getMesh(r);
  v.vessel_mesh = getMesh(r);
  v.slice_labels = getLabels(r);
  if (!r.atEnd())
    throw std::runtime_error("bytes follow the last field");
  return v;
}

}  // namespace

std::string anatomyCacheKey(const CaseFile& c, const EnvironmentBuildOptions& o) {
  std::ostringstream k;
  k << "bullseye-anatomy/" << kFormatVersion << "\n";
  k << "software " << softwareVersion() << " " << softwareCommit() << "\n";
  k << "ct " << (c.ct ? contentKey(*c.ct) : std::string("none")) << " series " << c.ct_series_uid
    << "\n";
  k << "airways " << labelKey(c.airways) << "\n";
  k << "lung " << (c.lung ? labelKey(*c.lung) : std::string("none")) << "\n";
  for (const LobeSource& lobe : c.lobes.lobes)
    k << "lobe " << lobe.name << " " << lobe.label_value << " " << labelKey(lobe.source) << "\n";
  if (!c.lobes.lobes.empty())
    k << "lobe_closing " << exact(c.lobes.closing_radius_mm) << "\n";
  k << "vessels " << labelKey(c.vessels) << "\n";
  k << "fissures " << (c.fissures ? labelKey(*c.fissures) : std::string("none")) << "\n";
  for (std::size_t i = 0; i < c.extra_obstacles.size(); ++i)
    k << "extra_obstacles[" << i << "] " << labelKey(c.extra_obstacles[i]) << "\n";
  k << "insertion_surface "
    << (c.insertion_surface ? contentKey(*c.insertion_surface) : std::string("none")) << "\n";
  k << "resample " << static_cast<int>(c.resample) << "\n";
  k << "obstacles " << c.obstacles.fissures_are_obstacles << " "
    << exact(c.obstacles.min_vessel_diameter_mm) << "\n";
  k << "max_voxels " << c.limits.max_voxels << "\n";
  k << "bronchoscope " << exact(c.bronchoscope.outer_diameter_mm) << " "
    << exact(c.bronchoscope.min_bend_radius_mm) << "\n";
  k << "build " << exact(o.crop_margin_mm) << " " << exact(o.grid_tolerance_mm) << " "
    << o.surface.smoothing_iterations << " " << exact(o.surface.smoothing_pass_band) << " "
    << exact(o.surface.target_edge_mm) << " " << exact(o.surface.max_reduction) << " "
    << o.surface.sample_step << " " << exact(o.surface_max_edge_mm) << " "
    << exact(o.normal_probe_mm) << " " << exact(o.min_outward_fraction) << "\n";
  Sha256 h;
  h.update(k.str());
  return h.hexDigest();
}

std::string viewAnatomyCacheKey(const std::string& anatomy_key, double lung_edge_mm,
                                double vessel_edge_mm) {
  std::ostringstream k;
  k << "bullseye-views/" << kViewsFormatVersion << "\n";
  k << "anatomy " << anatomy_key << "\n";
  // "slabs": the meshes are built in slabs (airway_surface.hpp), the lung's blocks
  // sized by the mean spacing.
  k << "meshes slabs " << exact(lung_edge_mm) << " " << exact(vessel_edge_mm) << "\n";
  Sha256 h;
  h.update(k.str());
  return h.hexDigest();
}

std::string targetMapCacheKey(const std::string& anatomy_key, const std::string& role,
                              const LabelSource& label) {
  std::ostringstream k;
  k << "bullseye-target/" << kTargetMapFormatVersion << "\n";
  // The anatomy key holds the reference grid's inputs, `resample` and bullseye's
  // version: what the map is conformed to and cropped by.
  k << "anatomy " << anatomy_key << "\n";
  k << role << " " << labelKey(label) << "\n";
  Sha256 h;
  h.update(k.str());
  return h.hexDigest();
}

fs::path defaultEnvironmentCacheDir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && *xdg == '/')
    return fs::path(xdg) / "bullseye" / "environments";
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home != '\0')
    return fs::path(home) / ".cache" / "bullseye" / "environments";
  return {};
}

EnvironmentCache::EnvironmentCache(fs::path dir, std::uint64_t max_bytes)
    : dir_(std::move(dir)), max_bytes_(max_bytes) {}

EnvironmentCache::KindFormat EnvironmentCache::formatOf(Kind kind) {
  switch (kind) {
    case Kind::Anatomy:
      return {kAnatomyMagic, kFormatVersion, kAnatomySuffix, "anatomy"};
    case Kind::Views:
      return {kViewsMagic, kViewsFormatVersion, kViewsSuffix, "views"};
    case Kind::TargetMap:
      break;
  }
  return {kTargetMapMagic, kTargetMapFormatVersion, kTargetMapSuffix, "target map"};
}

fs::path EnvironmentCache::pathOf(Kind kind, const std::string& key) const {
  return dir_ / (key + formatOf(kind).suffix);
}

fs::path EnvironmentCache::entryPath(const std::string& key) const {
  return pathOf(Kind::Anatomy, key);
}

fs::path EnvironmentCache::viewsEntryPath(const std::string& key) const {
  return pathOf(Kind::Views, key);
}

fs::path EnvironmentCache::targetMapEntryPath(const std::string& key) const {
  return pathOf(Kind::TargetMap, key);
}

template <typename T, typename Decode>
std::optional<T> EnvironmentCache::loadEntry(Kind kind, const std::string& key,
                                             std::string* problem, Decode decode) const {
  const fs::path path = pathOf(kind, key);
  const char* magic = formatOf(kind).magic;
  const std::uint32_t format = formatOf(kind).version;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return std::nullopt;
  std::string bytes;
  {
    const std::uintmax_t size = fs::file_size(path, ec);
    std::ifstream in(path, std::ios::binary);
    if (!ec && in) {
      bytes.resize(static_cast<std::size_t>(size));
      in.read(bytes.data(), static_cast<std::streamsize>(size));
      bytes.resize(static_cast<std::size_t>(in.gcount()));
    }
  }
  std::string wrong;
  std::optional<T> value;
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), magic, kMagicLength) != 0) {
    wrong =
        std::string("not a bullseye ") + formatOf(kind).name + " entry, or cut short in its header";
  } else {
    ByteReader header(bytes.data() + kMagicLength, kHeaderSize - kMagicLength);
    const auto version = header.get<std::uint32_t>();
    const auto mark = header.get<std::uint32_t>();
    std::string stored_key(kKeyLength, ' ');
    for (char& ch : stored_key)
      ch = header.get<char>();
    const auto size = header.get<std::uint64_t>();
    const auto crc = header.get<std::uint32_t>();
    const char* payload = bytes.data() + kHeaderSize;
    const std::size_t payload_size = bytes.size() - kHeaderSize;
    if (version != format || mark != kByteOrderMark) {
      wrong = "written in format " + std::to_string(version) + " or another byte order";
    } else if (stored_key != key) {
      wrong = "holds another key";
    } else if (size != payload_size) {
      wrong = "holds " + std::to_string(payload_size) + " bytes of data, its header " +
              std::to_string(size) + " (truncated?)";
    } else if (crc32Of(payload, payload_size) != crc) {
      wrong = "its data do not match their CRC-32 (damaged)";
    } else {
      try {
        ByteReader reader(payload, payload_size);
        value = decode(reader);
      } catch (const std::exception& e) {
        wrong = std::string("cannot be decoded: ") + e.what();
      }
    }
  }
  if (!wrong.empty()) {
    if (problem != nullptr)
      *problem = path.string() + ": " + wrong + "; rebuilt";
    fs::remove(path, ec);
    return std::nullopt;
  }
  // Marks the entry as recently used, for the eviction order.
  fs::last_write_time(path, fs::file_time_type::clock::now(), ec);
  return value;
}

std::optional<CachedAnatomy> EnvironmentCache::load(const std::string& key,
                                                    std::string* problem) const {
  return loadEntry<CachedAnatomy>(Kind::Anatomy, key, problem,
                                  [](ByteReader& r) { return anatomyFrom(r); });
}

std::optional<CachedViewAnatomy> EnvironmentCache::loadViews(const std::string& key,
                                                             std::string* problem) const {
  return loadEntry<CachedViewAnatomy>(Kind::Views, key, problem,
                                      [](ByteReader& r) { return viewsFrom(r); });
}

void EnvironmentCache::storeEntry(Kind kind, const std::string& key,
                                  const std::string& payload) const {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec)
    throw OutputError("cannot create the cache folder " + dir_.string() + ": " + ec.message());
  ByteWriter header;
  header.bytes().append(formatOf(kind).magic, kMagicLength);
  header.put(formatOf(kind).version);
  header.put(kByteOrderMark);
  header.bytes() += key;
  header.put<std::uint64_t>(payload.size());
  header.put(crc32Of(payload.data(), payload.size()));
  std::string bytes = std::move(header.bytes());
  bytes += payload;
  const fs::path path = pathOf(kind, key);
  writeFileAtomically(path, bytes);
  evict(path);
}

void EnvironmentCache::store(const std::string& key, const CachedAnatomy& anatomy) const {
  storeEntry(Kind::Anatomy, key, payloadOf(anatomy));
}

void EnvironmentCache::storeViews(const std::string& key, const CachedViewAnatomy& views) const {
  storeEntry(Kind::Views, key, payloadOf(views));
}

std::optional<CachedTargetMap> EnvironmentCache::loadTargetMap(const std::string& key,
                                                               std::string* problem) const {
  return loadEntry<CachedTargetMap>(Kind::TargetMap, key, problem,
                                    [](ByteReader& r) { return targetMapFrom(r); });
}

void EnvironmentCache::storeTargetMap(const std::string& key, const CachedTargetMap& map) const {
  storeEntry(Kind::TargetMap, key, payloadOf(map));
}

void EnvironmentCache::evict(const fs::path& keep) const {
  struct Entry {
    fs::path path;
    std::uint64_t bytes;
    fs::file_time_type used;
  };
  std::vector<Entry> entries;
  std::uint64_t total = 0;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(dir_, ec)) {
    if (!isEntryName(item.path().filename().string()) || !item.is_regular_file(ec))
      continue;
    // An entry another run (or the view anatomy's thread) removes meanwhile is
    // skipped, never counted with the error value as its size.
    const std::uint64_t bytes = item.file_size(ec);
    if (ec)
      continue;
    const fs::file_time_type used = item.last_write_time(ec);
    if (ec)
      continue;
    entries.push_back({item.path(), bytes, used});
    total += bytes;
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.used < b.used; });
  for (const Entry& e : entries) {
    if (total <= max_bytes_)
      break;
    if (e.path == keep)
      continue;
    if (fs::remove(e.path, ec))
      total -= e.bytes;
  }
}

}  // namespace bullseye::pipeline
