#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "file_output.hpp"

namespace bullseye::pipeline {

// The one output-folder policy of every bullseye command that writes a folder.
//
// - Every such folder carries a manifest, bullseye-output.json (format, command,
//   time, version, and the entries bullseye wrote at its top level). A destination
//   is replaced only if it is missing, empty, or holds nothing but the entries its
//   manifest lists (an earlier bullseye output without that list: its mark, a
//   bullseye-demo.txt, a bullseye results.json or renders index.json, or a bullseye
//   phantom.json, and only names bullseye writes). Anything else is refused with
//   bullseye::InputError (exit 2) naming the folder and a foreign entry; with `force`
//   it is moved aside to a sibling DEST.moved-YYYYmmdd-HHMMSS at commit, never
//   deleted.
// - A lock beside the destination (an flock on .DEST.lock, which names the writer's
//   pid and host) keeps two runs from writing the same destination at once: the
//   second is refused while the first runs; the lock of a run that ended, however
//   it ended, is free. The holder clears what dead runs left: their staging
//   folders, and a previous output left aside by a run killed while committing.
// - Everything is written into a hidden staging folder beside the destination, and
//   commit() renames it into place: a run that fails or is interrupted before
//   commit() leaves the destination as it was. The destructor removes the staging
//   folder and the lock; SIGINT and SIGTERM do the same (registerForCleanup).
// - A parent folder that cannot be written to is bad input (exit 2).
class StagedOutput {
 public:
  StagedOutput(std::filesystem::path destination, std::string command, bool force = false);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  // Where to write now.
  const std::filesystem::path& dir() const { return staging_; }
  const std::filesystem::path& destination() const { return destination_; }
  // Writes the manifest and moves the staging folder to the destination (moving a
  // foreign one aside first, with force); throws std::runtime_error naming the
  // folder when it cannot.
  void commit();
  // Where a foreign destination was moved by commit(), if it was.
  const std::filesystem::path& movedAside() const { return moved_aside_; }

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  std::filesystem::path lock_;
  int lock_fd_ = -1;  // holds the flock
  std::string command_;
  bool force_ = false;
  bool foreign_ = false;
  bool committed_ = false;
  std::filesystem::path moved_aside_;
};

inline constexpr const char* kOutputManifest = "bullseye-output.json";

// Whether `folder` is one bullseye may replace: missing, empty, or bullseye's own.
bool isReplaceableOutput(const std::filesystem::path& folder);
// The top-level entries of `folder` that bullseye did not write (sorted); all of
// them when it carries no bullseye mark; none for a missing or empty folder.
std::vector<std::string> foreignEntries(const std::filesystem::path& folder);

// The command recorded in the folder's manifest; empty when it has none.
std::string manifestCommand(const std::filesystem::path& folder);

// Throws bullseye::InputError naming the folder unless isReplaceableOutput; for
// commands that write into their folder in place (a resumable experiment).
void requireReplaceableOutput(const std::filesystem::path& folder);

// Writes the manifest into `folder` (atomically), listing its entries as they are now:
// for a staging folder, when it is complete.
void writeOutputManifest(const std::filesystem::path& folder, const std::string& command);
// The same with the entries given: for a folder written in place, which may hold
// entries of someone else's.
void writeOutputManifest(const std::filesystem::path& folder, const std::string& command,
                         std::vector<std::string> entries);
// The entries of `folder` that bullseye wrote (its entries less foreignEntries).
std::vector<std::string> bullseyeEntries(const std::filesystem::path& folder);

// Writing one file completely or not at all lives in the core (file_output.hpp);
// the commands reach it here.
using bullseye::finishWriting;
using bullseye::writeFileAtomically;

// SIGINT, SIGTERM and SIGHUP remove the registered paths (staging folders, locks)
// before the process ends with the signal. installInterruptCleanup() must run in
// main before any other thread starts: it blocks those signals in every thread and
// handles them on one of its own.
void installInterruptCleanup();
void registerForCleanup(const std::filesystem::path& path);
void unregisterForCleanup(const std::filesystem::path& path);

}  // namespace bullseye::pipeline
