#include "planning/path_risks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "env/structure_mask.hpp"

namespace bullseye {
namespace {

// A box of lung 60 x 60 x 80 mm (voxels 1 x 1 x 0.8 mm) with a shell outside it, a
// vessel along z at x = 40, y = 30 for z in [20, 60], a one-voxel fissure sheet at
// z = 49.6 and an airway lumen around the z axis x = y = 30 for z in [8, 12].
LabelVolume box() {
  GridGeometry grid;
  grid.size = Eigen::Vector3i(60, 60, 100);
  grid.spacing = Eigen::Vector3d(1.0, 1.0, 0.8);
  LabelVolume s(grid, 0);
  for (int k = 0; k < grid.size.z(); ++k) {
    for (int j = 0; j < grid.size.y(); ++j) {
      for (int i = 0; i < grid.size.x(); ++i) {
        const Eigen::Vector3d p = grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        std::uint8_t v = 0;
        if (i < 3 || i >= 57 || j < 3 || j >= 57 || k < 2 || k >= 98)
          v |= structure::kOutsideLung;
        if (std::hypot(p.x() - 40.0, p.y() - 30.0) <= 3.0 && p.z() >= 20.0 && p.z() <= 60.0)
          v |= structure::kVessel;
        if (k == 62)
          v |= structure::kFissure;
        if (std::abs(p.x() - 30.0) < 2.0 && std::abs(p.y() - 30.0) < 2.0 && p.z() >= 8.0 &&
            p.z() <= 12.0)
          v |= structure::kAirway;
        s.at(i, j, k) = v;
      }
    }
  }
  return s;
}

// The RAS centres of every voxel with `bit`.
std::vector<Eigen::Vector3d> centresWith(const LabelVolume& s, std::uint8_t bit) {
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < s.grid.size.z(); ++k)
    for (int j = 0; j < s.grid.size.y(); ++j)
      for (int i = 0; i < s.grid.size.x(); ++i)
        if ((s.at(i, j, k) & bit) != 0)
          centres.push_back(s.grid.rasFromIndex(Eigen::Vector3d(i, j, k)));
  return centres;
}

// The exact minimum over the plan (sampled ten times as densely as any voxel) of the
// exact distance to every voxel centre with `bit`; 0 inside such a voxel (a voxel is
// solid, as for the planner's clearance).
double bruteForceMinimum(const Plan& plan, const LabelVolume& s, std::uint8_t bit) {
  const std::vector<Eigen::Vector3d> centres = centresWith(s, bit);
  double best = std::numeric_limits<double>::infinity();
  for (const PlanSample& sample : plan.sample(0.02)) {
    const Eigen::Vector3d ijk = s.grid.indexFromRas(sample.pose.position);
    const Eigen::Vector3i v(static_cast<int>(std::floor(ijk.x() + 0.5)),
                            static_cast<int>(std::floor(ijk.y() + 0.5)),
                            static_cast<int>(std::floor(ijk.z() + 0.5)));
    if (s.grid.inBounds(v.x(), v.y(), v.z()) && (s.at(v.x(), v.y(), v.z()) & bit) != 0)
      return 0.0;
    for (const Eigen::Vector3d& c : centres)
      best = std::min(best, (c - sample.pose.position).norm());
  }
  return best;
}

Plan straightUp(double length) {
  Plan plan;
  plan.append(Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(30.0, 30.0, 5.0)), kStraight,
                  length, 0.0});
  return plan;
}

const std::vector<std::uint8_t> kAll = {structure::kVessel, structure::kOutsideLung,
                                        structure::kFissure, structure::kExtraObstacle};

