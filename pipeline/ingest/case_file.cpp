#include "ingest/case_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "errors.hpp"
#include "formats/plan_options.hpp"

#ifndef BULLSEYE_SOURCE_DIR
#define BULLSEYE_SOURCE_DIR "."
#endif

namespace bullseye::pipeline {

namespace fs = std::filesystem;

std::string LabelSource::describe() const {
  return segment.empty() ? file.string() : file.string() + " (segment '" + segment + "')";
}

std::string LobeSource::describe() const {
  return label_value == 0 ? source.describe()
                          : source.describe() + " (label " + std::to_string(label_value) + ")";
}

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_distance = std::max(2, static_cast<int>(word.size()) / 3) + 1;
  for (const auto& c : candidates) {
    // A candidate that extends the word ("r_min" -> "r_min_mm") counts as close.
    const bool extends = word.size() >= 3 && c.rfind(word, 0) == 0;
    const int d = extends ? 1 : editDistance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

std::string expandEnvironment(const std::string& text, const std::string& where) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] != '$' || i + 1 >= text.size() || text[i + 1] != '{') {
      out += text[i++];
      continue;
    }
    const std::size_t close = text.find('}', i + 2);
    if (close == std::string::npos)
      throw InputError(where + ": unclosed '${' in '" + text + "'");
    const std::string inner = text.substr(i + 2, close - i - 2);
    const std::size_t dash = inner.find(":-");
    const std::string name = inner.substr(0, dash);
    const bool valid = !name.empty() &&
                       (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                       std::all_of(name.begin(), name.end(),
                                   [](unsigned char c) { return std::isalnum(c) || c == '_'; });
    if (!valid)
      throw InputError(where + ": bad variable name '${" + inner + "}'");
    const char* value = std::getenv(name.c_str());
    if (value && *value) {
      out += value;
    } else if (dash != std::string::npos) {
      out += inner.substr(dash + 2);
    } else if (name == "BULLSEYE_MEDRAD_DIR") {
      out += (fs::path(BULLSEYE_SOURCE_DIR) / ".." / "shared" / "data" / "medrad-lungs")
                 .lexically_normal()
                 .string();
    } else {
      throw InputError(where + ": environment variable " + name + " is not set (use ${" + name +
                       ":-default} for a default)");
    }
    i = close + 1;
  }
  return out;
}

namespace {

// Reads one case file; every message starts with its name and the key.
class CaseReader {
 public:
  CaseReader(std::string display, fs::path base)
      : display_(std::move(display)), base_(std::move(base)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw InputError(display_ + ": " + (key.empty() ? "" : key + ": ") + problem);
  }

