#include "ingest/lobe_maps.hpp"

#include <stdexcept>

#include "errors.hpp"
#include "ingest/resample.hpp"

namespace bullseye::pipeline {

LobeReads lobeReads(const std::vector<LobeSource>& lobes) {
  LobeReads reads;
  for (const LobeSource& lobe : lobes) {
    std::size_t found = reads.sources.size();
    for (std::size_t s = 0; s < reads.sources.size(); ++s) {
      if (reads.sources[s]->file == lobe.source.file &&
          reads.sources[s]->segment == lobe.source.segment)
        found = s;
    }
    if (found == reads.sources.size())
      reads.sources.push_back(&lobe.source);
    reads.source_of.push_back(found);
  }
  return reads;
}

nlohmann::json lobesJson(const std::vector<LobeSummary>& lobes) {
  nlohmann::json out = nlohmann::json::array();
  for (const LobeSummary& lobe : lobes) {
    out.push_back({{"name", lobe.name},
                   {"source", lobe.source},
                   {"voxels", lobe.voxels},
                   {"overlap_voxels", lobe.overlap_voxels}});
  }
  return out;
}

LobeSummary paintLobe(LabelVolume& labels, const LabelVolume& source, const LobeSource& lobe,
                      std::size_t index) {
  if (source.data.size() != labels.data.size())
    throw std::invalid_argument("paintLobe: the source map is not on the lobe map's grid");
  const auto label = static_cast<std::uint8_t>(index + 1);
  LobeSummary summary{lobe.name, lobe.describe(), 0, 0};
  for (std::size_t i = 0; i < labels.data.size(); ++i) {
    const std::uint8_t value = source.data[i];
    const bool inside = lobe.label_value == 0 ? value != 0 : value == lobe.label_value;
    if (!inside)
      continue;
    if (labels.data[i] != 0) {
      ++summary.overlap_voxels;
    } else {
      labels.data[i] = label;
      ++summary.voxels;
    }
  }
  if (summary.voxels + summary.overlap_voxels == 0) {
    throw InputError(lobe.describe() + ": " + lobe.key + " ('" + lobe.name + "') has no voxel" +
                     (lobe.label_value == 0 ? "" : " of that label"));
  }
  return summary;
}

LabelVolume readLobeUnion(const CaseFile& case_file, const ImageReadOptions& options) {
  const std::vector<LobeSource>& lobes = case_file.lobes.lobes;
  const LobeReads reads = lobeReads(lobes);
  LabelVolume painted;
  for (std::size_t s = 0; s < reads.sources.size(); ++s) {
    const LabelSource& source = *reads.sources[s];
    LabelVolume map = source.segment.empty() ? readLabelVolume(source.file, options)
                                             : readSegment(source.file, source.segment, options);
    if (painted.data.empty())
      painted = LabelVolume(map.grid, 0);
    else if (!map.grid.matches(painted.grid, 1e-3))
      map = resampleNearest(map, painted.grid);
    for (std::size_t k = 0; k < lobes.size(); ++k)
      if (reads.source_of[k] == s)
        paintLobe(painted, map, lobes[k], k);
  }
  for (std::uint8_t& v : painted.data)
    v = v != 0 ? 1 : 0;
  return painted;
}

}  // namespace bullseye::pipeline
