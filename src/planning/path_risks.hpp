#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"
#include "geometry/plan.hpp"

namespace bullseye {

// What a plan passes near and through (issue 16), measured on the structure mask of
// the planning domain (env/structure_mask.hpp). Distances are from the needle's
// centre line to the nearest voxel centre of a structure, the convention of the
// planner's clearance, in mm; positions are arc lengths from p_1 along the plan.
struct PathRiskOptions {
  // Distances beyond this are reported as "more than horizon_mm": only the part of
  // the mask within it of the plan is searched.
  double horizon_mm = 30.0;
  // Samples along the plan; 0: a quarter of the finest voxel spacing.
  double sample_step_mm = 0.0;
  // The structures' voxels as their cells (the planner's cube obstacle model): every
  // distance is the centre distance less the cells' half diagonal, never more than
  // the distance to the cells. Off: the distance to the voxel centres.
  bool voxel_cells = false;
};

struct StructureClearance {
  std::uint8_t bit = 0;  // structure::kVessel ...
  // A lower bound of the minimum over the whole plan of the distance to the nearest
  // voxel centre: the sampled minimum less half a sample step (that distance is
  // 1-Lipschitz along the plan), never below 0; the minimum is at most half a step
  // above it. A sample whose nearest voxel is the structure's counts 0 (a voxel is
  // solid, as for the planner's clearance). Beyond the horizon: the horizon less
  // half a step. With voxel_cells, each less the half diagonal (never below 0).
  double clearance_mm = 0.0;
  double at_mm = 0.0;           // where along the plan the sampled minimum is
  bool beyond_horizon = false;  // nothing of it within horizon_mm of the plan
};

// Where the plan meets a fissure: a stretch of samples within a voxel's circumradius
// (half its diagonal) plus half a sample step of a fissure voxel centre, so that the
// plan passing through any part of a fissure voxel is caught between samples; near
// misses count too, which errs on the side of a warning. Stretches less than a voxel
// diagonal apart along the plan are one crossing.
struct FissureCrossing {
  double at_mm = 0.0;                             // closest approach in the stretch
  Eigen::Vector3d ras = Eigen::Vector3d::Zero();  // RAS mm
};

// Where the plan passes through an airway lumen after it has left the one it starts
// from (issue 31): another bronchus, or a gap in the airway wall mesh (a narrow
// bronchus the scope filter removed, say) that the needle would pierce twice. A
// stretch of samples whose nearest voxel is lumen, once the plan has been farther
// than a voxel's circumradius plus half a step from every lumen voxel centre; a
// lumen narrower than a sample step across the plan could fall between samples.
struct AirwayCrossing {
  double at_mm = 0.0;  // the middle of the stretch, from p_1 along the plan
  double length_mm = 0.0;
  Eigen::Vector3d ras = Eigen::Vector3d::Zero();  // RAS mm
};

struct PathRisks {
  double sample_step_mm = 0.0;
  std::vector<StructureClearance> clearances;  // one per bit asked for, in that order
  std::vector<FissureCrossing> fissure_crossings;
  std::vector<AirwayCrossing> airway_crossings;
  // Plan length whose samples' nearest voxels are lung parenchyma: inside the lung,
  // outside the airway lumen and every other structure.
  double parenchyma_depth_mm = 0.0;
  double plan_length_mm = 0.0;
};

// Throws std::invalid_argument for an empty plan or an invalid mask.
PathRisks pathRisks(const Plan& plan, const LabelVolume& structures,
                    const std::vector<std::uint8_t>& bits, const PathRiskOptions& options = {});

// The exact distance from p to the nearest voxel centre with any of `bits`, searched
// in growing boxes; +infinity when the mask has none.
double distanceToStructure(const Eigen::Vector3d& p, const LabelVolume& structures,
                           std::uint8_t bits);

// Whether `from` and `to` lie in one 6-connected region of the voxels without any
// of `blocking` (e.g. the lung cut by its fissures: one lobe), looking only within
// `margin_mm` of the box around `near` (e.g. the plan's samples): a cut that closes
// only farther away counts as a cut. nullopt when either voxel is blocked or
// outside the mask, or after 40 million voxels visited without an answer.
std::optional<bool> sameRegion(const LabelVolume& structures, std::uint8_t blocking,
                               const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               const std::vector<Eigen::Vector3d>& near, double margin_mm);

}  // namespace bullseye