  void checkKeys(const YAML::Node& map, const std::string& where,
                 const std::vector<std::string>& allowed) const {
    if (!map.IsMap())
      fail(where, "must be a mapping of keys to values");
    for (const auto& item : map) {
      const std::string key = item.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end())
        continue;
      const std::string hint = closestMatch(key, allowed);
      const std::string full = where.empty() ? key : where + "." + key;
      throw InputError(display_ + ": unknown key '" + full + "'" +
                       (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
  }

  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar())
      fail(key, "must be a text value");
    return node.as<std::string>();
  }
  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar())
      fail(key, "must be a number");
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v))
        fail(key, "must be a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail(key, "must be a number, not '" + node.as<std::string>() + "'");
    }
  }
  long long integer(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar())
      fail(key, "must be an integer");
    try {
      return node.as<long long>();
    } catch (const YAML::Exception&) {
      fail(key, "must be an integer, not '" + node.as<std::string>() + "'");
    }
  }
  bool boolean(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar())
      fail(key, "must be true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "must be true or false, not '" + node.as<std::string>() + "'");
    }
  }
  double positive(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v <= 0.0)
      fail(key, "must be > 0 (got " + node.as<std::string>() + ")");
    return v;
  }
  double nonNegative(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v < 0.0)
      fail(key, "must be >= 0 (got " + node.as<std::string>() + ")");
    return v;
  }
  double unitInterval(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v < 0.0 || v > 1.0)
      fail(key, "must be in [0, 1] (got " + node.as<std::string>() + ")");
    return v;
  }

  fs::path path(const YAML::Node& node, const std::string& key) const {
    const std::string raw = text(node, key);
    if (raw.empty())
      fail(key, "must not be empty");
    const fs::path p(expandEnvironment(raw, display_ + ": " + key));
    return (p.is_absolute() ? p : base_ / p).lexically_normal();
  }

  LabelSource label(const YAML::Node& node, const std::string& key) const {
    LabelSource s;
    if (node.IsScalar()) {
      s.file = path(node, key);
      return s;
    }
    checkKeys(node, key, {"file", "segment"});
    if (!node["file"])
      fail(key, "needs 'file'");
    s.file = path(node["file"], key + ".file");
    if (node["segment"])
      s.segment = text(node["segment"], key + ".segment");
    return s;
  }

  // A lobe's name: letters, digits, spaces and "-_.()", as results and the report
  // print it.
  std::string lobeName(const YAML::Node& node, const std::string& key) const {
    const std::string name = text(node, key);
    const bool printable = std::all_of(name.begin(), name.end(), [](unsigned char ch) {
      return std::isalnum(ch) || ch == ' ' || ch == '-' || ch == '_' || ch == '.' || ch == '(' ||
             ch == ')';
    });
    if (name.empty() || name.size() > 64 || !printable)
      fail(key, "must be 1-64 letters, digits, spaces or '-_.()' (got '" + name + "')");
    return name;
  }

  // A lobe mask's default name: its file name without the image extensions.
  static std::string stemOf(const fs::path& file) {
    std::string name = file.filename().string();
    for (const char* ext : {".gz", ".nii", ".nrrd", ".seg", ".nhdr", ".mha", ".mhd"}) {
      const std::string e(ext);
      if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0)
        name.resize(name.size() - e.size());
    }
    return name;
  }

  // segmentations.lobes: a list of masks (paths, or {file, segment, label, name}), or
  // one labelled map {file, labels: {VALUE: NAME, ...}}.
  std::vector<LobeSource> lobes(const YAML::Node& node, const std::string& key) const {
    std::vector<LobeSource> out;
    if (node.IsMap()) {
      checkKeys(node, key, {"file", "labels"});
      if (!node["file"] || !node["labels"])
        fail(key, "as one labelled map needs 'file' and 'labels' ({VALUE: NAME, ...})");
      LabelSource source;
      source.file = path(node["file"], key + ".file");
      const YAML::Node labels = node["labels"];
      if (!labels.IsMap() || labels.size() == 0)
        fail(key + ".labels", "must map label values to lobe names ({1: right upper lobe, ...})");
      for (const auto& item : labels) {
        const std::string value_text = item.first.as<std::string>();
        const std::string item_key = key + ".labels." + value_text;
        const long long value = integer(item.first, item_key);
        if (value < 1 || value > 255)
          fail(item_key, "label values must be in 1..255");
        out.push_back({item_key, lobeName(item.second, item_key), source, static_cast<int>(value)});
      }
    } else if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        const std::string item_key = key + "[" + std::to_string(i) + "]";
        const YAML::Node item = node[i];
        LobeSource lobe;
        lobe.key = item_key;
        if (item.IsScalar()) {
          lobe.source = label(item, item_key);
          lobe.name = stemOf(lobe.source.file);
        } else {
          checkKeys(item, item_key, {"file", "segment", "label", "name"});
          if (!item["file"])
            fail(item_key, "needs 'file'");
          lobe.source.file = path(item["file"], item_key + ".file");
          if (item["segment"])
            lobe.source.segment = text(item["segment"], item_key + ".segment");
          if (item["label"]) {
            const long long value = integer(item["label"], item_key + ".label");
            if (value < 1 || value > 255)
              fail(item_key + ".label", "must be in 1..255");
            lobe.label_value = static_cast<int>(value);
          }
          lobe.name = item["name"]      ? lobeName(item["name"], item_key + ".name")
                      : item["segment"] ? lobe.source.segment
                                        : stemOf(lobe.source.file);
        }
        out.push_back(lobe);
      }
    } else {
      fail(key, "must be a list of lobe masks or one labelled map {file, labels}");
    }
    if (out.empty())
      fail(key, "names no lobe");
    if (out.size() > 254)
      fail(key, "names " + std::to_string(out.size()) + " lobes; at most 254 are allowed");
    for (std::size_t i = 0; i < out.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (out[i].name == out[j].name)
          fail(out[i].key,
               "a second lobe named '" + out[i].name + "' (the first is " + out[j].key + ")");
    return out;
  }

  Eigen::Vector3d point(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3)
      fail(key, "must be a list of three numbers [x, y, z] (RAS mm)");
    Eigen::Vector3d p;
    for (std::size_t i = 0; i < 3; ++i)
      p[static_cast<int>(i)] = number(node[i], key + "[" + std::to_string(i) + "]");
    return p;
  }

  Eigen::Vector3d pointFile(const fs::path& file, const std::string& key) const {
    std::ifstream in(file);
    if (!in)
      fail(key, file.string() + ": file not found");
    std::vector<double> values;
    std::string token;
    while (in >> token) {
      try {
        std::size_t used = 0;
        values.push_back(std::stod(token, &used));
        if (used != token.size())
          throw std::invalid_argument(token);
      } catch (const std::exception&) {
        fail(key, file.string() + ": '" + token + "' is not a number");
      }
    }
    if (values.size() != 3) {
      fail(key, file.string() + ": holds " + std::to_string(values.size()) +
                    " numbers; three (RAS x y z) are needed");
    }
    return {values[0], values[1], values[2]};
  }

  TargetSpec target(const YAML::Node& node, const std::string& key) const {
    TargetSpec t;
    t.key = key;
    if (!node.IsMap())
      fail(key, "must be a mapping ({name, ras}, {from_label, name_prefix} or {random: ...})");
    if (node["random"]) {
      checkKeys(node, key, {"random", "name_prefix"});
      t.kind = TargetSpec::Kind::Random;
      t.name_prefix = "random";
      if (node["name_prefix"])
        t.name_prefix = text(node["name_prefix"], key + ".name_prefix");
      const YAML::Node r = node["random"];
      const std::string rk = key + ".random";
      checkKeys(r, rk, {"count", "seed", "min_clearance_mm"});
      if (r["count"]) {
        const long long c = integer(r["count"], rk + ".count");
        if (c < 1 || c > 100000)
          fail(rk + ".count", "must be in 1..100000 (got " + std::to_string(c) + ")");
        t.count = static_cast<int>(c);
      }
      if (r["seed"]) {
        const long long s = integer(r["seed"], rk + ".seed");
        if (s < 0)
          fail(rk + ".seed", "must be >= 0");
        t.seed = static_cast<std::uint64_t>(s);
      }
      if (r["min_clearance_mm"])
        t.min_clearance_mm = nonNegative(r["min_clearance_mm"], rk + ".min_clearance_mm");
    } else if (node["from_label"]) {
      checkKeys(node, key, {"from_label", "name_prefix"});
      t.kind = TargetSpec::Kind::FromLabel;
      t.label = label(node["from_label"], key + ".from_label");
      if (node["name_prefix"])
        t.name_prefix = text(node["name_prefix"], key + ".name_prefix");
    } else {
      checkKeys(node, key, {"name", "ras", "ras_file"});
      t.kind = TargetSpec::Kind::Point;
      if (!node["name"])
        fail(key, "needs 'name'");
      t.name = text(node["name"], key + ".name");
      if (node["ras"] && node["ras_file"])
        fail(key, "give either 'ras' or 'ras_file', not both");
      if (node["ras"]) {
        t.ras = point(node["ras"], key + ".ras");
      } else if (node["ras_file"]) {
        t.ras = pointFile(path(node["ras_file"], key + ".ras_file"), key + ".ras_file");
      } else {
        fail(key, "needs 'ras: [x, y, z]' or 'ras_file', or use 'from_label' or 'random'");
      }
    }
    return t;
  }

  void planner(const YAML::Node& node, CaseFile& c) const {
    checkKeys(node, "planner", planOptionKeys());
    PlanJobOptions scratch;  // validated by the options' own declarations
    for (const auto& item : node) {
      const std::string key = item.first.as<std::string>();
      const YAML::Node v = item.second;
      if (!v.IsScalar())
        fail("planner." + key, "must be a single value");
      try {
        setPlanOption(scratch, key, v.as<std::string>(), "");
      } catch (const InputError& e) {
        // "planner.KEY: PROBLEM (got 'TEXT')", placed like every other field's error.
        const std::string message = e.what();
        fail("planner." + key, message.substr(key.size() + 2));
      }
      c.planner[key] = v.as<std::string>();
    }
  }

  CaseFile read(const YAML::Node& root) const {
    CaseFile c;
    if (!root || root.IsNull())
      fail("", "the case file is empty");
    checkKeys(root, "",
              {"case_id", "ct", "ct_series_uid", "segmentations", "insertion_surface", "resample",
               "targets", "needle", "planner", "obstacles", "output", "limits", "report",
               "bronchoscope"});
    if (!root["case_id"])
      fail("case_id", "is required");
    c.case_id = text(root["case_id"], "case_id");
    if (c.case_id.empty() || !std::all_of(c.case_id.begin(), c.case_id.end(), [](unsigned char ch) {
          return std::isalnum(ch) || ch == '-' || ch == '_' || ch == '.';
        })) {
      fail("case_id",
           "must be non-empty letters, digits, '-', '_' or '.' (got '" + c.case_id + "')");
    }
    if (root["ct"])
      c.ct = path(root["ct"], "ct");
    if (root["ct_series_uid"])
      c.ct_series_uid = text(root["ct_series_uid"], "ct_series_uid");

    const YAML::Node seg = root["segmentations"];
    if (!seg)
      fail("segmentations", "is required (airways, vessels, lung)");
    checkKeys(
        seg, "segmentations",
        {"airways", "vessels", "lung", "lobes", "lobe_closing_mm", "fissures", "extra_obstacles"});
    for (const char* required : {"airways", "vessels"}) {
      if (!seg[required])
        fail(std::string("segmentations.") + required, "is required");
    }
    if (!seg["lung"] && !seg["lobes"])
      fail("segmentations.lung", "is required unless segmentations.lobes is given");
    c.airways = label(seg["airways"], "segmentations.airways");
    c.vessels = label(seg["vessels"], "segmentations.vessels");
    if (seg["lung"])
      c.lung = label(seg["lung"], "segmentations.lung");
    if (seg["lobes"])
      c.lobes.lobes = lobes(seg["lobes"], "segmentations.lobes");
    if (seg["lobe_closing_mm"]) {
      if (!seg["lobes"])
        fail("segmentations.lobe_closing_mm", "is set but segmentations.lobes is not given");
      c.lobes.closing_radius_mm =
          nonNegative(seg["lobe_closing_mm"], "segmentations.lobe_closing_mm");
      if (c.lobes.closing_radius_mm > 10.0)
        fail("segmentations.lobe_closing_mm",
             "must be at most 10 (got " + seg["lobe_closing_mm"].as<std::string>() + ")");
    }
    if (seg["fissures"])
      c.fissures = label(seg["fissures"], "segmentations.fissures");
    if (seg["extra_obstacles"]) {
      const YAML::Node extra = seg["extra_obstacles"];
      if (!extra.IsSequence())
        fail("segmentations.extra_obstacles", "must be a list of label maps");
      for (std::size_t i = 0; i < extra.size(); ++i) {
        c.extra_obstacles.push_back(
            label(extra[i], "segmentations.extra_obstacles[" + std::to_string(i) + "]"));
      }
    }
    if (root["insertion_surface"])
      c.insertion_surface = path(root["insertion_surface"], "insertion_surface");
    if (root["resample"]) {
      const std::string r = text(root["resample"], "resample");
      if (r == "none") {
        c.resample = ResampleMode::None;
      } else if (r == "nearest") {
        c.resample = ResampleMode::Nearest;
      } else {
        fail("resample", "must be none or nearest (got '" + r + "')");
      }
    }
    if (root["targets"]) {
      const YAML::Node targets = root["targets"];
      if (!targets.IsSequence())
        fail("targets", "must be a list");
      for (std::size_t i = 0; i < targets.size(); ++i) {
        c.targets.push_back(target(targets[i], "targets[" + std::to_string(i) + "]"));
      }
    }
    if (root["needle"]) {
      const YAML::Node n = root["needle"];
      checkKeys(n, "needle", {"r_min_mm", "max_length_mm", "diameter_mm"});
      if (n["r_min_mm"])
        c.needle.min_radius_mm = positive(n["r_min_mm"], "needle.r_min_mm");
      if (n["max_length_mm"])
        c.needle.max_length_mm = positive(n["max_length_mm"], "needle.max_length_mm");
      if (n["diameter_mm"])
        c.needle.diameter_mm = positive(n["diameter_mm"], "needle.diameter_mm");
    }
    if (root["planner"])
      planner(root["planner"], c);
    if (root["obstacles"]) {
      const YAML::Node o = root["obstacles"];
      checkKeys(
          o, "obstacles",
          {"fissures_are_obstacles", "safety_margin_mm", "min_vessel_diameter_mm", "voxel_model"});
      if (o["fissures_are_obstacles"]) {
        c.obstacles.fissures_are_obstacles =
            boolean(o["fissures_are_obstacles"], "obstacles.fissures_are_obstacles");
      }
      if (o["safety_margin_mm"])
        c.obstacles.safety_margin_mm =
            nonNegative(o["safety_margin_mm"], "obstacles.safety_margin_mm");
      if (o["min_vessel_diameter_mm"])
        c.obstacles.min_vessel_diameter_mm =
            nonNegative(o["min_vessel_diameter_mm"], "obstacles.min_vessel_diameter_mm");
      if (o["voxel_model"]) {
        const std::string m = text(o["voxel_model"], "obstacles.voxel_model");
        if (m == "cube") {
          c.obstacles.voxel_model = VoxelModel::Cube;
        } else if (m == "centre") {
          c.obstacles.voxel_model = VoxelModel::Centre;
        } else {
          fail("obstacles.voxel_model", "must be cube or centre (got '" + m + "')");
        }
      }
    }
    if (c.obstacles.fissures_are_obstacles && !c.fissures && c.lobes.lobes.empty()) {
      fail("obstacles.fissures_are_obstacles",
           "is true but neither segmentations.fissures nor segmentations.lobes is given");
    }
    c.output = root["output"] ? path(root["output"], "output")
                              : (base_ / "output" / c.case_id).lexically_normal();
    if (root["limits"]) {
      const YAML::Node l = root["limits"];
      checkKeys(l, "limits", {"max_voxels"});
      if (l["max_voxels"]) {
        const long long v = integer(l["max_voxels"], "limits.max_voxels");
        if (v < 1)
          fail("limits.max_voxels", "must be >= 1");
        c.limits.max_voxels = static_cast<std::size_t>(v);
      }
    }
    if (root["bronchoscope"]) {
      const YAML::Node b = root["bronchoscope"];
      checkKeys(b, "bronchoscope", {"outer_diameter_mm", "min_bend_radius_mm"});
      if (b["min_bend_radius_mm"])
        c.bronchoscope.min_bend_radius_mm =
            positive(b["min_bend_radius_mm"], "bronchoscope.min_bend_radius_mm");
      if (b["outer_diameter_mm"]) {
        c.bronchoscope.outer_diameter_mm =
            positive(b["outer_diameter_mm"], "bronchoscope.outer_diameter_mm");
      }
    }
    if (root["report"]) {
      const YAML::Node r = root["report"];
      checkKeys(r, "report",
                {"placement_tolerance_mm", "warn_vessel_clearance_mm", "warn_pleura_distance_mm",
                 "warn_fissure_crossing"});
      if (r["placement_tolerance_mm"]) {
        c.report.placement_tolerance_mm =
            positive(r["placement_tolerance_mm"], "report.placement_tolerance_mm");
      }
      if (r["warn_vessel_clearance_mm"]) {
        c.report.warn_vessel_clearance_mm =
            nonNegative(r["warn_vessel_clearance_mm"], "report.warn_vessel_clearance_mm");
      }
      if (r["warn_pleura_distance_mm"]) {
        c.report.warn_pleura_distance_mm =
            nonNegative(r["warn_pleura_distance_mm"], "report.warn_pleura_distance_mm");
      }
      if (r["warn_fissure_crossing"]) {
        c.report.warn_fissure_crossing =
            boolean(r["warn_fissure_crossing"], "report.warn_fissure_crossing");
      }
    }
    return c;
  }

 private:
  std::string display_;
  fs::path base_;
};

