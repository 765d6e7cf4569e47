#pragma once

#include <filesystem>
#include <string>

namespace bullseye::pipeline {

// An output folder written all-or-nothing: everything goes into a hidden staging
// folder beside the destination, and commit() renames it into place. An existing
// destination is replaced only by a complete new one; a run that fails or is
// interrupted before commit() leaves the destination as it was (the destructor
// removes the staging folder).
class StagedOutput {
 public:
  explicit StagedOutput(std::filesystem::path destination);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  // Where to write now.
  const std::filesystem::path& dir() const { return staging_; }
  const std::filesystem::path& destination() const { return destination_; }
  // Moves the staging folder to the destination; throws std::runtime_error naming
  // the folder when it cannot.
  void commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

// Writes a file through a temporary sibling and a rename: readers never see half of it.
void writeFileAtomically(const std::filesystem::path& file, const std::string& content);

}  // namespace bullseye::pipeline
