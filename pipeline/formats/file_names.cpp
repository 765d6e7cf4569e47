#include "formats/file_names.hpp"

#include <set>

namespace bullseye::pipeline {

namespace {
constexpr std::size_t kMaxStem = 80;
}

std::string fileStem(const std::string& name) {
  std::string out;
  for (const char c : name) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_';
    out += keep ? c : '_';
    if (out.size() == kMaxStem)
      break;
  }
  return out.empty() ? "target" : out;
}

std::vector<std::string> uniqueFileStems(const std::vector<std::string>& names) {
  std::vector<std::string> stems;
  stems.reserve(names.size());
  // Every name's own stem is reserved first, so a suffixed one never takes it.
  std::multiset<std::string> own;
  for (const auto& name : names)
    own.insert(fileStem(name));
  std::set<std::string> used;
  for (const auto& name : names) {
    const std::string base = fileStem(name);
    std::string stem = base;
    for (int n = 2; used.count(stem) != 0 || (stem != base && own.count(stem) != 0); ++n)
      stem = base + "-" + std::to_string(n);
    used.insert(stem);
    stems.push_back(stem);
  }
  return stems;
}

}  // namespace bullseye::pipeline
