#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"
#include "geometry/plan.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::render {

// What the views of a case draw, in RAS millimetres, with no VTK type in sight.
// Loaded from a case and its results.json by pipeline/render_inputs.hpp, or built
// directly (tests). Meshes and volumes are shared, read-only, between targets.

// One funnel disc: centred on the plan, perpendicular to `tangent`.
struct FunnelDisc {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();  // forward, insertion -> target
  double radius_mm = 0.0;
};

// Best R over time; `points` are (seconds, best R mm) in increasing time.
struct HistorySeries {
  std::string label;
  std::vector<std::pair<double, double>> points;
};

// The slice view's labels: one map with a bit per structure, a third of the memory
// of three maps (about 100 MB against 300 on a Med-RAD lung).
namespace slice_label {
constexpr std::uint8_t kLung = 1;
constexpr std::uint8_t kAirway = 2;
constexpr std::uint8_t kVessel = 4;
}  // namespace slice_label

// The anatomy of the case. Any mesh may be empty and any volume absent: the views
// draw what there is.
struct AnatomyScene {
  std::shared_ptr<const TriangleMesh> airway_wall;  // insertion surface S: U indexes it
  std::shared_ptr<const TriangleMesh> lung;         // pleural boundary
  std::shared_ptr<const TriangleMesh> vessels;
  std::shared_ptr<const ScalarVolume> ct;           // HU
  std::shared_ptr<const LabelVolume> slice_labels;  // slice_label bits
};

// One target's plan and its funnel evaluation. Without a plan only `name`, `target`,
// `status` and `history` are used and the views say "no plan found".
struct TargetScene {
  std::string name;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  std::string status;  // as in results.json, for the caption
  std::optional<Plan> plan;

  double robustness_radius_mm = 0.0;  // R
  // R(alpha) for heading errors alpha (degrees), drawn as rings inside R's circle.
  struct HeadingRing {
    double heading_error_deg = 0.0;
    double radius_mm = 0.0;
  };
  std::vector<HeadingRing> heading_rings;
  Eigen::Vector3d insertion_point = Eigen::Vector3d::Zero();       // p_1
  Eigen::Vector3d insertion_normal = Eigen::Vector3d::UnitZ();     // n_1
  Eigen::Vector3d insertion_direction = Eigen::Vector3d::UnitZ();  // needle heading at q_1
  std::vector<int> valid_triangles;                                // U, into airway_wall
  std::vector<double> boundary_distance_mm;                        // per valid triangle
  // The valid pieces of the triangles valid only in part (drawn over them).
  struct ValidPiece {
    std::array<Eigen::Vector3d, 3> corners;
    double boundary_distance_mm = 0.0;
  };
  std::vector<ValidPiece> valid_pieces;
  std::vector<FunnelDisc> funnel;  // insertion -> target

  // U* and R* of the plans the search kept (issue 33), each part of U* with the plan
  // that certifies it (an index into `plans` of the results' start_region).
  struct StartRegion {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // c
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    double radius_mm = 0.0;  // R*
    int centre_plan = 0;
    int plans = 0;
    std::vector<int> triangles;  // into airway_wall
    std::vector<int> triangle_plans;
    struct Piece {
      std::array<Eigen::Vector3d, 3> corners;
      int plan = 0;
    };
    std::vector<Piece> pieces;
  };
  std::optional<StartRegion> start_region;

  // The bronchoscope's way to p_1 (results.json route): the centreline from the
  // trachea's top to the exit point's node, and its forks (the first point past each,
  // and the generation it enters). Empty without a route.
  struct RouteFork {
    std::size_t index = 0;
    int generation = 0;
  };
  std::vector<Eigen::Vector3d> route_centreline;
  std::vector<RouteFork> route_forks;
  int route_generation = 0;  // at the exit point

  std::vector<HistorySeries> history;

  bool hasPlan() const { return plan.has_value() && !plan->empty(); }
};

}  // namespace bullseye::render
