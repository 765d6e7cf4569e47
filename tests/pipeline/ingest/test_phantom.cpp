#include "ingest/phantom.hpp"

#include <algorithm>
#include <array>

#include <gtest/gtest.h>

namespace bullseye::pipeline {
namespace {

TEST(Phantom, IsDeterministicPerSeed) {
  const Phantom a = generatePhantom({});
  const Phantom b = generatePhantom({});
  PhantomOptions other;
  other.seed = 2;
  const Phantom c = generatePhantom(other);
  EXPECT_EQ(a.ct.data, b.ct.data);
  EXPECT_EQ(a.airways.data, b.airways.data);
  EXPECT_NE(a.airways.data, c.airways.data);
  EXPECT_LE(a.ct.grid.voxelCount(), 200u * 200u * 200u);
}

TEST(Phantom, AnatomyFollowsTheSpecification) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    PhantomOptions options;
    options.seed = seed;
    const Phantom p = generatePhantom(options);
    int generations = 0;
    for (const auto& b : p.airway_branches)
      generations = std::max(generations, b.generation);
    EXPECT_GE(generations, 5);
    for (const auto& b : p.airway_branches) {
      if (b.generation > 0) {
        EXPECT_LE(b.radius_mm, 8.0 * std::pow(0.8, b.generation) + 1e-9);
      }
    }
    EXPECT_GE(p.nodule_list.size(), 2u);
    EXPECT_LE(p.nodule_list.size(), 3u);
    for (const auto& n : p.nodule_list) {
      EXPECT_GE(n.airway_wall_distance_mm, 20.0);
      EXPECT_LE(n.airway_wall_distance_mm, 60.0);
      EXPECT_GE(n.vessel_distance_mm, 3.0);
    }
    // Vessels never touch airways; the lung contains the airways inside it.
    std::size_t overlap = 0, lung_airway = 0;
    for (std::size_t i = 0; i < p.airways.data.size(); ++i) {
      overlap += p.airways.data[i] && p.vessels.data[i];
      lung_airway += p.airways.data[i] && p.lung.data[i];
    }
    EXPECT_EQ(overlap, 0u);
    EXPECT_GT(lung_airway, 0u);
    // Five lobes inside the lung, off the airways and vessels, each where the fissure
    // planes put it.
    std::array<std::size_t, 6> per_lobe{};
    std::size_t misplaced = 0;
    for (int k = 0; k < p.lobes.grid.size.z(); ++k)
      for (int j = 0; j < p.lobes.grid.size.y(); ++j)
        for (int i = 0; i < p.lobes.grid.size.x(); ++i) {
          const std::uint8_t lobe = p.lobes.at(i, j, k);
          ASSERT_LE(lobe, 5);
          ++per_lobe[lobe];
          if (lobe == 0)
            continue;
          misplaced += p.lung.at(i, j, k) == 0 || p.airways.at(i, j, k) != 0 ||
                       p.vessels.at(i, j, k) != 0 ||
                       phantomLobeOf(p.lobes.grid.rasFromIndex(Eigen::Vector3d(i, j, k))) != lobe;
        }
    EXPECT_EQ(misplaced, 0u);
    for (std::size_t lobe = 1; lobe <= 5; ++lobe)
      EXPECT_GT(per_lobe[lobe], 10000u) << kPhantomLobes[lobe - 1];
    // HU: air outside, lung parenchyma, contrast vessels.
    EXPECT_FLOAT_EQ(p.ct.at(0, 0, 0), -1000.0f);
    const auto& v = p.vessel_branches.front();
    const Eigen::Vector3d ijk = p.ct.grid.indexFromRas(v.start + 0.5 * (v.end - v.start));
    EXPECT_FLOAT_EQ(
        p.ct.at(static_cast<int>(std::lround(ijk.x())), static_cast<int>(std::lround(ijk.y())),
                static_cast<int>(std::lround(ijk.z()))),
        200.0f);
  }
}

}  // namespace
}  // namespace bullseye::pipeline
