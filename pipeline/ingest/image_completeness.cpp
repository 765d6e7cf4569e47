#include "ingest/image_completeness.hpp"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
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

ImageDataLayout niftiLayout(const fs::path& file) {
  ImageDataLayout layout;
  layout.data_file = file;
  unsigned char header[544] = {};
  std::size_t size = 0;
  if (startsWithGzip(file)) {
    layout.encoding = ImageDataLayout::Encoding::Gzip;
    gzFile gz = gzopen(file.c_str(), "rb");
    if (gz != nullptr) {
      const int n = gzread(gz, header, sizeof header);
      size = n > 0 ? static_cast<std::size_t>(n) : 0;
      gzclose(gz);
    }
    layout.skip = niftiDataOffset(header, size);
  } else {
    layout.encoding = ImageDataLayout::Encoding::Raw;
    std::ifstream in(file, std::ios::binary);
    in.read(reinterpret_cast<char*>(header), sizeof header);
    size = static_cast<std::size_t>(in.gcount());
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
