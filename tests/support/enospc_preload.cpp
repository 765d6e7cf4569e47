// An LD_PRELOAD fault injector for the disk-full tests (issue 12), where no small
// file system can be mounted: once BULLSEYE_TEST_ENOSPC_AFTER bytes have been
// written to files under BULLSEYE_TEST_ENOSPC_UNDER, every further write there fails
// with ENOSPC, as a full disk's would. It intercepts the calls that reach the C
// library through its exported symbols: write, writev, pwrite, fwrite (C++ streams,
// libpng, ITK, VTK). Test support only; never linked into bullseye.
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

std::atomic<long long> written{0};

// Whether fd is a regular file under the watched folder.
bool watched(int fd) {
  static const char* under = std::getenv("BULLSEYE_TEST_ENOSPC_UNDER");
  if (under == nullptr || *under == '\0' || fd < 0)
    return false;
  char link[64];
  std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  char target[4096];
  const ssize_t n = readlink(link, target, sizeof target - 1);
  if (n <= 0)
    return false;
  target[n] = '\0';
  return std::strncmp(target, under, std::strlen(under)) == 0;
}

// True when `bytes` more may be written to fd; false (errno = ENOSPC) when the
// budget is spent.
bool allow(int fd, long long bytes) {
  static const long long budget = [] {
    const char* after = std::getenv("BULLSEYE_TEST_ENOSPC_AFTER");
    return after != nullptr ? std::atoll(after) : -1LL;
  }();
  if (budget < 0 || bytes <= 0 || !watched(fd))
    return true;
  if (written.fetch_add(bytes) + bytes <= budget)
    return true;
  errno = ENOSPC;
  return false;
}

template <typename F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buffer, size_t count) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  if (!allow(fd, static_cast<long long>(count)))
    return -1;
  return real(fd, buffer, count);
}

ssize_t writev(int fd, const struct iovec* vector, int count) {
  static const auto real = next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  long long bytes = 0;
  for (int i = 0; i < count; ++i)
    bytes += static_cast<long long>(vector[i].iov_len);
  if (!allow(fd, bytes))
    return -1;
  return real(fd, vector, count);
}

ssize_t pwrite(int fd, const void* buffer, size_t count, off_t offset) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  if (!allow(fd, static_cast<long long>(count)))
    return -1;
  return real(fd, buffer, count, offset);
}

ssize_t pwrite64(int fd, const void* buffer, size_t count, off_t offset) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite64");
  if (!allow(fd, static_cast<long long>(count)))
    return -1;
  return real(fd, buffer, count, offset);
}

size_t fwrite(const void* buffer, size_t size, size_t count, FILE* stream) {
  static const auto real = next<size_t (*)(const void*, size_t, size_t, FILE*)>("fwrite");
  if (!allow(fileno(stream), static_cast<long long>(size * count)))
    return 0;
  return real(buffer, size, count, stream);
}

}  // extern "C"
