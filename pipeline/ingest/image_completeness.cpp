#include "ingest/image_completeness.hpp"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>

#include "errors.hpp"
#include "ingest/compressed_stream.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw InputError(file.string() + ": " + what);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos)
    return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool parseCount(const std::string& text, long long& value) {
  try {
    std::size_t used = 0;
    value = std::stoll(text, &used);
    return used == text.size();
  } catch (const std::exception&) {
    return false;
  }
}

fs::path besideHeader(const fs::path& header, const std::string& name) {
  const fs::path data = name;
  return data.is_relative() ? header.parent_path() / data : data;
}

// A file pattern or list (`%d`, LIST) names several files: left to the reader.
bool namesSeveralFiles(const std::string& name) {
  return name.rfind("LIST", 0) == 0 || name.find('%') != std::string::npos ||
         name.find(' ') != std::string::npos;
}

// The first bytes of a NIfTI file, or of its decompressed stream: enough for either
// header version. Returns how many were read.
std::size_t readNiftiHeaderBytes(const fs::path& file, bool gzip, unsigned char (&header)[544]) {
  std::size_t size = 0;
  if (gzip) {
    gzFile gz = gzopen(file.c_str(), "rb");
    if (gz != nullptr) {
      const int n = gzread(gz, header, sizeof header);
      size = n > 0 ? static_cast<std::size_t>(n) : 0;
      gzclose(gz);
    }
  } else {
    std::ifstream in(file, std::ios::binary);
    in.read(reinterpret_cast<char*>(header), sizeof header);
    size = static_cast<std::size_t>(in.gcount());
  }
  return size;
}

ImageDataLayout niftiLayout(const fs::path& file) {
  ImageDataLayout layout;
  layout.data_file = file;
  unsigned char header[544] = {};
  const bool gzip = startsWithGzip(file);
  const std::size_t size = readNiftiHeaderBytes(file, gzip, header);
  if (gzip) {
    layout.encoding = ImageDataLayout::Encoding::Gzip;
    layout.skip = niftiDataOffset(header, size);
  } else {
    layout.encoding = ImageDataLayout::Encoding::Raw;
    layout.offset = niftiDataOffset(header, size);
  }
  return layout;
}

ImageDataLayout nrrdLayout(const fs::path& file) {
  ImageDataLayout layout;
  std::ifstream in(file, std::ios::binary);
  if (!in)
    fail(file, "cannot open");
  std::string line;
  std::string encoding = "raw";
  std::string data_file;
  long long byte_skip = 0;
  long long line_skip = 0;
  std::uint64_t offset = 0;
  bool ended = false;
  bool first = true;
  while (std::getline(in, line)) {
    offset += line.size() + 1;
    const std::string text = trim(line);
    if (first) {  // the NRRD000N magic
      first = false;
      continue;
    }
    if (text.empty()) {
      ended = true;
      break;
    }
    if (text[0] == '#')
      continue;
    const auto colon = text.find(':');
    if (colon == std::string::npos)
      continue;
    const std::string key = lower(trim(text.substr(0, colon)));
    const std::string value = trim(text.substr(colon + 1));
    if (!value.empty() && value[0] == '=')
      continue;  // key:=value pairs are metadata
    if (key == "encoding") {
      encoding = lower(value);
    } else if (key == "data file" || key == "datafile") {
      data_file = value;
      ended = true;  // a detached header may end here, without an empty line
    } else if (key == "byte skip" || key == "byteskip") {
      if (!parseCount(value, byte_skip) || byte_skip < -1)
        fail(file, "NRRD header: byte skip '" + value + "' is not a count of bytes or -1");
    } else if (key == "line skip" || key == "lineskip") {
      if (!parseCount(value, line_skip) || line_skip < 0)
        fail(file, "NRRD header: line skip '" + value + "' is not a count of lines");
    }
  }
  if (data_file.empty() && !ended)
    fail(file, "NRRD header has no end (no empty line before the data)");
  if (!data_file.empty() && namesSeveralFiles(data_file))
    return layout;
  layout.data_file = data_file.empty() ? file : besideHeader(file, data_file);
  layout.offset = data_file.empty() ? offset : 0;
  if (line_skip > 0)
    return layout;  // skipped lines have no fixed length: left to the reader
  if (encoding == "raw") {
    layout.encoding = ImageDataLayout::Encoding::Raw;
    if (byte_skip == -1)
      layout.at_end = true;
    else
      layout.offset += static_cast<std::uint64_t>(byte_skip);
  } else if (encoding == "gzip" || encoding == "gz") {
    layout.encoding = ImageDataLayout::Encoding::Gzip;
    layout.skip = byte_skip > 0 ? static_cast<std::uint64_t>(byte_skip) : 0;
  }
  return layout;
}

