#pragma once

#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace bullseye::pipeline {

// The images the renderer wrote for a result ("bullseye-renders/1", DIR/index.json):
// per target name, per view ("bullseye", "overview", "slices", "chart", ...), the PNG
// as a data URI ready to embed. Views the index does not list, or whose file is
// missing or not a PNG, are absent: the report shows "image not rendered" for them.
struct ReportImages {
  std::map<std::string, std::map<std::string, std::string>> data_uris;
  std::string note;  // why there are no images at all (no index, unreadable index), or empty
  // Per target name: its 3D scene ("bullseye-scene/1", report/scene_3d.hpp) as JSON
  // text safe inside an HTML <script> element (every '<' escaped as \u003c).
  std::map<std::string, std::string> scenes;

  const std::string* find(const std::string& target, const std::string& view) const;
};

// Reads DIR/index.json and the PNGs it names. An absent folder or index gives no
// images (with a note), never an error: a report without pictures is still a report.
// File names must be plain names inside DIR (no folders, no ".."); others are skipped.
ReportImages loadReportImages(const std::filesystem::path& renders_dir);
// The same from an index already in memory (as renderResults returns it).
ReportImages loadReportImages(const nlohmann::json& index,
                              const std::filesystem::path& renders_dir);

// RFC 4648 base64 (with padding), and "data:<mime>;base64,<...>".
std::string base64Encode(const std::string& bytes);
std::string dataUri(const std::string& mime, const std::string& bytes);

}  // namespace bullseye::pipeline
