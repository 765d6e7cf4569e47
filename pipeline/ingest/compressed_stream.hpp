#pragma once

#include <cstdint>
#include <filesystem>

namespace bullseye::pipeline {

// Input integrity for compressed images: readers such as ITK's NIfTI and NRRD IO
// accept a gzip stream cut short or with damaged bytes and return what they could
// decode (a label map with half its vessels, issue 12). These checks decode the
// whole stream first.

// Verifies that `file` from byte `offset` on is complete gzip data: every member
// decodes, its CRC-32 and length trailer match, and nothing but further members
// follow. Throws bullseye::InputError naming the file and what is wrong (truncated,
// corrupt, trailing bytes). Returns the decoded size in bytes.
std::uint64_t verifyGzipData(const std::filesystem::path& file, std::uint64_t offset = 0);

// Whether the file starts (at `offset`) with the gzip magic bytes 1f 8b.
bool startsWithGzip(const std::filesystem::path& file, std::uint64_t offset = 0);

// verifyGzipData that also keeps decoded bytes [begin, begin + length) in `keep`
// (length bytes; what the stream does not reach stays as it was): one decode both
// checks the stream and yields the voxels. Returns the decoded size in bytes. Asking
// for the whole stream (begin 0, length its decoded size) is the fast way: one gzip
// member is then decoded in one piece (libdeflate).
std::uint64_t decodeGzipData(const std::filesystem::path& file, std::uint64_t offset,
                             std::uint64_t begin, std::uint64_t length, unsigned char* keep);

// The same for one zlib stream (MetaImage's CompressedData), checked by its Adler-32.
std::uint64_t verifyZlibData(const std::filesystem::path& file, std::uint64_t offset = 0);

}  // namespace bullseye::pipeline
