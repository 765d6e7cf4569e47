#include "staged_output.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <system_error>

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {
fs::path hiddenSibling(const fs::path& path, const std::string& tag) {
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return parent / ("." + path.filename().string() + "." + tag + "-" + std::to_string(::getpid()));
}
}  // namespace

StagedOutput::StagedOutput(fs::path destination) : destination_(std::move(destination)) {
  if (destination_.filename().empty())
    destination_ = destination_.parent_path();
  if (destination_.empty())
    throw std::runtime_error("output folder name is empty");
  staging_ = hiddenSibling(destination_, "partial");
  std::error_code ec;
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec)
    throw std::runtime_error("cannot create output folder " + staging_.string() + ": " +
                             ec.message());
}

StagedOutput::~StagedOutput() {
  if (committed_)
    return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedOutput::commit() {
  std::error_code ec;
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
  if (had_previous)
    fs::remove_all(previous, ec);
}

void writeFileAtomically(const fs::path& file, const std::string& content) {
  const fs::path partial = hiddenSibling(file, "partial");
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write " + file.string());
    out << content;
    out.flush();
    if (!out)
      throw std::runtime_error("cannot write " + file.string() + " (disk full?)");
  }
  std::error_code ec;
  fs::rename(partial, file, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

}  // namespace bullseye::pipeline
