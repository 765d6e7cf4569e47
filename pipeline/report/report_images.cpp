#include "report/report_images.hpp"

#include <fstream>
#include <sstream>

namespace bullseye::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool isPlainFileName(const std::string& name) {
  if (name.empty() || name == "." || name == "..")
    return false;
  return name.find('/') == std::string::npos && name.find('\\') == std::string::npos;
}

bool readFile(const fs::path& file, std::string& bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  bytes = buffer.str();
  return static_cast<bool>(in) || in.eof();
}

bool isPng(const std::string& bytes) {
  static const char kSignature[] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  return bytes.size() > sizeof kSignature &&
         bytes.compare(0, sizeof kSignature, kSignature, sizeof kSignature) == 0;
}

}  // namespace

const std::string* ReportImages::find(const std::string& target, const std::string& view) const {
  const auto t = data_uris.find(target);
  if (t == data_uris.end())
    return nullptr;
  const auto v = t->second.find(view);
  return v == t->second.end() ? nullptr : &v->second;
}

std::string base64Encode(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2)
      v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string dataUri(const std::string& mime, const std::string& bytes) {
  return "data:" + mime + ";base64," + base64Encode(bytes);
}

ReportImages loadReportImages(const json& index, const fs::path& renders_dir) {
  ReportImages images;
  if (!index.is_object() || index.value("format", std::string()) != "bullseye-renders/1" ||
      !index.contains("targets") || !index["targets"].is_array()) {
    images.note = "the render index is not in the format bullseye-renders/1";
    return images;
  }
  for (const json& target : index["targets"]) {
    if (!target.is_object() || !target.contains("name") || !target["name"].is_string() ||
        !target.contains("views") || !target["views"].is_object())
      continue;
    auto& views = images.data_uris[target["name"].get<std::string>()];
    for (const auto& [view, file] : target["views"].items()) {
      if (!file.is_string() || !isPlainFileName(file.get<std::string>()))
        continue;
      std::string bytes;
      if (readFile(renders_dir / file.get<std::string>(), bytes) && isPng(bytes))
        views[view] = dataUri("image/png", bytes);
    }
    const json* scene_file = target.contains("scene_3d") ? &target["scene_3d"] : nullptr;
    std::string text;
    if (scene_file && scene_file->is_string() && isPlainFileName(scene_file->get<std::string>()) &&
        readFile(renders_dir / scene_file->get<std::string>(), text)) {
      const json scene = json::parse(text, nullptr, /*allow_exceptions=*/false);
      if (scene.is_object() && scene.value("format", json()) == "bullseye-scene/1") {
        std::string safe;
        for (const char c : scene.dump())
          safe += c == '<' ? std::string("\\u003c") : std::string(1, c);
        images.scenes[target["name"].get<std::string>()] = std::move(safe);
      }
    }
  }
  return images;
}

ReportImages loadReportImages(const fs::path& renders_dir) {
  ReportImages images;
  if (renders_dir.empty()) {
    images.note = "no images were rendered";
    return images;
  }
  const fs::path index_file = renders_dir / "index.json";
  std::string text;
  std::error_code ec;
  if (!fs::exists(index_file, ec) || !readFile(index_file, text)) {
    images.note = "no images were rendered";
    return images;
  }
  const json index = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (index.is_discarded()) {
    images.note = "the render index is not valid JSON";
    return images;
  }
  return loadReportImages(index, renders_dir);
}

}  // namespace bullseye::pipeline
