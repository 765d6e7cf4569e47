#include "geometry/frames.hpp"

#include <gtest/gtest.h>

namespace bullseye {
namespace {

TEST(Frames, RasAndLpsNegateTheFirstTwoAxes) {
  const Eigen::Vector3d lps(10.0, -20.0, 30.0);
  const Eigen::Vector3d ras = rasFromLps(lps);
  EXPECT_DOUBLE_EQ(ras.x(), -10.0);
  EXPECT_DOUBLE_EQ(ras.y(), 20.0);
  EXPECT_DOUBLE_EQ(ras.z(), 30.0);
}

TEST(Frames, ConversionIsItsOwnInverse) {
  const Eigen::Vector3d p(1.5, -2.25, 7.0);
  EXPECT_TRUE(lpsFromRas(rasFromLps(p)).isApprox(p));
  EXPECT_TRUE(rasFromLps(lpsFromRas(p)).isApprox(p));
  EXPECT_TRUE((rasLpsFlip() * p).isApprox(rasFromLps(p)));
}

}  // namespace
}  // namespace bullseye
