#include "planning/node_index.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "geometry/random.hpp"

namespace bullseye {
namespace {

TEST(NodeIndex, MatchesBruteForceUnderAnArbitraryMetric) {
  Random random(3);
  NodeIndex index;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) {
    points.emplace_back(random.uniform(-50, 50), random.uniform(-50, 50), random.uniform(-50, 50));
    index.insert(i, points.back());
    if (i % 97 != 0)
      continue;
    for (int q = 0; q < 20; ++q) {
      const Eigen::Vector3d query(random.uniform(-60, 60), random.uniform(-60, 60),
                                  random.uniform(-60, 60));
      // A metric >= Euclidean that also rules some points out (odd ids unreachable
      // beyond 20 mm), like a steering arc that cannot bend enough.
      const auto metric = [&](int id) {
        const double d = (points[static_cast<std::size_t>(id)] - query).norm();
        if (id % 2 == 1 && d > 20.0)
          return std::numeric_limits<double>::infinity();
        return d * (1.0 + 0.01 * (id % 5));
      };
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= i; ++k) {
        const double d = metric(k);
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      const NodeIndex::Nearest found = index.nearest(query, metric);
      EXPECT_EQ(found.id, best);
      EXPECT_DOUBLE_EQ(found.distance, best_d);
    }
  }
  EXPECT_EQ(index.size(), 3000U);
}

TEST(NodeIndex, EmptyIndexFindsNothing) {
  NodeIndex index;
  EXPECT_EQ(index.nearest(Eigen::Vector3d::Zero(), [](int) { return 1.0; }).id, -1);
}

TEST(Random, IsDeterministicAndUniformEnough) {
  Random a(42);
  Random b(42);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
    sum += x;
  }
  EXPECT_NEAR(sum / 10000.0, 0.5, 0.02);
  EXPECT_NE(Random::derive(1, 0), Random::derive(1, 1));
  EXPECT_NEAR(a.unitVector().norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace bullseye
