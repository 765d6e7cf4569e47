#include "jobs/path_report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/grid_index_map.hpp"
#include "env/structure_mask.hpp"
#include "formats/plan_json.hpp"
#include "geometry/angles.hpp"
#include "planning/path_risks.hpp"

namespace bullseye::pipeline {

using nlohmann::json;

namespace {

constexpr double kHorizonMm = 30.0;
// How far around the plan the lobes are traced for target_across_fissure.
constexpr double kLobeSearchMarginMm = 20.0;

struct StructureKind {
  std::uint8_t bit;
  const char* name;
};

// The obstacle kinds, in the order results.json and the report list them.
constexpr StructureKind kKinds[] = {{structure::kVessel, "vessels"},
                                    {structure::kPleura, "pleura"},
                                    {structure::kFissure, "fissures"},
                                    {structure::kExtraObstacle, "extra_obstacles"}};

bool segmented(const CaseFile& c, std::uint8_t bit) {
  if (bit == structure::kFissure)  // segmented, or where the lobes meet
    return c.fissures.has_value() || !c.lobes.lobes.empty();
  if (bit == structure::kExtraObstacle)
    return !c.extra_obstacles.empty();
  return true;
}

bool isObstacle(const CaseFile& c, std::uint8_t bit) {
  return (obstacleBits(c.obstacles.fissures_are_obstacles) & bit) != 0;
}

std::string mm(double value, int digits = 1) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str() + " mm";
}

}  // namespace

