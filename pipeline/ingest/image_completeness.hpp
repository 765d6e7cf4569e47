#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

namespace bullseye::pipeline {

// Where an image file keeps its voxel data, from its header (NIfTI-1/2, NRRD,
// MetaImage); the readers accept a file cut short, or a compressed stream that ends
// early, and return what they could decode (a label map with half its vessels).
struct ImageDataLayout {
  enum class Encoding {
    Raw,    // bytes as they are
    Gzip,   // gzip members
    Zlib,   // one zlib stream (MetaImage CompressedData)
    Other,  // ASCII, hex, bzip2, lists of files: left to the reader
  };
  Encoding encoding = Encoding::Other;
  std::filesystem::path data_file;  // the file holding the data (the image itself, or detached)
  std::uint64_t offset = 0;         // where in data_file the data begin
  std::uint64_t skip = 0;           // bytes of the (decoded) data before the voxels
  bool at_end = false;              // the voxels are the last image_bytes of data_file
};

// Reads only the header. Throws bullseye::InputError naming the file for a header that
// cannot be one (an NRRD header without its end).
ImageDataLayout imageDataLayout(const std::filesystem::path& file);

// Throws bullseye::InputError naming the file when the data file its header names
// (a detached .nhdr or .mhd) does not exist.
void requireImageDataFile(const std::filesystem::path& file);

// Verifies that `file` holds the `image_bytes` voxel bytes its header promises
// (whole compressed streams, CRCs checked; raw data long enough, attached or detached).
// Throws bullseye::InputError naming the file and the shortfall.
void verifyImageData(const std::filesystem::path& file, std::uint64_t image_bytes);

// What a NIfTI-1/2 header says beyond ITK's image information: the byte order of the
// header and voxels, and the scaling a reader applies to the stored values.
struct NiftiHeaderFacts {
  bool big_endian = false;
  double scl_slope = 0.0;  // 0: no scaling
  double scl_inter = 0.0;
  // The voxel bytes the file stores (dims times bitpix): what ITK reports differs
  // when it rescales (an int16 file with scl_slope 2 reads as float). 0: unknown.
  std::uint64_t stored_bytes = 0;
};
// From the first bytes of `file` (or of its decompressed stream); nullopt when they
// are not a NIfTI-1 or NIfTI-2 header.
std::optional<NiftiHeaderFacts> niftiHeaderFacts(const std::filesystem::path& file);

// vox_offset of a NIfTI-1 or NIfTI-2 header (first bytes of the file, or of its
// decompressed stream): where its voxel data start.
std::uint64_t niftiDataOffset(const unsigned char* header, std::size_t size);

}  // namespace bullseye::pipeline