TEST(PathRisks, StraightPlanMatchesTheAnalyticAnatomy) {
  const LabelVolume s = box();
  const Plan plan = straightUp(60.0);
  const PathRisks r = pathRisks(plan, s, kAll);
  ASSERT_EQ(r.clearances.size(), 4U);
  EXPECT_DOUBLE_EQ(r.sample_step_mm, 0.2);
  EXPECT_DOUBLE_EQ(r.plan_length_mm, 60.0);
  // The vessel's nearest voxel centres are at x = 37, 7 mm from the plan, along z 20..60.
  EXPECT_NEAR(r.clearances[0].clearance_mm, 7.0 - 0.1, 1e-9);
  EXPECT_GE(r.clearances[0].at_mm, 15.0 - 1e-9);
  EXPECT_LE(r.clearances[0].at_mm, 55.0 + 1e-9);
  // The pleura: the shell below z = 1.6 (k = 1 at z 0.8) is 4.2 mm below p_1.
  EXPECT_NEAR(r.clearances[1].clearance_mm, 4.2 - 0.1, 1e-9);
  EXPECT_NEAR(r.clearances[1].at_mm, 0.0, 1e-9);
  // Through the fissure sheet: distance 0 there, and one crossing at z = 49.6.
  EXPECT_DOUBLE_EQ(r.clearances[2].clearance_mm, 0.0);
  ASSERT_EQ(r.fissure_crossings.size(), 1U);
  // Within the sheet voxel (z 49.2 .. 50.0): the middle of the samples inside it.
  EXPECT_NEAR(r.fissure_crossings[0].at_mm, 44.6, 0.2 + 1e-9);
  EXPECT_NEAR(r.fissure_crossings[0].ras.z(), 49.6, 0.2 + 1e-9);
  // No extra obstacle anywhere: beyond the horizon.
  EXPECT_TRUE(r.clearances[3].beyond_horizon);
  // Parenchyma: the whole plan but the airway lumen (voxels of z 8.0 .. 12.0, so
  // 7.6 .. 12.4 mm) and the fissure sheet (49.2 .. 50.0).
  EXPECT_NEAR(r.parenchyma_depth_mm, 60.0 - 4.8 - 0.8, 2.0 * r.sample_step_mm);
}

TEST(PathRisks, ClearanceIsALowerBoundWithinHalfAStepOfBruteForce) {
  const LabelVolume s = box();
  // Curving toward the vessel and away, for several bends and steps.
  for (const double gamma : {-M_PI / 2.0, 1.0, M_PI / 2.0}) {
    for (const double step : {0.0, 0.5}) {
      Plan plan;
      plan.append(Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(31.3, 28.7, 5.0)), 120.0,
                      58.0, gamma});
      PathRiskOptions options;
      options.sample_step_mm = step;
      const PathRisks r = pathRisks(plan, s, kAll, options);
      for (std::size_t b = 0; b < 3; ++b) {
        const double exact = bruteForceMinimum(plan, s, kAll[b]);
        EXPECT_LE(r.clearances[b].clearance_mm, exact + 1e-9) << "bit " << int(kAll[b]);
        EXPECT_GE(r.clearances[b].clearance_mm + 0.5 * r.sample_step_mm + 0.02, exact)
            << "bit " << int(kAll[b]) << " gamma " << gamma;
      }
    }
  }
}

// The exact minimum over the plan (sampled as densely as bruteForceMinimum) of the
// distance to the nearest whole voxel cell with `bit` (the grid is axis-aligned).
double bruteForceCellMinimum(const Plan& plan, const LabelVolume& s, std::uint8_t bit) {
  const std::vector<Eigen::Vector3d> centres = centresWith(s, bit);
  const Eigen::Vector3d half = 0.5 * s.grid.spacing;
  double best = std::numeric_limits<double>::infinity();
  for (const PlanSample& sample : plan.sample(0.02)) {
    for (const Eigen::Vector3d& c : centres) {
      const Eigen::Vector3d outside = ((sample.pose.position - c).cwiseAbs() - half).cwiseMax(0.0);
      best = std::min(best, outside.norm());
    }
  }
  return best;
}

// As the planner's cube obstacle model: never more than the distance to the cells,
// and at most the half diagonal less half the smallest spacing below it (plus the
// sampling's half step).
TEST(PathRisks, WithVoxelCellsTheClearanceIsALowerBoundOfTheDistanceToTheCells) {
  const LabelVolume s = box();
  const double half_diagonal = 0.5 * s.grid.spacing.norm();
  const double half_smallest = 0.5 * s.grid.spacing.minCoeff();
  for (const double gamma : {-M_PI / 2.0, 1.0, M_PI / 2.0}) {
    Plan plan;
    plan.append(Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(31.3, 28.7, 5.0)), 120.0,
                    58.0, gamma});
    PathRiskOptions centres;
    PathRiskOptions cells;
    cells.voxel_cells = true;
    const PathRisks by_centres = pathRisks(plan, s, kAll, centres);
    const PathRisks by_cells = pathRisks(plan, s, kAll, cells);
    for (std::size_t b = 0; b < 2; ++b) {  // the vessel and the pleura
      SCOPED_TRACE(testing::Message() << "bit " << int(kAll[b]) << " gamma " << gamma);
      const double exact = bruteForceCellMinimum(plan, s, kAll[b]);
      const double c = by_cells.clearances[b].clearance_mm;
      EXPECT_LE(c, exact + 1e-9);
      EXPECT_GE(c + 0.5 * by_cells.sample_step_mm + (half_diagonal - half_smallest) + 0.02, exact);
      EXPECT_NEAR(c, std::max(0.0, by_centres.clearances[b].clearance_mm - half_diagonal), 1e-12);
    }
  }
}