json pathRisksJson(const CaseFile& case_file, const BuiltEnvironment& built,
                   const TargetSearchResult& search) {
  if (!search.best_plan || !built.structures)
    return json(nullptr);
  const auto started = std::chrono::steady_clock::now();
  const Plan& plan = *search.best_plan;
  std::vector<std::uint8_t> bits;
  for (const StructureKind& kind : kKinds) {
    if (segmented(case_file, kind.bit))
      bits.push_back(kind.bit);
  }
  PathRiskOptions options;
  // Far enough to judge the vessel warning's threshold, whatever the case sets.
  options.horizon_mm = std::max(kHorizonMm, case_file.report.warn_vessel_clearance_mm + 1.0);
  options.voxel_cells = case_file.obstacles.voxel_model == VoxelModel::Cube;
  PathRisks risks;
  try {
    risks = pathRisks(plan, *built.structures, bits, options);
  } catch (const std::invalid_argument& e) {
    return json{{"error", std::string("not measured: ") + e.what()}};  // a plan off the grid
  }

  json clearances = json::array();
  for (const StructureKind& kind : kKinds) {
    json entry = {{"structure", kind.name},
                  {"segmented", segmented(case_file, kind.bit)},
                  {"obstacle", isObstacle(case_file, kind.bit)}};
    if (kind.bit == structure::kVessel)  // thinner vessels are not in the mask
      entry["min_diameter_mm"] = case_file.obstacles.min_vessel_diameter_mm;
    const auto found = std::find_if(risks.clearances.begin(), risks.clearances.end(),
                                    [&](const StructureClearance& c) { return c.bit == kind.bit; });
    if (found == risks.clearances.end()) {
      entry["clearance_mm"] = nullptr;
      entry["at_mm"] = nullptr;
    } else if (found->beyond_horizon) {
      entry["clearance_mm"] = nullptr;
      entry["more_than_mm"] = found->clearance_mm;
      entry["at_mm"] = nullptr;
    } else {
      entry["clearance_mm"] = found->clearance_mm;
      entry["at_mm"] = found->at_mm;
    }
    clearances.push_back(std::move(entry));
  }
  const std::vector<PlanSample> samples = plan.sample(risks.sample_step_mm);
  const GridIndexMap map(built.structures->grid);
  // Where a sample lies in lung tissue: inside the lung, off the fissures and the lumen.
  constexpr std::uint8_t kNotLobe =
      structure::kOutsideLung | structure::kFissure | structure::kAirway;
  const auto inTissue = [&](const PlanSample& sample) {
    const Eigen::Vector3i v = GridIndexMap::nearestVoxel(map.indexFromRas(sample.pose.position));
    return built.structures->grid.inBounds(v.x(), v.y(), v.z()) &&
           (built.structures->at(v.x(), v.y(), v.z()) & kNotLobe) == 0;
  };
  std::vector<bool> tissue;
  for (const PlanSample& sample : samples)
    tissue.push_back(inTissue(sample));
  const bool lobes = built.lobe_territories != nullptr;
  // The lobe of the nearest sample in tissue before (`forward` false) or after `at_mm`.
  const auto lobeBeside = [&](double at_mm, bool forward) -> json {
    const auto n = static_cast<std::ptrdiff_t>(samples.size());
    std::ptrdiff_t i = 0;
    while (i < n && samples[static_cast<std::size_t>(i)].arc_length < at_mm)
      ++i;
    for (std::ptrdiff_t j = forward ? i : i - 1; j >= 0 && j < n; j += forward ? 1 : -1) {
      const auto k = static_cast<std::size_t>(j);
      if (tissue[k]) {
        const std::string name = lobeNameAt(built, samples[k].pose.position);
        return name.empty() ? json(nullptr) : json(name);
      }
    }
    return nullptr;
  };
  json crossings = json::array();
  for (const FissureCrossing& c : risks.fissure_crossings) {
    json crossing = {{"at_mm", c.at_mm}, {"ras", toJson(c.ras)}};
    if (lobes) {
      crossing["from_lobe"] = lobeBeside(c.at_mm, false);
      crossing["to_lobe"] = lobeBeside(c.at_mm, true);
    }
    crossings.push_back(std::move(crossing));
  }
  json airways = json::array();
  for (const AirwayCrossing& c : risks.airway_crossings)
    airways.push_back({{"at_mm", c.at_mm}, {"length_mm", c.length_mm}, {"ras", toJson(c.ras)}});

  // Whether the target lies across a fissure from where the plan enters the lung
  // tissue: in another lobe, as far as the fissures near the path tell.
  json across = nullptr;
  std::vector<Eigen::Vector3d> near;
  std::optional<Eigen::Vector3d> entry;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    near.push_back(samples[i].pose.position);
    if (!entry && tissue[i])
      entry = samples[i].pose.position;
  }
  json entry_lobe = nullptr;
  json target_lobe = nullptr;
  if (lobes) {
    // The lobes say it directly: where the plan enters tissue, and the target.
    const std::string from = lobeNameAt(built, entry ? *entry : plan.insertionPose().position);
    const std::string to = lobeNameAt(built, plan.target());
    if (!from.empty())
      entry_lobe = from;
    if (!to.empty())
      target_lobe = to;
    if (!from.empty() && !to.empty())
      across = from != to;
  } else if (case_file.fissures) {
    if (entry) {
      const std::optional<bool> same =
          sameRegion(*built.structures, kNotLobe, *entry, plan.target(), near, kLobeSearchMarginMm);
      if (same)
        across = !*same;
    }
  }

  const Pose start = plan.insertionPose();
  json angle = nullptr;
  const InsertionSurface::ClosestPoint wall =
      built.environment.surface->closestPoint(start.position);
  if (wall.triangle >= 0) {
    const double cosine = std::clamp(
        start.heading().dot(built.environment.surface->normal(wall.triangle)), -1.0, 1.0);
    angle = radiansToDegrees(std::acos(cosine));
  }
  return {{"length_mm", risks.plan_length_mm},
          {"sample_step_mm", risks.sample_step_mm},
          {"horizon_mm", options.horizon_mm},
          {"distance_to", options.voxel_cells ? "voxel cells" : "voxel centres"},
          {"clearances", clearances},
          {"fissures_segmented", case_file.fissures.has_value()},
          {"fissures_from", case_file.fissures ? json("segmentation")
                            : lobes            ? json("lobes")
                                               : json(nullptr)},
          {"entry_lobe", entry_lobe},
          {"target_lobe", target_lobe},
          {"fissure_crossings", crossings},
          {"target_across_fissure", across},
          {"airway_crossings", airways},
          {"parenchyma_depth_mm", risks.parenchyma_depth_mm},
          {"insertion_angle_deg", angle},
          {"seconds",
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}};
}

double targetPleuraDistance(const BuiltEnvironment& built, const Eigen::Vector3d& target_ras) {
  if (!built.structures)
    return std::nan("");
  return distanceToStructure(target_ras, *built.structures, structure::kPleura);
}

