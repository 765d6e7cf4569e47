#include "file_output.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <functional>
#include <random>
#include <system_error>
#include <thread>

#include "errors.hpp"

namespace bullseye {

namespace fs = std::filesystem;

namespace {

// Unique among every writer: a random token drawn once per process (two processes
// may write the same file, e.g. one cache entry), the thread, and a counter.
fs::path partialSibling(const fs::path& file) {
  static std::atomic<unsigned long> counter{0};
  static const unsigned long long process_token = [] {
    std::random_device device;
    return (static_cast<unsigned long long>(device()) << 32) ^ device();
  }();
  const std::size_t thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  return parent / ("." + file.filename().string() + ".partial-" +
                   std::to_string(process_token % 1000000007ULL) + "-" +
                   std::to_string(thread % 100000) + "-" + std::to_string(counter++));
}

}  // namespace

void finishWriting(std::ofstream& out, const fs::path& file) {
  // errno as the first failed write left it; a later call may overwrite it.
  int error = !out ? errno : 0;
  if (out) {
    errno = 0;
    out.flush();
    if (!out)
      error = errno;
  }
  const bool written = static_cast<bool>(out);
  errno = 0;
  out.close();
  if (!out && error == 0)
    error = errno;
  if (!written || !out) {
    throw OutputError("cannot write " + file.string() + ": " +
                      (error != 0 ? std::strerror(error) : "write failed"));
  }
}

void writeFileAtomically(const fs::path& file, const unsigned char* bytes, std::size_t size) {
  const fs::path partial = partialSibling(file);
  try {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out)
      throw OutputError("cannot write " + file.string() + ": " + std::strerror(errno));
    out.write(reinterpret_cast<const char*>(bytes), static_cast<std::streamsize>(size));
    finishWriting(out, file);
  } catch (...) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(partial, file, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(partial, ignore);
    throw OutputError("cannot write " + file.string() + ": " + ec.message());
  }
}

void writeFileAtomically(const fs::path& file, const std::string& content) {
  writeFileAtomically(file, reinterpret_cast<const unsigned char*>(content.data()), content.size());
}

}  // namespace bullseye
