#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"

namespace bullseye {

// The lung from lobe masks, and which lobe each lung voxel belongs to (issue 34).
//
// Lobe masks (3D Slicer, TotalSegmentator: lung_upper_lobe_left ...) leave out what a
// lung map holds: the seams between the lobes, the airway lumen and walls, the larger
// vessels. Taken as the lung, they would make every airway wall an obstacle (the
// clearance at the wall 0, so R 0). lungFromLobes puts them back; lobeTerritories
// names the lobe of every lung voxel; lobeBoundaries draws the fissures as the
// territories' boundaries when none are segmented.
//
// Every volume is on one grid; `lobes` holds 0 outside every lobe and k inside the
// k-th, the others 0 / non-zero.

struct LungFromLobesOptions {
  // Gaps narrower than about twice this between lobes, and between a lobe and the
  // airway lumen (the airway wall), are lung. Bronchial walls are 1-2 mm, fissure
  // gaps in lobe masks one or two voxels.
  double closing_radius_mm = 2.0;
  int threads = 0;  // 0 = hardware concurrency; the result does not depend on it
};

// The lung as a lung map draws it, built in three steps:
//   1. the lobes, with the airway and vessel voxels within the radius of a lobe;
//   2. closed by a ball of the radius (on voxel centres, exact: distance transforms),
//      which fills the seams and the thin airway walls;
//   3. with every airway and vessel voxel that step 2 encloses in an axial, coronal or
//      sagittal slice (a bronchus or vessel running through a lobe, however wide), and
//      closed again, which fills the wall between such a lumen and its lobe.
// So every voxel it adds that is neither airway nor vessel lies within twice the
// radius of a lobe voxel or within the radius of an enclosed airway or vessel voxel,
// and tissue outside (the mediastinum, the trachea and main bronchi where they leave
// the lung) is not taken in. 1 inside, 0 outside.
// Throws std::invalid_argument for mismatched grids or a negative radius.
LabelVolume lungFromLobes(const LabelVolume& lobes, const LabelVolume& airways,
                          const LabelVolume& vessels, const LungFromLobesOptions& options = {});

// Each lung voxel with the lobe it reaches first through the lung: breadth first over
// 6-neighbours from every lobe voxel at once, so a voxel takes the lobe fewest steps
// away (ties: the lobe whose voxel comes first in the previous step, in index order
// at the start). A lobe voxel keeps its own lobe. 0 outside the lung and where no
// lobe connects. Deterministic.
LabelVolume lobeTerritories(const LabelVolume& lobes, const LabelVolume& lung);

// 1 on each voxel of a territory whose 6-neighbour lies in another territory (so a
// boundary two voxels thick), except where `excluded` is non-zero (the airway lumen,
// vessels): the fissures, where none are segmented.
LabelVolume lobeBoundaries(const LabelVolume& territories, const LabelVolume& excluded);

// The territory of the voxel whose centre is nearest to `ras` among those with a
// territory, within `max_mm`; 0 when none is that near. Ties go to the lower index.
std::uint8_t nearestTerritory(const LabelVolume& territories, const Eigen::Vector3d& ras,
                              double max_mm);

}  // namespace bullseye