json warningThresholdsJson(const ReportSettings& report) {
  return {{"vessel_clearance_mm", report.warn_vessel_clearance_mm},
          {"pleura_distance_mm", report.warn_pleura_distance_mm},
          {"fissure_crossing", report.warn_fissure_crossing}};
}

void addWarnings(json& results) {
  const double tolerance = results.at("placement_tolerance_mm").get<double>();
  const json thresholds = results.value("warning_thresholds", json::object());
  const double vessel_mm = thresholds.value("vessel_clearance_mm", 0.0);
  const double pleura_mm = thresholds.value("pleura_distance_mm", 0.0);
  const bool fissures = thresholds.value("fissure_crossing", false);
  const json needle = results.value("needle", json::object());
  const json needed_clearance =
      needle.contains("diameter_mm")
          ? json(0.5 * needle["diameter_mm"].get<double>() + results.value("safety_margin_mm", 0.0))
          : json(nullptr);
  for (json& t : results.at("targets")) {
    json warnings = json::array();
    const auto warn = [&](const char* code, const std::string& reason, const json& value,
                          const json& threshold) {
      warnings.push_back(
          {{"code", code}, {"reason", reason}, {"value", value}, {"threshold", threshold}});
    };
    const bool has_plan = t.contains("plan") && t["plan"].is_object();
    const json problem = t.value("target_problem", json(nullptr));
    if (problem.is_string()) {
      warn("target_not_plannable", "not planned: " + problem.get<std::string>(),
           t.value("target_clearance_mm", json(nullptr)), needed_clearance);
    }
    const double r = t.value("best_radius_mm", 0.0);
    if (has_plan && r < tolerance) {
      warn("below_placement_tolerance",
           "R " + mm(r, 2) + " is below the placement tolerance " + mm(tolerance) +
               ": a hand-off error that large may leave the certified region",
           r, tolerance);
    }
    const json path = t.value("path", json(nullptr));
    if (path.is_object()) {
      for (const json& c : path.value("clearances", json::array())) {
        if (c.value("structure", "") == "vessels" && c["clearance_mm"].is_number() &&
            c["clearance_mm"].get<double>() < vessel_mm) {
          warn("vessel_clearance",
               "the plan passes " + mm(c["clearance_mm"].get<double>(), 2) + " from a vessel " +
                   mm(c["at_mm"].get<double>()) + " from p_1, closer than " + mm(vessel_mm),
               c["clearance_mm"], vessel_mm);
        }
      }
      const json& crossings = path["fissure_crossings"];
      if (fissures && crossings.is_array() && !crossings.empty()) {
        std::string where;
        for (const json& c : crossings)
          where += (where.empty() ? "" : ", ") + mm(c["at_mm"].get<double>());
        warn("fissure_crossed",
             "the plan crosses a fissure " + std::to_string(crossings.size()) + " time" +
                 (crossings.size() == 1 ? "" : "s") + " (at " + where +
                 " from p_1): crossing a fissure raises the risk of a pneumothorax",
             crossings.size(), 0);
      }
    }
    if (path.is_object()) {
      const json airways = path.value("airway_crossings", json::array());
      if (airways.is_array() && !airways.empty()) {
        std::string where;
        for (const json& c : airways)
          where += (where.empty() ? "" : ", ") + mm(c.value("at_mm", 0.0));
        warn("airway_crossed",
             "the plan passes through an airway lumen " + std::to_string(airways.size()) + " time" +
                 (airways.size() == 1 ? "" : "s") + " after leaving the wall (at " + where +
                 " from p_1): another bronchus, or a gap in the airway wall, whose wall the "
                 "needle would pierce twice",
             airways.size(), 0);
      }
    }
    const json pleura = t.value("target_pleura_distance_mm", json(nullptr));
    if (pleura.is_number() && pleura.get<double>() < pleura_mm) {
      warn("target_near_pleura",
           "the target is " + mm(pleura.get<double>()) + " from the pleura, closer than " +
               mm(pleura_mm),
           pleura, pleura_mm);
    }
    t["warnings"] = std::move(warnings);
  }
}

}  // namespace bullseye::pipeline