// A key given twice in one mapping: YAML forbids it, and yaml-cpp would silently use
// the first, so a case edited by hand could plan with a value the user overrode.
// Aliases can make the node graph cyclic (`a: &x [*x]`): nesting is bounded.
void requireUniqueKeys(const YAML::Node& node, const std::string& display_name,
                       const std::string& path, int depth = 0) {
  constexpr int kMaxDepth = 32;
  if (depth > kMaxDepth) {
    throw InputError(display_name + ": " + (path.empty() ? "(top level)" : path) +
                     ": nested deeper than " + std::to_string(kMaxDepth) +
                     " levels (a recursive YAML alias?)");
  }
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      requireUniqueKeys(node[i], display_name, path + "[" + std::to_string(i) + "]", depth + 1);
    return;
  }
  if (!node.IsMap())
    return;
  std::set<std::string> seen;
  for (const auto& entry : node) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string("?");
    const std::string full = path.empty() ? key : path + "." + key;
    if (!seen.insert(key).second) {
      throw InputError(display_name + ": line " + std::to_string(entry.first.Mark().line + 1) +
                       ": key '" + full + "' is given twice");
    }
    requireUniqueKeys(entry.second, display_name, full, depth + 1);
  }
}

}  // namespace

CaseFile parseCaseFile(const std::string& yaml_text, const fs::path& base_dir,
                       const std::string& display_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(display_name + ": not valid YAML: line " + std::to_string(e.mark.line + 1) +
                     ": " + e.msg);
  }
  requireUniqueKeys(root, display_name, "");
  try {
    CaseFile c = CaseReader(display_name, base_dir).read(root);
    c.display_name = display_name;
    return c;
  } catch (const YAML::Exception& e) {
    throw InputError(display_name + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

std::string caseName(const CaseFile& c) {
  return c.source.empty() ? c.display_name : c.source.string();
}

CaseFile loadCaseFile(const fs::path& file) {
  std::ifstream in(file);
  std::error_code ec;
  if (!in || fs::is_directory(file, ec))
    throw InputError(file.string() + ": case file not found");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const fs::path absolute = fs::absolute(file).lexically_normal();
  CaseFile c = parseCaseFile(buffer.str(), absolute.parent_path(), file.string());
  c.source = absolute;
  return c;
}

}  // namespace bullseye::pipeline