ImageDataLayout metaImageLayout(const fs::path& file) {
  ImageDataLayout layout;
  std::ifstream in(file, std::ios::binary);
  if (!in)
    fail(file, "cannot open");
  std::string line;
  std::uint64_t offset = 0;
  bool compressed = false;
  long long header_size = 0;
  std::string data_file;
  while (data_file.empty() && std::getline(in, line)) {
    offset += line.size() + 1;
    const auto equals = line.find('=');
    if (equals == std::string::npos)
      continue;
    const std::string key = lower(trim(line.substr(0, equals)));
    const std::string value = trim(line.substr(equals + 1));
    if (key == "compresseddata")
      compressed = lower(value) == "true";
    else if (key == "headersize" && !parseCount(value, header_size))
      fail(file, "MetaImage header: HeaderSize '" + value + "' is not a count of bytes");
    else if (key == "elementdatafile")
      data_file = value;  // always the last field of the header
  }
  if (data_file.empty() || namesSeveralFiles(data_file))
    return layout;
  const bool local = lower(data_file) == "local";
  layout.data_file = local ? file : besideHeader(file, data_file);
  layout.offset = local ? offset : 0;
  layout.encoding = compressed ? ImageDataLayout::Encoding::Zlib : ImageDataLayout::Encoding::Raw;
  if (header_size == -1 && !compressed)
    layout.at_end = true;
  else if (header_size > 0)
    layout.offset += static_cast<std::uint64_t>(header_size);
  return layout;
}

}  // namespace

std::uint64_t niftiDataOffset(const unsigned char* header, std::size_t size) {
  const auto little32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(header[at]) |
           (static_cast<std::uint32_t>(header[at + 1]) << 8) |
           (static_cast<std::uint32_t>(header[at + 2]) << 16) |
           (static_cast<std::uint32_t>(header[at + 3]) << 24);
  };
  const auto swap32 = [](std::uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0xff00U) | ((v << 8) & 0xff0000U) | (v << 24);
  };
  if (size < 352)
    return 352;
  std::uint32_t sizeof_hdr = little32(0);
  const bool swapped = sizeof_hdr != 348 && sizeof_hdr != 540;
  if (swapped)
    sizeof_hdr = swap32(sizeof_hdr);
  if (sizeof_hdr == 348) {  // NIfTI-1: float vox_offset at byte 108
    std::uint32_t bits = little32(108);
    if (swapped)
      bits = swap32(bits);
    float offset = 0.0F;
    std::memcpy(&offset, &bits, sizeof offset);
    return offset >= 352.0F && offset < 1e12F ? static_cast<std::uint64_t>(offset) : 352;
  }
  if (sizeof_hdr == 540 && size >= 176) {  // NIfTI-2: int64 vox_offset at byte 168
    std::uint64_t offset = 0;
    for (int b = 7; b >= 0; --b)
      offset = (offset << 8) | header[168 + static_cast<std::size_t>(swapped ? 7 - b : b)];
    return offset >= 544 ? offset : 544;
  }
  return 352;
}

namespace {

// Voxel bytes as stored: dim[1..dim[0]] times bitpix / 8; 0 when the header's numbers
// cannot be a volume.
template <typename Dim>
std::uint64_t storedBytes(std::int64_t bitpix, const Dim& dim) {
  const std::int64_t axes = dim(0);
  if (axes < 1 || axes > 7 || bitpix <= 0 || bitpix % 8 != 0)
    return 0;
  std::uint64_t bytes = static_cast<std::uint64_t>(bitpix / 8);
  for (int d = 1; d <= axes; ++d) {
    const std::int64_t n = dim(d);
    if (n < 1 || static_cast<std::uint64_t>(n) > (1ULL << 40) / bytes)
      return 0;
    bytes *= static_cast<std::uint64_t>(n);
  }
  return bytes;
}

}  // namespace

