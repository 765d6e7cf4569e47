#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "env/voxel_grid.hpp"
#include "ingest/case_file.hpp"
#include "ingest/image_io.hpp"

namespace bullseye::pipeline {

// The case's lobe masks read into one lobe map (0 outside every lobe, k inside the
// k-th lobe of segmentations.lobes), as the environment and the views need them.

// Each distinct label source the lobes are read from, once, in the order of first use:
// a labelled map holding five lobes is read once.
struct LobeReads {
  std::vector<const LabelSource*> sources;
  std::vector<std::size_t> source_of;  // per lobe, its index into `sources`
};
LobeReads lobeReads(const std::vector<LobeSource>& lobes);

// What the environment says of one lobe.
struct LobeSummary {
  std::string name;
  std::string source;              // LobeSource::describe()
  std::size_t voxels = 0;          // in the lobe map (after overlaps went to earlier lobes)
  std::size_t overlap_voxels = 0;  // voxels an earlier lobe already held
};

// The lobes as results.json and `inspect --json` list them: name, source, voxels,
// overlap_voxels.
nlohmann::json lobesJson(const std::vector<LobeSummary>& lobes);

// Paints lobe `index` of the case (label index + 1) into `labels` from the map its
// source was read into, on the same grid. A voxel an earlier lobe holds keeps it and
// counts as an overlap. A lobe with no voxel throws InputError naming its key.
LobeSummary paintLobe(LabelVolume& labels, const LabelVolume& source, const LobeSource& lobe,
                      std::size_t index);

// Every lobe of the case in one 0/1 map, unclosed, on the grid of the first lobe's
// source (others resampled onto it by nearest neighbour): the lung as the views draw it
// when the case gives lobes and no lung map.
LabelVolume readLobeUnion(const CaseFile& case_file, const ImageReadOptions& options);

}  // namespace bullseye::pipeline
