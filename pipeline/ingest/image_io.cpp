#include "ingest/image_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

#include "errors.hpp"
#include "geometry/frames.hpp"
#include "ingest/itk_bridge.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using itk_bridge::RawGrid;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& problem) {
  throw InputError(file.string() + ": " + problem);
}

// The one place where ITK's LPS geometry becomes RAS (and back, for writing).
GridGeometry rasGrid(const RawGrid& raw) {
  GridGeometry g;
  Eigen::Vector3d origin_lps;
  Eigen::Matrix3d direction_lps;
  for (int r = 0; r < 3; ++r) {
    g.size[r] = raw.size[static_cast<std::size_t>(r)];
    g.spacing[r] = raw.spacing[static_cast<std::size_t>(r)];
    origin_lps[r] = raw.origin_lps[static_cast<std::size_t>(r)];
    for (int c = 0; c < 3; ++c)
      direction_lps(r, c) = raw.direction_lps[static_cast<std::size_t>(3 * r + c)];
  }
  g.origin = rasLpsFlip() * origin_lps;
  g.direction = rasLpsFlip() * direction_lps;
  return g;
}

RawGrid lpsGrid(const GridGeometry& g) {
  RawGrid raw;
  const Eigen::Vector3d origin_lps = rasLpsFlip() * g.origin;
  const Eigen::Matrix3d direction_lps = rasLpsFlip() * g.direction;
  for (int r = 0; r < 3; ++r) {
    raw.size[static_cast<std::size_t>(r)] = g.size[r];
    raw.spacing[static_cast<std::size_t>(r)] = g.spacing[r];
    raw.origin_lps[static_cast<std::size_t>(r)] = origin_lps[r];
    for (int c = 0; c < 3; ++c)
      raw.direction_lps[static_cast<std::size_t>(3 * r + c)] = direction_lps(r, c);
  }
  return raw;
}

GridGeometry checkedGrid(const fs::path& file, const RawGrid& raw) {
  GridGeometry g = rasGrid(raw);
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    fail(file, e.what());
  }
  return g;
}

void checkWritable(const GridGeometry& grid, std::size_t values) {
  grid.validate();
  if (values != grid.voxelCount()) {
    throw std::invalid_argument("image writer: " + std::to_string(values) +
                                " values for a grid of " + std::to_string(grid.voxelCount()) +
                                " voxels");
  }
}

bool anyNonZero(const LabelVolume& v) {
  return std::any_of(v.data.begin(), v.data.end(), [](std::uint8_t x) { return x != 0; });
}

std::vector<std::int16_t> toInt16(const std::vector<float>& data) {
  std::vector<std::int16_t> out(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    const float v = std::isfinite(data[i]) ? data[i] : 0.0f;
    out[i] = static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
  }
  return out;
}

}  // namespace

LabelVolume readLabelVolume(const fs::path& file, const ImageReadOptions& options) {
  RawGrid raw;
  LabelVolume v;
  itk_bridge::readLabels(file, options.max_voxels, raw, v.data);
  v.grid = checkedGrid(file, raw);
  if (options.require_nonzero && !anyNonZero(v)) {
    fail(file, "the label map is empty (no non-zero voxel)");
  }
  return v;
}

ScalarVolume readScalarVolume(const fs::path& file, const ImageReadOptions& options) {
  RawGrid raw;
  ScalarVolume v;
  std::error_code ec;
  if (fs::is_directory(file, ec)) {
    itk_bridge::readDicom(file, options.dicom_series_uid, options.max_voxels, raw, v.data);
  } else {
    itk_bridge::readScalars(file, options.max_voxels, raw, v.data);
  }
  v.grid = checkedGrid(file, raw);
  return v;
}

GridGeometry readImageGrid(const fs::path& file) {
  return checkedGrid(file, itk_bridge::readGrid(file));
}

std::vector<std::string> dicomSeriesUids(const fs::path& folder) {
  return itk_bridge::dicomSeriesUids(folder);
}

std::vector<SegmentInfo> readSegmentInfo(const fs::path& seg_nrrd) {
  std::error_code ec;
  if (!fs::exists(seg_nrrd, ec))
    fail(seg_nrrd, "file not found");
  std::ifstream in(seg_nrrd, std::ios::binary);
  if (!in)
    fail(seg_nrrd, "file not found");
  return parseSegmentHeader(in, seg_nrrd.string());
}

LabelVolume readSegment(const fs::path& seg_nrrd, const std::string& segment_name,
                        const ImageReadOptions& options) {
  std::vector<SegmentInfo> segments = readSegmentInfo(seg_nrrd);
  const auto it = std::find_if(segments.begin(), segments.end(), [&](const SegmentInfo& s) {
    return s.name == segment_name || s.id == segment_name;
  });
  if (it == segments.end()) {
    std::string names;
    for (const auto& s : segments)
      names += (names.empty() ? "'" : ", '") + s.name + "'";
    fail(seg_nrrd, "no segment named '" + segment_name + "' (segments: " + names + ")");
  }
  RawGrid raw;
  std::vector<std::int32_t> layers;
  unsigned components = 1;
  itk_bridge::readLayers(seg_nrrd, options.max_voxels, raw, layers, components);
  // A single-layer file keeps every segment on layer 0 (new format) or holds one
  // segment only (old format).
  const unsigned layer = components == 1 ? 0u : static_cast<unsigned>(it->layer);
  if (it->layer < 0 || (components > 1 && layer >= components)) {
    fail(seg_nrrd, "segment '" + segment_name + "' is on layer " + std::to_string(it->layer) +
                       " but the file has " + std::to_string(components));
  }
  LabelVolume out;
  out.grid = checkedGrid(seg_nrrd, raw);
  const std::size_t n = out.grid.voxelCount();
  out.data.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.data[i] = layers[i * components + layer] == it->label_value ? 1 : 0;
  }
  if (options.require_nonzero && !anyNonZero(out)) {
    fail(seg_nrrd, "segment '" + segment_name + "' is empty (no voxel)");
  }
  return out;
}

void writeLabelVolume(const LabelVolume& volume, const fs::path& file) {
  checkWritable(volume.grid, volume.data.size());
  itk_bridge::writeLabels(lpsGrid(volume.grid), volume.data, file);
}

void writeScalarVolume(const ScalarVolume& volume, const fs::path& file, ScalarPixel pixel) {
  checkWritable(volume.grid, volume.data.size());
  if (pixel == ScalarPixel::Int16) {
    itk_bridge::writeInt16(lpsGrid(volume.grid), toInt16(volume.data), file);
  } else {
    itk_bridge::writeFloat(lpsGrid(volume.grid), volume.data, file);
  }
}

void writeDicomSeries(const ScalarVolume& ct, const fs::path& folder,
                      const DicomWriteOptions& options) {
  checkWritable(ct.grid, ct.data.size());
  const std::map<std::string, std::string> tags = {
      {"0008|0060", "CT"},
      {"0008|0008", "DERIVED\\SECONDARY\\AXIAL"},
      {"0008|0070", "bullseye"},
      {"0028|0004", "MONOCHROME2"},
      {"0008|1030", options.study_description},
      {"0008|103e", options.series_description},
      {"0010|0010", options.patient_name},
      {"0010|0020", options.patient_id},
      {"0018|0050", std::to_string(ct.grid.spacing.z())},
      {"0020|0011", "1"},
      {"0028|1050", "-600"},
      {"0028|1051", "1600"},
  };
  itk_bridge::writeDicom(lpsGrid(ct.grid), toInt16(ct.data), folder, tags);
}

}  // namespace bullseye::pipeline