std::optional<NiftiHeaderFacts> niftiHeaderFacts(const fs::path& file) {
  unsigned char header[544] = {};
  const std::size_t size = readNiftiHeaderBytes(file, startsWithGzip(file), header);
  if (size < 352)
    return std::nullopt;
  const auto bytesAt = [&](std::size_t at, std::size_t n, bool swapped) {
    std::uint64_t v = 0;
    for (std::size_t b = 0; b < n; ++b)
      v |= static_cast<std::uint64_t>(header[at + (swapped ? n - 1 - b : b)]) << (8 * b);
    return v;
  };
  NiftiHeaderFacts facts;
  std::uint64_t sizeof_hdr = bytesAt(0, 4, false);
  if (sizeof_hdr != 348 && sizeof_hdr != 540) {
    facts.big_endian = true;
    sizeof_hdr = bytesAt(0, 4, true);
  }
  if (sizeof_hdr == 348) {  // NIfTI-1: float scl_slope at 112, scl_inter at 116
    const auto f32 = [&](std::size_t at) {
      const auto bits = static_cast<std::uint32_t>(bytesAt(at, 4, facts.big_endian));
      float f = 0.0F;
      std::memcpy(&f, &bits, sizeof f);
      return static_cast<double>(f);
    };
    facts.scl_slope = f32(112);
    facts.scl_inter = f32(116);
    const auto i16 = [&](std::size_t at) {
      return static_cast<std::int16_t>(bytesAt(at, 2, facts.big_endian));
    };
    facts.stored_bytes = storedBytes(i16(72), [&](int d) { return i16(40 + 2 * d); });
  } else if (sizeof_hdr == 540 && size >= 544) {  // NIfTI-2: doubles at 176 and 184
    const auto f64 = [&](std::size_t at) {
      const std::uint64_t bits = bytesAt(at, 8, facts.big_endian);
      double d = 0.0;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    };
    facts.scl_slope = f64(176);
    facts.scl_inter = f64(184);
    const auto bitpix = static_cast<std::int16_t>(bytesAt(14, 2, facts.big_endian));
    facts.stored_bytes = storedBytes(bitpix, [&](int d) {
      return static_cast<std::int64_t>(
          bytesAt(16 + 8 * static_cast<std::size_t>(d), 8, facts.big_endian));
    });
  } else {
    return std::nullopt;
  }
  return facts;
}

ImageDataLayout imageDataLayout(const fs::path& file) {
  const std::string name = lower(file.filename().string());
  if (endsWith(name, ".nii") || endsWith(name, ".nii.gz"))
    return niftiLayout(file);
  if (endsWith(name, ".nrrd") || endsWith(name, ".nhdr"))
    return nrrdLayout(file);
  if (endsWith(name, ".mha") || endsWith(name, ".mhd"))
    return metaImageLayout(file);
  ImageDataLayout layout;  // an unknown name: at least a gzip stream can be checked
  if (startsWithGzip(file)) {
    layout.encoding = ImageDataLayout::Encoding::Gzip;
    layout.data_file = file;
  }
  return layout;
}

void requireImageDataFile(const fs::path& file) {
  const ImageDataLayout layout = imageDataLayout(file);
  std::error_code ec;
  if (!layout.data_file.empty() && !fs::is_regular_file(layout.data_file, ec))
    fail(file, "its data file " + layout.data_file.string() + " is not found");
}

void verifyImageData(const fs::path& file, std::uint64_t image_bytes) {
  const ImageDataLayout layout = imageDataLayout(file);
  if (layout.encoding == ImageDataLayout::Encoding::Other)
    return;
  std::error_code ec;
  if (!fs::is_regular_file(layout.data_file, ec))
    fail(file, "its data file " + layout.data_file.string() + " is not found");
  const std::uint64_t needed = layout.skip + image_bytes;
  if (layout.encoding == ImageDataLayout::Encoding::Raw) {
    const std::uint64_t size = fs::file_size(layout.data_file, ec);
    const std::uint64_t available =
        layout.at_end ? size : (size > layout.offset ? size - layout.offset : 0);
    if (!ec && available < needed) {
      const std::string where = layout.data_file == file
                                    ? " from byte " + std::to_string(layout.offset)
                                    : " in " + layout.data_file.string();
      fail(file, "is truncated: it holds " + std::to_string(available) + " bytes of voxel data" +
                     where + ", but its header promises " + std::to_string(needed));
    }
    return;
  }
  const std::uint64_t decoded = layout.encoding == ImageDataLayout::Encoding::Gzip
                                    ? verifyGzipData(layout.data_file, layout.offset)
                                    : verifyZlibData(layout.data_file, layout.offset);
  if (decoded < needed) {
    fail(file, "is truncated: its compressed data decode to " + std::to_string(decoded) +
                   " bytes, but its header promises " + std::to_string(needed));
  }
}

}  // namespace bullseye::pipeline
