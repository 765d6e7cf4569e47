#include "planning/node_index.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

// Degenerate layouts: a plane, a line of repeated values, coincident points. Leaves
// that cannot split must still be found, and every point must stay reachable.
TEST(NodeIndex, MatchesBruteForceOnCoincidentAndCoplanarPoints) {
  Random random(5);
  NodeIndex index;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d p(std::floor(random.uniform(0, 4)), random.uniform(-10, 10), 0.0);
    if (i % 3 == 0)
      p = Eigen::Vector3d(1.0, 2.0, 0.0);  // a third of all points on one spot
    points.push_back(p);
    index.insert(i, p);
    if (i % 41 != 0)
      continue;
    for (int q = 0; q < 10; ++q) {
      const Eigen::Vector3d query(random.uniform(-1, 5), random.uniform(-12, 12),
                                  random.uniform(-1, 1));
      const auto metric = [&](int id) {
        return (points[static_cast<std::size_t>(id)] - query).norm() + 0.001 * (1 + id % 7);
      };
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= i; ++k) {
        if (metric(k) < best_d) {
          best_d = metric(k);
          best = k;
        }
      }
      EXPECT_EQ(index.nearest(query, metric).id, best);
    }
  }
}

TEST(NodeIndex, ABudgetedSearchIsDeterministic) {
  const auto fill = [](NodeIndex& index) {
    Random random(9);
    for (int i = 0; i < 5000; ++i)
      index.insert(i, Eigen::Vector3d(random.uniform(-50, 50), random.uniform(-50, 50),
                                      random.uniform(-50, 50)));
  };
  NodeIndex a;
  NodeIndex b;
  fill(a);
  fill(b);
  const Eigen::Vector3d query(3, 4, 5);
  const auto metric = [&](int id) {
    (void)id;
    return 100.0;  // >= every Euclidean distance here: nothing is pruned by it
  };
  int examined = 0;
  const auto counting = [&](int id) {
    ++examined;
    return metric(id);
  };
  const NodeIndex::Nearest first = a.nearest(query, counting, 10);
  EXPECT_EQ(examined, 10);
  EXPECT_EQ(b.nearest(query, metric, 10).id, first.id);
  EXPECT_GE(first.id, 0);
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
