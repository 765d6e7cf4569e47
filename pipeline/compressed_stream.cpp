#include "compressed_stream.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <string>
#include <vector>

#include "errors.hpp"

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

}  // namespace

bool startsWithGzip(const fs::path& file, std::uint64_t offset) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  unsigned char magic[2] = {0, 0};
  in.read(reinterpret_cast<char*>(magic), 2);
  return in.gcount() == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
}

std::uint64_t verifyGzipData(const fs::path& file, std::uint64_t offset) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    fail(file, "cannot open");
  in.seekg(static_cast<std::streamoff>(offset));
  z_stream stream{};
  // 16 + MAX_WBITS: gzip framing, whose CRC-32 and length zlib checks at the end.
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK)
    fail(file, "cannot start the gzip decoder");
  std::vector<unsigned char> input(1 << 18);
  std::vector<unsigned char> output(1 << 20);
  std::uint64_t decoded = 0;
  std::uint64_t members = 0;
  bool in_member = false;
  int status = Z_OK;
  for (;;) {
    if (stream.avail_in == 0) {
      in.read(reinterpret_cast<char*>(input.data()), static_cast<std::streamsize>(input.size()));
      stream.next_in = input.data();
      stream.avail_in = static_cast<uInt>(in.gcount());
      if (stream.avail_in == 0)
        break;
    }
    if (!in_member) {
      // Between members only another member may follow (or padding zeros, which
      // some writers add); anything else is damage.
      if (members > 0 && stream.next_in[0] == 0) {
        ++stream.next_in;
        --stream.avail_in;
        continue;
      }
      in_member = true;
    }
    stream.next_out = output.data();
    stream.avail_out = static_cast<uInt>(output.size());
    status = inflate(&stream, Z_NO_FLUSH);
    decoded += output.size() - stream.avail_out;
    if (status == Z_STREAM_END) {
      ++members;
      in_member = false;
      inflateReset(&stream);
      continue;
    }
    if (status == Z_DATA_ERROR) {
      const std::string message = stream.msg != nullptr ? stream.msg : "invalid data";
      inflateEnd(&stream);
      fail(file, "compressed data is corrupt after " + std::to_string(decoded) +
                     " decoded bytes (gzip: " + message + ")");
    }
    if (status != Z_OK && status != Z_BUF_ERROR) {
      inflateEnd(&stream);
      fail(file, "cannot decode the gzip data (zlib status " + std::to_string(status) + ")");
    }
  }
  inflateEnd(&stream);
  if (in_member || members == 0) {
    fail(file, "compressed data is truncated: the gzip stream ends after " +
                   std::to_string(decoded) + " decoded bytes, before its end marker");
  }
  return decoded;
}

void verifyCompressedImage(const fs::path& file) {
  const std::string name = lower(file.filename().string());
  const bool nrrd =
      name.size() >= 5 && (name.rfind(".nrrd") == name.size() - 5 ||
                           (name.size() >= 5 && name.rfind(".nhdr") == name.size() - 5));
  if (!nrrd) {
    if (startsWithGzip(file))
      verifyGzipData(file);
    return;
  }
  // NRRD: a text header up to the first empty line, then the data (attached) or a
  // separate data file.
  std::ifstream in(file, std::ios::binary);
  if (!in)
    fail(file, "cannot open");
  std::string line;
  std::string encoding;
  std::string data_file;
  std::uint64_t offset = 0;
  bool ended = false;
  while (std::getline(in, line)) {
    offset += line.size() + 1;
    const std::string text = trim(line);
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
    std::string value = trim(text.substr(colon + 1));
    if (!value.empty() && value[0] == '=')
      continue;  // key:=value pairs are metadata
    if (key == "encoding")
      encoding = lower(value);
    else if (key == "data file" || key == "datafile")
      data_file = value;
  }
  if (encoding != "gzip" && encoding != "gz")
    return;
  if (!data_file.empty()) {
    if (data_file.rfind("LIST", 0) == 0 || data_file.find('%') != std::string::npos)
      return;  // lists and patterns of files: left to the reader
    fs::path data = data_file;
    if (data.is_relative())
      data = file.parent_path() / data;
    verifyGzipData(data);
    return;
  }
  if (!ended)
    fail(file, "NRRD header has no end (no empty line before the data)");
  verifyGzipData(file, offset);
}

}  // namespace bullseye::pipeline
