#include "env/volume_ops.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "env_fixtures.hpp"

namespace bullseye {
namespace {

using test::anisotropicGrid;
using test::randomMask;

TEST(CropVolume, KeepsValuesAndRasPositions) {
  const LabelVolume mask = randomMask(anisotropicGrid({11, 9, 7}, true), 0.3, 2);
  const Eigen::Vector3i lo(2, 1, 3);
  const Eigen::Vector3i hi(9, 8, 6);
  const LabelVolume cropped = cropVolume(mask, lo, hi);
  EXPECT_EQ(cropped.grid.size, Eigen::Vector3i(7, 7, 3));
  EXPECT_EQ(cropped.grid.spacing, mask.grid.spacing);
  EXPECT_EQ(cropped.grid.direction, mask.grid.direction);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 7; ++j) {
      for (int i = 0; i < 7; ++i) {
        const Eigen::Vector3i source = lo + Eigen::Vector3i(i, j, k);
        EXPECT_EQ(cropped.at(i, j, k), mask.at(source.x(), source.y(), source.z()));
        const Eigen::Vector3d before = mask.grid.rasFromIndex(source.cast<double>());
        const Eigen::Vector3d after = cropped.grid.rasFromIndex(Eigen::Vector3d(i, j, k));
        EXPECT_LT((before - after).norm(), 1e-12);
      }
    }
  }
}

TEST(CropVolume, ClampsToTheGridAndRejectsEmptyBoxes) {
  const LabelVolume mask = randomMask(anisotropicGrid({5, 6, 7}, false), 0.5, 3);
  const LabelVolume whole = cropVolume(mask, {-3, -1, 0}, {50, 6, 99});
  EXPECT_EQ(whole.grid.size, mask.grid.size);
  EXPECT_EQ(whole.data, mask.data);
  EXPECT_TRUE(whole.grid.matches(mask.grid, 0.0));
  EXPECT_THROW(cropVolume(mask, {2, 2, 2}, {2, 5, 5}), std::invalid_argument);
  EXPECT_THROW(cropVolume(mask, {6, 0, 0}, {9, 5, 5}), std::invalid_argument);
}

TEST(CropVolume, WorksForScalarVolumes) {
  ScalarVolume ct(anisotropicGrid({4, 4, 4}, true));
  for (std::size_t v = 0; v < ct.data.size(); ++v)
    ct.data[v] = static_cast<float>(v);
  const ScalarVolume cropped = cropVolume(ct, {1, 2, 3}, {3, 4, 4});
  EXPECT_EQ(cropped.grid.size, Eigen::Vector3i(2, 2, 1));
  EXPECT_EQ(cropped.at(1, 1, 0), ct.at(2, 3, 3));
}

TEST(NonZeroBounds, IsTheTightestBoxAroundNonZeroVoxels) {
  LabelVolume mask(anisotropicGrid({10, 8, 6}, false));
  EXPECT_FALSE(nonZeroBounds(mask).has_value());
  mask.at(3, 5, 1) = 1;
  mask.at(7, 2, 4) = 2;
  const auto bounds = nonZeroBounds(mask);
  ASSERT_TRUE(bounds.has_value());
  EXPECT_EQ(bounds->first, Eigen::Vector3i(3, 2, 1));
  EXPECT_EQ(bounds->second, Eigen::Vector3i(8, 6, 5));
  // Cropping to the bounds keeps every non-zero voxel.
  const LabelVolume cropped = cropVolume(mask, bounds->first, bounds->second);
  EXPECT_EQ(cropped.at(0, 3, 0), 1);
  EXPECT_EQ(cropped.at(4, 0, 3), 2);
  // By bits: only the voxels with one of them set.
  const auto bit_two = labelBounds(mask, 2);
  ASSERT_TRUE(bit_two.has_value());
  EXPECT_EQ(bit_two->first, Eigen::Vector3i(7, 2, 4));
  EXPECT_EQ(bit_two->second, Eigen::Vector3i(8, 3, 5));
  EXPECT_EQ(labelBounds(mask, 3)->first, bounds->first);
  EXPECT_FALSE(labelBounds(mask, 4).has_value());

  ScalarVolume scalar(anisotropicGrid({3, 3, 3}, false));
  scalar.at(2, 0, 1) = -4.0F;
  const auto scalar_bounds = nonZeroBounds(scalar);
  ASSERT_TRUE(scalar_bounds.has_value());
  EXPECT_EQ(scalar_bounds->first, Eigen::Vector3i(2, 0, 1));
  EXPECT_EQ(scalar_bounds->second, Eigen::Vector3i(3, 1, 2));
}

TEST(ValidateVolume, NamesTheMismatch) {
  LabelVolume mask(anisotropicGrid({2, 2, 2}, false));
  mask.data.resize(7);
  try {
    validateVolume(mask, "test mask");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("test mask holds 7 values for 8 voxels"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bullseye
