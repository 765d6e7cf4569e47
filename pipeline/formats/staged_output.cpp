#include "formats/staged_output.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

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

// A string member of a JSON object, "" when missing or not a string (a damaged
// file must not throw here: it is simply not bullseye's).
std::string stringField(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool isBullseyeResults(const fs::path& file) {
  std::ifstream in(file);
  if (!in)
    return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && stringField(j, "format").rfind("bullseye-", 0) == 0;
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

// Takes the lock beside the destination, or throws naming the live holder. The
// lock is an flock(2) on .DEST.lock held for the run's life: the kernel (or NFS's
// lock manager) releases it when the process ends however it ends, so a lock file
// left by a dead run is simply locked again, and two runs can never both hold it.
// The file names the holder's pid and host for the message. Returns the open
// descriptor; `lock` is set to the file.
int takeLock(const fs::path& destination, fs::path& lock) {
  const fs::path parent = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
  lock = parent / ("." + destination.filename().string() + ".lock");
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == EACCES || errno == EROFS || errno == EPERM)
        throw InputError(destination.string() + ": cannot write beside it in " + parent.string() +
                         " (" + std::strerror(errno) + "); choose another --out");
      if (errno == ENOENT)
        throw InputError(destination.string() + ": its parent folder " + parent.string() +
                         " does not exist");
      throw OutputError("cannot create the lock " + lock.string() + ": " + std::strerror(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      char holder[128] = {};
      const ssize_t got = ::pread(fd, holder, sizeof holder - 1, 0);
      ::close(fd);
      if (error != EWOULDBLOCK)
        throw OutputError("cannot lock " + lock.string() + ": " + std::strerror(error));
      std::string who(holder, got > 0 ? static_cast<std::size_t>(got) : 0);
      who.erase(std::remove(who.begin(), who.end(), '\n'), who.end());
      throw InputError(destination.string() + ": another bullseye run (" +
                       (who.empty() ? std::string("pid unknown") : who) +
                       ") is writing it; wait for it or choose another --out (lock " +
                       lock.string() + ")");
    }
    // A run finishing removes the file while holding its lock: what we locked must
    // still be the file at that path, or we locked a removed one.
    struct stat held {};
    struct stat named {};
    if (::fstat(fd, &held) != 0 || ::stat(lock.c_str(), &named) != 0 ||
        held.st_ino != named.st_ino || held.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    const std::string who = "pid " + std::to_string(::getpid()) + " on " + host + "\n";
    errno = 0;
    const bool written = ::ftruncate(fd, 0) == 0 && ::pwrite(fd, who.data(), who.size(), 0) ==
                                                        static_cast<ssize_t>(who.size());
    if (!written) {
      const int error = errno;
      ::unlink(lock.c_str());  // ours: still locked by us
      ::close(fd);
      throw OutputError("cannot write the lock " + lock.string() + ": " +
                        (error != 0 ? std::strerror(error) : "short write"));
    }
    return fd;
  }
  throw OutputError("cannot take the lock " + lock.string() + ": it keeps being replaced");
}

bool processIsGone(const std::string& digits) {
  if (digits.empty() || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  return ::kill(static_cast<pid_t>(std::stol(digits)), 0) != 0 && errno == ESRCH;
}

// A run killed outright (SIGKILL, power loss) leaves its staging folder
// .NAME.partial-PID behind, and one killed inside commit() may leave the previous
// output in .NAME.previous-PID with no NAME. Called with the lock held, so no live
// run stages NAME; a folder of either pattern whose process is gone is a dead run's:
// the staging is removed, a previous output is put back when NAME is missing.
void clearDeadRuns(const fs::path& destination, const fs::path& own_staging) {
  const fs::path parent = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
  const std::string staging = "." + destination.filename().string() + ".partial-";
  const std::string previous = "." + destination.filename().string() + ".previous-";
  std::error_code ec;
  fs::directory_iterator it(parent, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const fs::path path = it->path();
    const std::string name = path.filename().string();
    std::error_code ignore;
    if (path == own_staging || it->is_symlink(ignore) || !it->is_directory(ignore))
      continue;
    if (name.rfind(staging, 0) == 0 && processIsGone(name.substr(staging.size()))) {
      fs::remove_all(path, ignore);
    } else if (name.rfind(previous, 0) == 0 && processIsGone(name.substr(previous.size()))) {
      if (!fs::exists(destination, ignore))
        fs::rename(path, destination, ignore);
      else
        fs::remove_all(path, ignore);
    }
  }
}

}  // namespace

namespace {

// Top-level names that bullseye outputs from before the manifest's entry list hold:
// a plan or demo, renders, a phantom, an experiment.
bool isKnownBullseyeName(const std::string& name) {
  static const std::set<std::string> known = {
      kOutputManifest,  "results.json",    "index.json",     "report.html",   "bullseye-demo.txt",
      "phantom.json",   "case.yaml",       "bullseye.log",   "renders",       "plans",
      "exports",        "phantom",         "runs",           "runs.csv",      "summary.csv",
      "summary.md",     "convergence.png", "dicom",          "ct.nii.gz",     "ct.nrrd",
      "airways.nii.gz", "lung.nii.gz",     "nodules.nii.gz", "vessels.nii.gz"};
  if (known.count(name) != 0)
    return true;
  for (const char* view : {"_bullseye.png", "_overview.png", "_slices.png", "_chart.png"}) {
    const std::string suffix = view;
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return true;
  }
  return false;
}

std::vector<std::string> entryNames(const fs::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

bool isBullseyePhantom(const fs::path& folder) {
  std::ifstream phantom(folder / "phantom.json");
  if (!phantom)
    return false;
  const nlohmann::json j = nlohmann::json::parse(phantom, nullptr, false);
  return j.is_object() && stringField(j, "generator") == "bullseye phantom";
}

}  // namespace

std::vector<std::string> foreignEntries(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    return {};
  const std::vector<std::string> names = entryNames(folder);
  if (names.empty())
    return {};
  std::vector<std::string> foreign;
  std::ifstream in(folder / kOutputManifest);
  const nlohmann::json manifest = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  const bool marked =
      manifest.is_object() && stringField(manifest, "format").rfind("bullseye-", 0) == 0;
  if (marked && manifest.contains("entries") && manifest["entries"].is_array()) {
    // Exactly what bullseye wrote there; anything added since is someone else's.
    std::set<std::string> written = {kOutputManifest};
    for (const auto& entry : manifest["entries"])
      if (entry.is_string())
        written.insert(entry.get<std::string>());
    for (const auto& name : names)
      if (written.count(name) == 0)
        foreign.push_back(name);
    return foreign;
  }
  // An earlier manifest, or an output from before the manifest: its mark, and only
  // names bullseye writes.
  const bool legacy = marked || fs::exists(folder / "bullseye-demo.txt", ec) ||
                      isBullseyeResults(folder / "results.json") ||
                      isBullseyeResults(folder / "index.json") || isBullseyePhantom(folder);
  for (const auto& name : names)
    if (!legacy || !isKnownBullseyeName(name))
      foreign.push_back(name);
  return foreign;
}

std::string manifestCommand(const fs::path& folder) {
  std::ifstream in(folder / kOutputManifest);
  if (!in)
    return "";
  const nlohmann::json manifest = nlohmann::json::parse(in, nullptr, false);
  if (!manifest.is_object() || stringField(manifest, "format").rfind("bullseye-output/", 0) != 0)
    return "";
  const auto command = manifest.find("command");
  return command != manifest.end() && command->is_string() ? command->get<std::string>() : "";
}

bool isReplaceableOutput(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder, ec))
    return true;
  if (!fs::is_directory(folder, ec))
    return false;
  return foreignEntries(folder).empty();
}

void requireReplaceableOutput(const fs::path& folder) {
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw InputError(folder.string() + ": exists and is not a folder; choose another --out");
  const std::vector<std::string> foreign = foreignEntries(folder);
  if (!foreign.empty()) {
    std::string named = foreign.front();
    if (foreign.size() > 1)
      named += " and " + std::to_string(foreign.size() - 1) + " more";
    throw InputError(folder.string() + ": holds files bullseye did not write (" + named +
                     "); choose another --out, or add --force to move it aside");
  }
}

std::vector<std::string> bullseyeEntries(const fs::path& folder) {
  std::vector<std::string> names = entryNames(folder);
  const std::vector<std::string> foreign = foreignEntries(folder);
  std::vector<std::string> own;
  std::set_difference(names.begin(), names.end(), foreign.begin(), foreign.end(),
                      std::back_inserter(own));
  return own;
}

void writeOutputManifest(const fs::path& folder, const std::string& command) {
  writeOutputManifest(folder, command, entryNames(folder));
}

void writeOutputManifest(const fs::path& folder, const std::string& command,
                         std::vector<std::string> entries) {
  std::sort(entries.begin(), entries.end());
  entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
  entries.erase(std::remove(entries.begin(), entries.end(), std::string(kOutputManifest)),
                entries.end());
  const nlohmann::json manifest = {{"format", "bullseye-output/1"},
                                   {"command", command},
                                   {"entries", entries},
                                   {"written_utc", utcStamp("%Y-%m-%dT%H:%M:%SZ")},
                                   {"version", softwareVersion()},
                                   {"note",
                                    "Written by bullseye; research use only. bullseye "
                                    "replaces this folder when asked to write here, "
                                    "unless it holds files not listed in entries."}};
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
  lock_fd_ = takeLock(destination_, lock_);
  registerForCleanup(lock_);
  staging_ = hiddenSibling(destination_, "partial");
  fs::remove_all(staging_, ec);
  clearDeadRuns(destination_, staging_);
  registerForCleanup(staging_);
  fs::create_directories(staging_, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(lock_, ignore);
    ::close(lock_fd_);
    unregisterForCleanup(lock_);
    unregisterForCleanup(staging_);
    throw InputError("cannot create the output folder " + staging_.string() + ": " + ec.message());
  }
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  if (!committed_)
    fs::remove_all(staging_, ec);
  // Removed while still locked, then released (takeLock checks for this).
  fs::remove(lock_, ec);
  ::close(lock_fd_);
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
      throw OutputError("cannot move " + destination_.string() + " aside: " + ec.message());
    moved_aside_ = aside;
  }
  const fs::path previous = hiddenSibling(destination_, "previous");
  fs::remove_all(previous, ec);
  const bool had_previous = fs::exists(destination_);
  if (had_previous) {
    fs::rename(destination_, previous, ec);
    if (ec)
      throw OutputError("cannot replace " + destination_.string() + ": " + ec.message());
  }
  fs::rename(staging_, destination_, ec);
  if (ec) {
    std::error_code restore;
    if (had_previous)
      fs::rename(previous, destination_, restore);
    throw OutputError("cannot move the finished output to " + destination_.string() + ": " +
                      ec.message());
  }
  committed_ = true;
  unregisterForCleanup(staging_);
  if (had_previous)
    fs::remove_all(previous, ec);  // bullseye's own earlier output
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
