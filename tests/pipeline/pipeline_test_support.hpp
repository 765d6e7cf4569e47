#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "errors.hpp"

namespace bullseye::pipeline::testing {

// A fresh folder under the build tree for one test process, removed afterwards.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = std::filesystem::path(BULLSEYE_TEST_OUTPUT_DIR) / "pipeline" /
            (name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void writeFile(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

inline std::string readBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A Med-RAD patient's case file (cases/medrad-patientN.yaml) with BULLSEYE_MEDRAD_DIR
// pointing at the data: $BULLSEYE_MEDRAD_DIR, else ../shared/data/medrad-lungs beside
// the repository. Empty when the patient's data is absent (the caller skips).
inline std::filesystem::path medradCase(int patient) {
  namespace fs = std::filesystem;
  const char* env = std::getenv("BULLSEYE_MEDRAD_DIR");
  const fs::path dir =
      env != nullptr && *env != '\0'
          ? fs::path(env)
          : (fs::path(BULLSEYE_SOURCE_DIR) / ".." / "shared" / "data" / "medrad-lungs")
                .lexically_normal();
  if (!fs::exists(dir / ("Patient" + std::to_string(patient)) / "bronchialTree.nii.gz"))
    return {};
  ::setenv("BULLSEYE_MEDRAD_DIR", dir.c_str(), 1);
  return fs::path(BULLSEYE_SOURCE_DIR) / "cases" /
         ("medrad-patient" + std::to_string(patient) + ".yaml");
}

// Runs `f`, expects an InputError whose message contains every `parts`. A failure
// is reported at the caller's line (GCC and Clang builtins).
template <typename F>
void expectInputError(F&& f, std::initializer_list<std::string> parts,
                      const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  try {
    f();
    ADD_FAILURE_AT(file, line) << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    if (message.find('\n') != std::string::npos)
      ADD_FAILURE_AT(file, line) << "message is not one line: " << message;
    for (const auto& part : parts) {
      if (message.find(part) == std::string::npos)
        ADD_FAILURE_AT(file, line) << "'" << part << "' missing from: " << message;
    }
  }
}

// The process's peak resident memory (Linux VmHWM), KiB; with `reset`, the peak is
// first set back to the current resident memory (clear_refs 5), so that a later call
// gives the peak of what ran in between. -1 where /proc does not tell.
inline long peakRssKiB(bool reset) {
  if (reset)
    std::ofstream("/proc/self/clear_refs") << "5";
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      long kib = -1;
      status >> kib;
      return kib;
    }
    status.ignore(1 << 20, '\n');
  }
  return -1;
}

}  // namespace bullseye::pipeline::testing
