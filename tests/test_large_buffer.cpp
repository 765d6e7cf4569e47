#include "large_buffer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "env/voxel_grid.hpp"

namespace bullseye {
namespace {

// Huge pages are advice: the values are those of a plain vector, large or small.
TEST(LargeBuffer, LargeVectorsHoldTheirFillLikeAnyVector) {
  // 3 M floats are advised; 10 M (40 MB) are also faulted in from every core.
  for (std::size_t n :
       {std::size_t{0}, std::size_t{7}, std::size_t{3} << 20, std::size_t{10} << 20}) {
    const std::vector<float> v = largeVector<float>(n, 2.5F);
    ASSERT_EQ(v.size(), n);
    EXPECT_TRUE(std::all_of(v.begin(), v.end(), [](float x) { return x == 2.5F; }));
    const std::vector<std::uint8_t> zeros = largeVector<std::uint8_t>(n);
    EXPECT_EQ(zeros, std::vector<std::uint8_t>(n, 0));
  }
  GridGeometry g;
  g.size = {256, 256, 64};  // 4 M voxels: advised
  const LabelVolume volume(g, 3);
  EXPECT_EQ(volume.data.size(), g.voxelCount());
  EXPECT_TRUE(
      std::all_of(volume.data.begin(), volume.data.end(), [](std::uint8_t x) { return x == 3; }));
}

TEST(LargeBuffer, AdviceOnOddRangesIsHarmless) {
  adviseHugePages(nullptr, std::size_t{1} << 30);
  std::vector<char> small(100, 'x');
  adviseHugePages(small.data(), small.size());
  std::vector<char> big(std::size_t{20} << 20, 'y');
  adviseHugePages(big.data() + 1, big.size() - 3);  // unaligned both ends
  EXPECT_EQ(big[1], 'y');
  EXPECT_EQ(big.back(), 'y');
  EXPECT_EQ(small[99], 'x');
}

// Faulting pages in never changes what they hold, whatever the range's alignment.
TEST(LargeBuffer, PrefaultingKeepsTheContents) {
  prefaultInParallel(nullptr, std::size_t{1} << 30);
  std::vector<std::uint32_t> big(std::size_t{12} << 20);  // 48 MB
  for (std::size_t i = 0; i < big.size(); ++i)
    big[i] = static_cast<std::uint32_t>(i * 2654435761U);
  prefaultInParallel(reinterpret_cast<const char*>(big.data()) + 1, big.size() * 4 - 3);
  prefaultInParallel(big.data(), big.size() * sizeof(std::uint32_t));
  for (std::size_t i = 0; i < big.size(); ++i)
    ASSERT_EQ(big[i], static_cast<std::uint32_t>(i * 2654435761U)) << i;
  std::vector<char> small(100, 'x');
  prefaultInParallel(small.data(), small.size());
  EXPECT_EQ(small[99], 'x');
}

}  // namespace
}  // namespace bullseye
