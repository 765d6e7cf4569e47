#pragma once

// Internal to pipeline/image_io: the ITK side of image ingest, in plain std types.
// ITK ships its own copy of Eigen (3.3) that cannot share a translation unit with
// the project's Eigen, so itk_bridge.cpp sees no Eigen and image_io.cpp sees no
// ITK. Geometry here is ITK's LPS, unconverted; image_io.cpp converts it to RAS.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace bullseye::pipeline::itk_bridge {

struct RawGrid {
  std::array<int, 3> size{};
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  std::array<double, 3> origin_lps{};
  std::array<double, 9> direction_lps{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  std::size_t voxelCount() const {
    return static_cast<std::size_t>(size[0]) * static_cast<std::size_t>(size[1]) *
           static_cast<std::size_t>(size[2]);
  }
};

// Reads a 3D scalar image (checks: exists, readable, 3D, scalar, positive spacing,
// at most max_voxels), converting the stored values to the requested type.
// Label maps: values outside 0..255 are refused.
// A gzip NIfTI label map is decoded once, by bullseye, which checks the stream and
// keeps the voxels (ITK would decode it a second time); every other file, and a NIfTI
// file whose header scales its values, is read by ITK. ItkOnly forces ITK (the tests
// compare the two).
enum class LabelDecoding { Fastest, ItkOnly };
void readLabels(const std::filesystem::path& file, std::size_t max_voxels, RawGrid& grid,
                std::vector<std::uint8_t>& data, LabelDecoding decoding = LabelDecoding::Fastest);
void readScalars(const std::filesystem::path& file, std::size_t max_voxels, RawGrid& grid,
                 std::vector<float>& data);
// Header only.
RawGrid readGrid(const std::filesystem::path& file);
// A multi-component (per-voxel vector) 3D image, e.g. a multi-layer .seg.nrrd;
// components = 1 for a scalar one.
void readLayers(const std::filesystem::path& file, std::size_t max_voxels, RawGrid& grid,
                std::vector<std::int32_t>& data, unsigned& components);

std::vector<std::string> dicomSeriesUids(const std::filesystem::path& folder);
void readDicom(const std::filesystem::path& folder, const std::string& series_uid,
               std::size_t max_voxels, RawGrid& grid, std::vector<float>& data);

void writeLabels(const RawGrid& grid, const std::vector<std::uint8_t>& data,
                 const std::filesystem::path& file);
void writeInt16(const RawGrid& grid, const std::vector<std::int16_t>& data,
                const std::filesystem::path& file);
void writeFloat(const RawGrid& grid, const std::vector<float>& data,
                const std::filesystem::path& file);
// DICOM tags "gggg|eeee" -> value, written into every slice.
void writeDicom(const RawGrid& grid, const std::vector<std::int16_t>& data,
                const std::filesystem::path& folder,
                const std::map<std::string, std::string>& tags);

}  // namespace bullseye::pipeline::itk_bridge
