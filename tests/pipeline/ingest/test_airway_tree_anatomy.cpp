// The airway tree (src/env/airway_tree.hpp) on anatomy whose tree is known (the
// phantom's branches) and on real anatomy (Med-RAD Patients 1-3, when present).
#include <algorithm>
#include <chrono>
#include <iostream>

#include <gtest/gtest.h>

#include "env/airway_tree.hpp"
#include "env/grid_index_map.hpp"
#include "ingest/case_file.hpp"
#include "ingest/image_io.hpp"
#include "ingest/phantom.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

// The share of a tree's nodes whose nearest voxel is lumen.
double nodesInLumen(const AirwayTree& tree, const LabelVolume& airways) {
  const GridIndexMap map(airways.grid);
  std::size_t inside = 0;
  for (const AirwayNode& n : tree.nodes) {
    const Eigen::Vector3i v = GridIndexMap::nearestVoxel(map.indexFromRas(n.ras));
    inside += airways.grid.inBounds(v.x(), v.y(), v.z()) && airways.at(v.x(), v.y(), v.z()) != 0;
  }
  return static_cast<double>(inside) / static_cast<double>(tree.nodes.size());
}

// A branch's axis a radius short of its end, before its rounded cap.
Eigen::Vector3d lastPoint(const PhantomBranch& b) {
  return b.end - b.radius_mm * (b.end - b.start).normalized();
}

TEST(AirwayTreeAnatomy, ThePhantomsBranchesHaveTheirGenerationsAndRadii) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    PhantomOptions options;
    options.seed = seed;
    const Phantom p = generatePhantom(options);
    const AirwayTree tree = extractAirwayTree(p.airways);
    EXPECT_GT(nodesInLumen(tree, p.airways), 0.97);
    // A branch's generation as the lumen shows it: the forks on its way from the
    // trachea whose children's lumens part before their ends. The phantom numbers a
    // lone child (whose sibling it dropped) one deeper, and two children whose axes stay
    // within their radii of each other are one tube in the map. Between the two, where
    // the lumens part within a shell or two of the end, the front may or may not have
    // split there: those branches and what grows from them are not judged (-1).
    const auto& branches = p.airway_branches;
    const double voxel = p.airways.grid.spacing.maxCoeff();
    const double shell = std::max(1.0, p.airways.grid.spacing.norm());
    std::vector<int> forks(branches.size(), 0);
    for (std::size_t i = 0; i < branches.size(); ++i) {  // parents come first
      for (std::size_t parent = 0; parent < i; ++parent) {
        if ((branches[parent].end - branches[i].start).norm() > 1e-9)
          continue;
        int parting = 0;  // 0: a lone child or one tube, 1: parts, -1: cannot tell
        for (const PhantomBranch& sibling : branches) {
          if ((sibling.start - branches[i].start).norm() > 1e-9 ||
              (sibling.end - branches[i].end).norm() < 1e-9)
            continue;
          const double apart = (lastPoint(sibling) - lastPoint(branches[i])).norm();
          const double lumens = sibling.radius_mm + branches[i].radius_mm;
          parting = apart > lumens + 2.0 * shell + 2.0 * voxel ? 1 : apart < lumens ? 0 : -1;
        }
        forks[i] = forks[parent] < 0 || parting < 0 ? -1 : forks[parent] + parting;
      }
    }
    std::size_t checked = 0, same_generation = 0, radius_close = 0;
    for (std::size_t i = 0; i < branches.size(); ++i) {
      const PhantomBranch& b = branches[i];
      // Past the fork's blur: the lumens of two children are one piece of the front
      // until they part, r / sin(half their angle) past the fork (13 mm for 3.3 mm
      // bronchi 30 degrees apart), so the generation is read at the branch's end.
      const int node = tree.nodeNear(lastPoint(b), 1.0);
      if ((b.end - b.start).norm() < 4.0 * b.radius_mm || node < 0 || forks[i] < 0)
        continue;  // a short branch is mostly fork
      ++checked;
      const AirwayNode& n = tree.nodes[static_cast<std::size_t>(node)];
      same_generation += tree.branches[static_cast<std::size_t>(n.branch)].generation == forks[i];
      radius_close += std::abs(n.radius_mm - b.radius_mm) <= p.airways.grid.spacing.maxCoeff();
    }
    std::cout << "seed " << seed << ": " << tree.nodes.size() << " nodes, " << tree.branches.size()
              << " branches (phantom " << p.airway_branches.size() << "), deepest generation "
              << tree.maxGeneration() << "; " << same_generation << " of " << checked
              << " branch ends at their generation, " << radius_close << " radius within a voxel\n";
    EXPECT_GE(checked, 6u);
    EXPECT_EQ(same_generation, checked);
    EXPECT_GE(radius_close, checked * 9 / 10);
  }
}

class AirwayTreeMedRad : public ::testing::TestWithParam<int> {};

TEST_P(AirwayTreeMedRad, TracesTheBronchialTreeInsideTheLumen) {
  const auto case_file = testing::medradCase(GetParam());
  if (case_file.empty())
    GTEST_SKIP() << "Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)";
  const CaseFile c = loadCaseFile(case_file);
  const LabelVolume airways = readLabelVolume(c.airways.file);
  const long before = testing::peakRssKiB(true);  // the peak from here on
  const auto t0 = std::chrono::steady_clock::now();
  const AirwayTree tree = extractAirwayTree(airways);
  const long peak = testing::peakRssKiB(false);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "Patient" << GetParam() << ": " << tree.nodes.size() << " nodes, "
            << tree.branches.size() << " branches, deepest generation " << tree.maxGeneration()
            << ", " << tree.traced_voxels << " voxels traced, " << tree.disconnected_voxels
            << " not connected to the trachea, " << seconds << " s, "
            << (before > 0 && peak > 0 ? std::to_string((peak - before) / 1024) : std::string("?"))
            << " MiB above the map\n";
  EXPECT_GT(nodesInLumen(tree, airways), 0.97);
  EXPECT_GE(tree.maxGeneration(), 5);
  EXPECT_LT(tree.disconnected_voxels, tree.traced_voxels / 10);
  // The trachea is the widest branch and at generation 0.
  ASSERT_FALSE(tree.branches.empty());
  for (const AirwayBranch& b : tree.branches)
    EXPECT_LE(b.min_radius_mm, tree.branches[0].min_radius_mm + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Patients, AirwayTreeMedRad, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace bullseye::pipeline
