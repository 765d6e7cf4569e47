#include "ingest/seg_nrrd_header.hpp"

#include <map>
#include <stdexcept>

#include "errors.hpp"

namespace bullseye::pipeline {

namespace {

// Key/value pairs ("key:=value") of a NRRD header; fields are skipped.
std::map<std::string, std::string> nrrdKeyValues(std::istream& in, const std::string& source) {
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD", 0) != 0)
    throw InputError(source + ": not a NRRD file");
  std::map<std::string, std::string> pairs;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty())
      break;  // end of the header
    if (line[0] == '#')
      continue;
    const auto kv = line.find(":=");
    if (kv != std::string::npos)
      pairs[line.substr(0, kv)] = line.substr(kv + 2);
  }
  return pairs;
}

int intValue(const std::string& source, const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const int v = std::stoi(text, &used);
    if (used == text.size())
      return v;
  } catch (const std::exception&) {
  }
  throw InputError(source + ": header key " + key + " is not an integer: '" + text + "'");
}

}  // namespace

std::vector<SegmentInfo> parseSegmentHeader(std::istream& in, const std::string& source) {
  const auto pairs = nrrdKeyValues(in, source);
  std::vector<SegmentInfo> segments;
  for (int n = 0;; ++n) {
    const std::string prefix = "Segment" + std::to_string(n) + "_";
    const auto name = pairs.find(prefix + "Name");
    const auto id = pairs.find(prefix + "ID");
    if (name == pairs.end() && id == pairs.end())
      break;
    SegmentInfo s;
    s.id = id != pairs.end() ? id->second : "Segment_" + std::to_string(n);
    s.name = name != pairs.end() ? name->second : s.id;
    const auto value = pairs.find(prefix + "LabelValue");
    s.label_value =
        value != pairs.end() ? intValue(source, prefix + "LabelValue", value->second) : 1;
    // Files before Slicer 4.11 keep one segment per layer and have no Layer key.
    const auto layer = pairs.find(prefix + "Layer");
    s.layer = layer != pairs.end() ? intValue(source, prefix + "Layer", layer->second) : n;
    segments.push_back(s);
  }
  if (segments.empty())
    throw InputError(source +
                     ": no Segment0_Name in the NRRD header: not a 3D Slicer segmentation");
  return segments;
}

}  // namespace bullseye::pipeline
