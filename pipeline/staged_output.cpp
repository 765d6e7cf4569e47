#include "staged_output.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <nlohmann/json.hpp>

#include "errors.hpp"
#include "version.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {

fs::path hiddenSibling(const fs::path& path, const std::string& tag) {
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return parent / ("." + path.filename().string() + "." + tag + "-" + std::to_string(::getpid()));
}

std::string utcStamp(const char* format) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, format, std::gmtime(&now));
  return stamp;
}

bool isBullseyeResults(const fs::path& file) {
  std::ifstream in(file);
  if (!in)
    return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.value("format", "").rfind("bullseye-", 0) == 0;
}

// The cleanup registry, shared with the signal-handling thread.
std::mutex& registryMutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& registry() {
  static std::set<std::string> paths;
  return paths;
}

// Takes the lock beside the destination, or throws naming the live holder.
fs::path takeLock(const fs::path& destination) {
  const fs::path parent = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
  const fs::path lock = parent / ("." + destination.filename().string() + ".lock");
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(lock.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      const ssize_t written = ::write(fd, pid.data(), pid.size());
      ::close(fd);
      if (written != static_cast<ssize_t>(pid.size())) {
        std::error_code ec;
        fs::remove(lock, ec);
        throw std::runtime_error("cannot write the lock " + lock.string());
      }
      return lock;
    }
    if (errno == EACCES || errno == EROFS || errno == EPERM)
      throw InputError(destination.string() + ": cannot write beside it in " + parent.string() +
                       " (" + std::strerror(errno) + "); choose another --out");
    if (errno == ENOENT)
      throw InputError(destination.string() + ": its parent folder " + parent.string() +
                       " does not exist");
    if (errno != EEXIST)
      throw std::runtime_error("cannot create the lock " + lock.string() + ": " +
                               std::strerror(errno));
    long holder = 0;
    std::ifstream in(lock);
    in >> holder;
    if (holder > 0 && (::kill(static_cast<pid_t>(holder), 0) == 0 || errno == EPERM)) {
      throw InputError(destination.string() + ": another bullseye run (pid " +
                       std::to_string(holder) +
                       ") is writing it; wait for it or choose another "
                       "--out (lock " +
                       lock.string() + ")");
    }
    std::error_code ec;
    fs::remove(lock, ec);  // left by a process that is gone
  }
  throw std::runtime_error("cannot take the lock beside " + destination.string());
}

}  // namespace

bool isReplaceableOutput(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder, ec))
    return true;
  if (!fs::is_directory(folder, ec))
    return false;
  if (fs::is_empty(folder, ec))
    return true;
  if (fs::exists(folder / kOutputManifest, ec))
    return isBullseyeResults(folder / kOutputManifest);
  // Earlier outputs, from before the manifest: a demo, a plan, renders, a phantom.
  if (fs::exists(folder / "bullseye-demo.txt", ec) || isBullseyeResults(folder / "results.json") ||
      isBullseyeResults(folder / "index.json"))
    return true;
  std::ifstream phantom(folder / "phantom.json");
  if (!phantom)
    return false;
  const nlohmann::json j = nlohmann::json::parse(phantom, nullptr, false);
  return j.is_object() && j.value("generator", "") == "bullseye phantom";
}

void requireReplaceableOutput(const fs::path& folder) {
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw InputError(folder.string() + ": exists and is not a folder; choose another --out");
  if (!isReplaceableOutput(folder)) {
    throw InputError(folder.string() + ": holds files bullseye did not write (no " +
                     std::string(kOutputManifest) +
                     "); choose another --out, or add --force to move it aside");
  }
}

void writeOutputManifest(const fs::path& folder, const std::string& command) {
  const nlohmann::json manifest = {{"format", "bullseye-output/1"},
                                   {"command", command},
                                   {"written_utc", utcStamp("%Y-%m-%dT%H:%M:%SZ")},
                                   {"version", softwareVersion()},
                                   {"note",
                                    "Written by bullseye; research use only. bullseye "
                                    "replaces this folder when asked to write here."}};
  writeFileAtomically(folder / kOutputManifest, manifest.dump(2) + "\n");
}

