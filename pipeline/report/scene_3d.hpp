#pragma once

#include <nlohmann/json.hpp>

#include "scene.hpp"

namespace bullseye::pipeline {

// The interactive 3D view of one target (issue 16): what the report's viewer draws,
// as "bullseye-scene/1" JSON. Every layer is a triangle mesh cropped to the
// neighbourhood of the plan, its vertex positions float32 and its indices uint32,
// each little-endian and base64-coded, positions relative to `origin_ras` (the
// target) so that float32 keeps sub-micrometre precision. RAS, mm.
struct Scene3dOptions {
  double airway_radius_mm = 20.0;  // airway wall within this of the plan
  double vessel_radius_mm = 15.0;  // vessels within this of the plan
  double lung_radius_mm = 30.0;    // the pleural boundary within this of the plan
  int funnel_sides = 24;           // the funnel tube's polygon
};

// Layers: "airway", "vessels", "lung", "valid_surface" (U, coloured by the distance to
// the funnel boundary as on the bullseye view, per vertex), "funnel", "plan" (a tube),
// and the points "insertion" (p_1) and "target". Empty layers are left out. Without a
// plan: the target and the anatomy around it.
nlohmann::json scene3dJson(const render::AnatomyScene& anatomy, const render::TargetScene& target,
                           const Scene3dOptions& options = {});

}  // namespace bullseye::pipeline