TEST(PathRisks, BeyondTheHorizonIsSaidSo) {
  const LabelVolume s = box();
  PathRiskOptions options;
  options.horizon_mm = 5.0;
  const PathRisks r = pathRisks(straightUp(60.0), s, {structure::kVessel}, options);
  ASSERT_EQ(r.clearances.size(), 1U);
  EXPECT_TRUE(r.clearances[0].beyond_horizon) << "the vessel is 7 mm away";
  EXPECT_DOUBLE_EQ(r.clearances[0].clearance_mm, 5.0 - 0.5 * r.sample_step_mm);
  options.horizon_mm = 8.0;
  EXPECT_FALSE(
      pathRisks(straightUp(60.0), s, {structure::kVessel}, options).clearances[0].beyond_horizon);
}

// The box's lumen (z 8 .. 12, nearest voxels 7.6 .. 12.4 mm) lies across a plan
// that starts 3 mm below it in the tissue: one crossing, in its middle.
TEST(PathRisks, APlanThroughAnotherAirwayLumenCrossesIt) {
  const LabelVolume s = box();
  const PathRisks r = pathRisks(straightUp(60.0), s, kAll);
  ASSERT_EQ(r.airway_crossings.size(), 1U);
  EXPECT_NEAR(r.airway_crossings[0].at_mm, 5.0, 0.2 + 1e-9);
  EXPECT_NEAR(r.airway_crossings[0].ras.z(), 10.0, 0.2 + 1e-9);
  EXPECT_NEAR(r.airway_crossings[0].length_mm, 4.8, 2.0 * r.sample_step_mm);
}

// Leaving the lumen the plan starts in is not a crossing; coming back into it is.
TEST(PathRisks, TheLumenThePlanStartsInIsNotACrossing) {
  const LabelVolume s = box();
  Plan out;
  out.append(Arc{Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(30.0, 30.0, 10.0)), kStraight,
                 30.0, 0.0});
  EXPECT_TRUE(pathRisks(out, s, kAll).airway_crossings.empty());
  Pose back = out.endPose();
  back.rotation.col(2) *= -1.0;
  back.rotation.col(1) *= -1.0;
  out.append(Arc{back, kStraight, 25.0, 0.0});  // down to z = 15, then 15 -> 11
  out.append(Arc{out.endPose(), kStraight, 4.0, 0.0});
  const PathRisks r = pathRisks(out, s, kAll);
  ASSERT_EQ(r.airway_crossings.size(), 1U);
  EXPECT_GT(r.airway_crossings[0].at_mm, 55.0);
}

TEST(PathRisks, APlanShortOfTheFissureCrossesNone) {
  const LabelVolume s = box();
  EXPECT_TRUE(pathRisks(straightUp(40.0), s, kAll).fissure_crossings.empty());
  // Ending within a voxel's circumradius of the sheet counts: near misses warn.
  EXPECT_EQ(pathRisks(straightUp(44.6 - 0.6), s, kAll).fissure_crossings.size(), 1U);
  // Back and forth through the sheet: two crossings.
  Plan twice = straightUp(50.0);
  Pose back = twice.endPose();
  back.rotation.col(2) *= -1.0;
  back.rotation.col(1) *= -1.0;
  twice.append(Arc{back, kStraight, 10.0, 0.0});
  EXPECT_EQ(pathRisks(twice, s, kAll).fissure_crossings.size(), 2U);
}

