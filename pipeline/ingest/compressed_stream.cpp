#include "ingest/compressed_stream.hpp"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "errors.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw InputError(file.string() + ": " + what);
}

}  // namespace

bool startsWithGzip(const fs::path& file, std::uint64_t offset) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  unsigned char magic[2] = {0, 0};
  in.read(reinterpret_cast<char*>(magic), 2);
  return in.gcount() == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
}

namespace {

// Decoded bytes [begin, begin + length) go to `keep` (the rest is only checked).
struct DecodedRange {
  std::uint64_t begin = 0;
  std::uint64_t length = 0;
  unsigned char* keep = nullptr;
};

// Copies what of decoded[at, at + n) falls in the range.
void keepOverlap(const DecodedRange& range, std::uint64_t at, const unsigned char* decoded,
                 std::size_t n) {
  if (range.keep == nullptr)
    return;
  const std::uint64_t from = std::max(at, range.begin);
  const std::uint64_t to = std::min<std::uint64_t>(at + n, range.begin + range.length);
  if (from < to)
    std::memcpy(range.keep + (from - range.begin), decoded + (from - at), to - from);
}

// Decodes `file` from `offset` on: gzip members (16 + MAX_WBITS: zlib checks each
// member's CRC-32 and length) or one zlib stream (MAX_WBITS: its Adler-32).
std::uint64_t decodeDeflateData(const fs::path& file, std::uint64_t offset, bool gzip,
                                const DecodedRange& range) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    fail(file, "cannot open");
  in.seekg(static_cast<std::streamoff>(offset));
  z_stream stream{};
  const char* framing = gzip ? "gzip" : "zlib";
  if (inflateInit2(&stream, gzip ? 16 + MAX_WBITS : MAX_WBITS) != Z_OK)
    fail(file, std::string("cannot start the ") + framing + " decoder");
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
      // Between gzip members only another member may follow (or padding zeros,
      // which some writers add); anything else is damage. A zlib stream is one.
      if (members > 0 && !gzip) {
        inflateEnd(&stream);
        fail(file, "compressed data is followed by " + std::to_string(stream.avail_in) +
                       " or more bytes that are not part of it");
      }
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
    const std::size_t produced = output.size() - stream.avail_out;
    keepOverlap(range, decoded, output.data(), produced);
    decoded += produced;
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
                     " decoded bytes (" + framing + ": " + message + ")");
    }
    if (status != Z_OK && status != Z_BUF_ERROR) {
      inflateEnd(&stream);
      fail(file, std::string("cannot decode the ") + framing + " data (zlib status " +
                     std::to_string(status) + ")");
    }
  }
  inflateEnd(&stream);
  if (in_member || members == 0) {
    fail(file, std::string("compressed data is truncated: the ") + framing + " stream ends after " +
                   std::to_string(decoded) + " decoded bytes, before its end marker");
  }
  return decoded;
}

}  // namespace

std::uint64_t verifyGzipData(const fs::path& file, std::uint64_t offset) {
  return decodeDeflateData(file, offset, true, {});
}

std::uint64_t verifyZlibData(const fs::path& file, std::uint64_t offset) {
  return decodeDeflateData(file, offset, false, {});
}

namespace {

// The common case, fast: the file from `offset` on is one gzip member whose length
// trailer says `length` bytes. libdeflate decodes a whole buffer 10-30x faster than
// zlib's streaming inflate on label maps, and checks the same CRC-32 and length.
// False for anything else (several members, trailing bytes, damage): the streaming
// decoder then handles it and names what is wrong.
bool decodeWholeGzipMember(const fs::path& file, std::uint64_t offset, std::uint64_t length,
                           unsigned char* out) {
  constexpr std::uint64_t kSmallestMember = 18;  // 10-byte header, empty block, trailer
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size < offset + kSmallestMember)
    return false;
  std::vector<unsigned char> compressed(static_cast<std::size_t>(size - offset));
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(compressed.data()),
          static_cast<std::streamsize>(compressed.size()));
  if (static_cast<std::size_t>(in.gcount()) != compressed.size())
    return false;
  const unsigned char* trailer = compressed.data() + compressed.size() - 4;
  const std::uint32_t stored_length =
      static_cast<std::uint32_t>(trailer[0]) | static_cast<std::uint32_t>(trailer[1]) << 8 |
      static_cast<std::uint32_t>(trailer[2]) << 16 | static_cast<std::uint32_t>(trailer[3]) << 24;
  if (stored_length != static_cast<std::uint32_t>(length))
    return false;
  std::unique_ptr<libdeflate_decompressor, decltype(&libdeflate_free_decompressor)> decoder(
      libdeflate_alloc_decompressor(), &libdeflate_free_decompressor);
  if (!decoder)
    return false;
  std::size_t consumed = 0;
  std::size_t produced = 0;
  const libdeflate_result result =
      libdeflate_gzip_decompress_ex(decoder.get(), compressed.data(), compressed.size(), out,
                                    static_cast<std::size_t>(length), &consumed, &produced);
  return result == LIBDEFLATE_SUCCESS && consumed == compressed.size() && produced == length;
}

}  // namespace

std::uint64_t decodeGzipData(const fs::path& file, std::uint64_t offset, std::uint64_t begin,
                             std::uint64_t length, unsigned char* keep) {
  if (begin == 0 && keep != nullptr && decodeWholeGzipMember(file, offset, length, keep))
    return length;
  return decodeDeflateData(file, offset, true, {begin, length, keep});
}

}  // namespace bullseye::pipeline