StagedOutput::StagedOutput(fs::path destination, std::string command, bool force)
    : destination_(std::move(destination)), command_(std::move(command)), force_(force) {
  if (destination_.filename().empty())
    destination_ = destination_.parent_path();
  if (destination_.empty())
    throw InputError("output folder name is empty");
  destination_ = fs::absolute(destination_).lexically_normal();
  std::error_code ec;
  if (fs::exists(destination_, ec) && !fs::is_directory(destination_, ec))
    throw InputError(destination_.string() + ": exists and is not a folder; choose another --out");
  foreign_ = !isReplaceableOutput(destination_);
  if (foreign_ && !force_)
    requireReplaceableOutput(destination_);
  // Missing parent folders are made, as `mkdir -p` would.
  fs::create_directories(destination_.parent_path(), ec);
  if (ec) {
    throw InputError(destination_.string() + ": cannot create its parent folder " +
                     destination_.parent_path().string() + ": " + ec.message());
  }
  lock_ = takeLock(destination_);
  registerForCleanup(lock_);
  staging_ = hiddenSibling(destination_, "partial");
  fs::remove_all(staging_, ec);
  registerForCleanup(staging_);
  fs::create_directories(staging_, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(lock_, ignore);
    unregisterForCleanup(lock_);
    unregisterForCleanup(staging_);
    throw InputError("cannot create the output folder " + staging_.string() + ": " + ec.message());
  }
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  if (!committed_)
    fs::remove_all(staging_, ec);
  fs::remove(lock_, ec);
  unregisterForCleanup(staging_);
  unregisterForCleanup(lock_);
}

void StagedOutput::commit() {
  writeOutputManifest(staging_, command_);
  std::error_code ec;
  if (foreign_ && fs::exists(destination_, ec)) {
    // Never delete what bullseye did not write: move it aside under a new name.
    fs::path aside = destination_;
    aside += ".moved-" + utcStamp("%Y%m%d-%H%M%S");
    for (int n = 2; fs::exists(aside, ec); ++n) {
      aside = destination_;
      aside += ".moved-" + utcStamp("%Y%m%d-%H%M%S") + "-" + std::to_string(n);
    }
    fs::rename(destination_, aside, ec);
    if (ec)
      throw std::runtime_error("cannot move " + destination_.string() + " aside: " + ec.message());
    moved_aside_ = aside;
  }
  const fs::path previous = hiddenSibling(destination_, "previous");
  fs::remove_all(previous, ec);
  const bool had_previous = fs::exists(destination_);
  if (had_previous) {
    fs::rename(destination_, previous, ec);
    if (ec)
      throw std::runtime_error("cannot replace " + destination_.string() + ": " + ec.message());
  }
  fs::rename(staging_, destination_, ec);
  if (ec) {
    std::error_code restore;
    if (had_previous)
      fs::rename(previous, destination_, restore);
    throw std::runtime_error("cannot move the finished output to " + destination_.string() + ": " +
                             ec.message());
  }
  committed_ = true;
  unregisterForCleanup(staging_);
  if (had_previous)
    fs::remove_all(previous, ec);  // bullseye's own earlier output
}

void writeFileAtomically(const fs::path& file, const std::string& content) {
  const fs::path partial = hiddenSibling(file, "partial");
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write " + file.string());
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(partial, ec);
      throw std::runtime_error("cannot write " + file.string() + " (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(partial, file, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

void registerForCleanup(const fs::path& path) {
  const std::lock_guard<std::mutex> hold(registryMutex());
  registry().insert(path.string());
}

void unregisterForCleanup(const fs::path& path) {
  const std::lock_guard<std::mutex> hold(registryMutex());
  registry().erase(path.string());
}

void installInterruptCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::thread([signals] {
      int signal_number = 0;
      if (sigwait(&signals, &signal_number) != 0)
        return;
      {
        const std::lock_guard<std::mutex> hold(registryMutex());
        for (const std::string& path : registry()) {
          std::error_code ec;
          fs::remove_all(path, ec);
        }
      }
      // End as the signal would have: default action, delivered to this thread.
      ::signal(signal_number, SIG_DFL);
      sigset_t just;
      sigemptyset(&just);
      sigaddset(&just, signal_number);
      pthread_sigmask(SIG_UNBLOCK, &just, nullptr);
      ::raise(signal_number);
    }).detach();
  });
}

}  // namespace bullseye::pipeline