TEST(PathRisks, APlanThroughAFissureVoxelBetweenTwoSamplesStillCrossesIt) {
  LabelVolume s = box();
  for (std::uint8_t& v : s.data)
    v &= static_cast<std::uint8_t>(~structure::kFissure);
  s.at(30, 30, 62) |= structure::kFissure;  // centre (30, 30, 49.6), 1 x 1 x 0.8 mm
  // Along x through a corner of that voxel (0.45 mm off its centre in y, 0.35 in z),
  // sampled every 2 mm: no sample's nearest voxel is it.
  Plan plan;
  Eigen::Matrix3d along_x;
  along_x << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // heading +x
  plan.append(Arc{Pose(along_x, Eigen::Vector3d(9.0, 30.45, 49.95)), kStraight, 40.0, 0.0});
  PathRiskOptions coarse;
  coarse.sample_step_mm = 2.0;
  const PathRisks r = pathRisks(plan, s, {structure::kFissure}, coarse);
  ASSERT_EQ(r.fissure_crossings.size(), 1U);
  EXPECT_NEAR(r.fissure_crossings[0].at_mm, 21.0, 2.0 + 1e-9);
  // A plan running along the sheet, just off its centres, grazes it once, not once a voxel.
  const LabelVolume sheet = box();
  Plan along;
  along.append(Arc{Pose(along_x, Eigen::Vector3d(10.0, 30.0, 49.6 + 0.45)), kStraight, 40.0, 0.0});
  EXPECT_EQ(pathRisks(along, sheet, {structure::kFissure}).fissure_crossings.size(), 1U);
}

TEST(PathRisks, DistanceToAStructureIsExact) {
  const LabelVolume s = box();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(5.0, 55.0);
  for (int n = 0; n < 20; ++n) {
    const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
    double exact = std::numeric_limits<double>::infinity();
    for (int k = 0; k < s.grid.size.z(); ++k)
      for (int j = 0; j < s.grid.size.y(); ++j)
        for (int i = 0; i < s.grid.size.x(); ++i)
          if ((s.at(i, j, k) & structure::kOutsideLung) != 0)
            exact = std::min(exact, (s.grid.rasFromIndex(Eigen::Vector3d(i, j, k)) - p).norm());
    EXPECT_NEAR(distanceToStructure(p, s, structure::kOutsideLung), exact, 1e-9);
  }
  EXPECT_TRUE(std::isinf(distanceToStructure({30, 30, 30}, s, structure::kExtraObstacle)));
  EXPECT_TRUE(std::isnan(distanceToStructure({std::nan(""), 30, 30}, s, structure::kOutsideLung)))
      << "a non-finite point is no distance, and ends";
}

TEST(PathRisks, TheFissureSheetCutsTheLungIntoTwoRegionsUnlessItHasAHoleNearby) {
  LabelVolume s = box();
  constexpr std::uint8_t kCut = structure::kOutsideLung | structure::kFissure;
  const Eigen::Vector3d below(30.0, 30.0, 20.0);
  const Eigen::Vector3d above(30.0, 30.0, 60.0);
  EXPECT_EQ(sameRegion(s, kCut, below, Eigen::Vector3d(20.0, 40.0, 45.0), {}, 5.0), true);
  EXPECT_EQ(sameRegion(s, kCut, below, above, {}, 50.0), false);
  EXPECT_EQ(sameRegion(s, kCut, below, above, {}, 5.0), false);
  EXPECT_EQ(sameRegion(s, kCut, below, Eigen::Vector3d(30.0, 30.0, 49.6), {}, 5.0), std::nullopt)
      << "the goal is in the sheet";
  // A hole in the sheet 15 mm to the side: found with a margin that reaches it.
  for (int j = 28; j <= 32; ++j)
    for (int i = 43; i <= 47; ++i)
      s.at(i, j, 62) = 0;
  EXPECT_EQ(sameRegion(s, kCut, below, above, {}, 20.0), true);
  EXPECT_EQ(sameRegion(s, kCut, below, above, {}, 5.0), false) << "beyond the margin";
  EXPECT_EQ(sameRegion(s, kCut, below, above, {Eigen::Vector3d(45.0, 30.0, 40.0)}, 5.0), true)
      << "the box holds the points given";
}

TEST(PathRisks, AnEmptyPlanIsRefused) {
  EXPECT_THROW(pathRisks(Plan(), box(), kAll), std::invalid_argument);
}

}  // namespace
}  // namespace bullseye
