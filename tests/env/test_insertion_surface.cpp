#include "env/insertion_surface.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

#include "env/triangle_primitives.hpp"
#include "env_fixtures.hpp"
#include "support/test_meshes.hpp"

namespace bullseye {
namespace {

// --- brute-force oracles, written independently of the BVH's primitives ---------

struct OracleHit {
  double t = 0.0;
  double edge_margin = 0.0;  // smallest barycentric coordinate of the hit
};

// Plane intersection, then the signs of the three sub-triangle areas.
std::optional<OracleHit> oracleSegmentHit(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                          const Eigen::Vector3d& v2) {
  const Eigen::Vector3d n = (v1 - v0).cross(v2 - v0);
  const Eigen::Vector3d d = b - a;
  const double denominator = n.dot(d);
  if (denominator == 0.0)
    return std::nullopt;
  const double t = n.dot(v0 - a) / denominator;
  if (t < 0.0 || t > 1.0)
    return std::nullopt;
  const Eigen::Vector3d x = a + t * d;
  const double area2 = n.squaredNorm();
  const double w0 = n.dot((v2 - v1).cross(x - v1)) / area2;
  const double w1 = n.dot((v0 - v2).cross(x - v2)) / area2;
  const double w2 = n.dot((v1 - v0).cross(x - v0)) / area2;
  const double margin = std::min({w0, w1, w2});
  if (margin < 0.0)
    return std::nullopt;
  return OracleHit{t, margin};
}

// The plane projection when it falls inside, else the nearest of the three edges.
double oracleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& v0,
                      const Eigen::Vector3d& v1, const Eigen::Vector3d& v2) {
  const Eigen::Vector3d n = (v1 - v0).cross(v2 - v0).normalized();
  const Eigen::Vector3d x = p - n.dot(p - v0) * n;
  const bool inside = n.dot((v1 - v0).cross(x - v0)) >= 0.0 &&
                      n.dot((v2 - v1).cross(x - v1)) >= 0.0 &&
                      n.dot((v0 - v2).cross(x - v2)) >= 0.0;
  if (inside)
    return (p - x).norm();
  const auto segment = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
    const double u = std::clamp((p - s).dot(e - s) / (e - s).squaredNorm(), 0.0, 1.0);
    return (p - (s + u * (e - s))).norm();
  };
  return std::min({segment(v0, v1), segment(v1, v2), segment(v2, v0)});
}

Eigen::Vector3d corner(const TriangleMesh& mesh, std::size_t t, int k) {
  return mesh.corner(t, k);
}

class InsertionSurfaceOnBumpySphere : public ::testing::Test {
 protected:
  const Eigen::Vector3d centre_{3.0, -7.0, 20.0};
  const double radius_ = 10.0;
  InsertionSurface surface_{test::bumpySphere(24, 37, 10.0, Eigen::Vector3d(3.0, -7.0, 20.0))};
  std::mt19937 rng_{12345};

  Eigen::Vector3d randomPoint(double half_width) {
    std::uniform_real_distribution<double> u(-half_width, half_width);
    return centre_ + Eigen::Vector3d(u(rng_), u(rng_), u(rng_));
  }
};

TEST_F(InsertionSurfaceOnBumpySphere, IsClosedWithOutwardNormals) {
  const TriangleMesh& mesh = surface_.mesh();
  EXPECT_EQ(surface_.triangleCount(), 2U * 37U * 23U);
  EXPECT_EQ(surface_.adjacency().openEdgeCount(), 0U);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Eigen::Vector3d n = surface_.normal(static_cast<int>(t));
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    EXPECT_GT(n.dot(mesh.centroid(t) - centre_), 0.0) << "triangle " << t;
  }
  Eigen::Vector3d lo = mesh.vertices[0];
  Eigen::Vector3d hi = lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_EQ(surface_.boundsMin(), lo);
  EXPECT_EQ(surface_.boundsMax(), hi);
}

TEST_F(InsertionSurfaceOnBumpySphere, FirstHitMatchesBruteForce) {
  const TriangleMesh& mesh = surface_.mesh();
  int hits = 0;
  int misses = 0;
  int ambiguous = 0;
  for (int n = 0; n < 600; ++n) {
    const Eigen::Vector3d a = randomPoint(1.5 * radius_);
    // Mix long segments (cross the surface) and short ones (mostly miss).
    const Eigen::Vector3d b = n % 3 == 0
                                  ? Eigen::Vector3d(a + 0.2 * (randomPoint(radius_) - centre_))
                                  : randomPoint(1.5 * radius_);
    double best_t = std::numeric_limits<double>::infinity();
    double second_t = best_t;
    double margin = 0.0;
    int best_triangle = -1;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      const auto hit =
          oracleSegmentHit(a, b, corner(mesh, t, 0), corner(mesh, t, 1), corner(mesh, t, 2));
      if (!hit)
        continue;
      if (hit->t < best_t) {
        second_t = best_t;
        best_t = hit->t;
        best_triangle = static_cast<int>(t);
        margin = hit->edge_margin;
      } else {
        second_t = std::min(second_t, hit->t);
      }
    }
    const auto got = surface_.firstHit(a, b);
    // A segment through an edge or corner is legitimately claimed by either side.
    if (best_triangle >= 0 && (margin < 1e-9 || second_t - best_t < 1e-9)) {
      ++ambiguous;
      continue;
    }
    if (best_triangle < 0) {
      ++misses;
      EXPECT_FALSE(got.has_value()) << "query " << n;
      continue;
    }
    ++hits;
    ASSERT_TRUE(got.has_value()) << "query " << n;
    EXPECT_EQ(got->triangle, best_triangle) << "query " << n;
    EXPECT_NEAR(got->t, best_t, 1e-9);
    EXPECT_LT((got->point - (a + best_t * (b - a))).norm(), 1e-9);
  }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 50);
  EXPECT_LT(ambiguous, 6);
}

TEST_F(InsertionSurfaceOnBumpySphere, ClosestPointMatchesBruteForce) {
  const TriangleMesh& mesh = surface_.mesh();
  for (int n = 0; n < 600; ++n) {
    const Eigen::Vector3d p = randomPoint(1.6 * radius_);
    double best = std::numeric_limits<double>::infinity();
    double second = best;
    int best_triangle = -1;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      const double d =
          oracleDistance(p, corner(mesh, t, 0), corner(mesh, t, 1), corner(mesh, t, 2));
      if (d < best) {
        second = best;
        best = d;
        best_triangle = static_cast<int>(t);
      } else {
        second = std::min(second, d);
      }
    }
    const InsertionSurface::ClosestPoint got = surface_.closestPoint(p);
    ASSERT_NEAR(got.distance, best, 1e-9) << "query " << n;
    EXPECT_NEAR((got.point - p).norm(), got.distance, 1e-12);
    // Near-ties (closest point on a shared edge or corner) may go to either triangle.
    if (second - best > 1e-9) {
      EXPECT_EQ(got.triangle, best_triangle) << "query " << n;
    }
    const auto g = static_cast<std::size_t>(got.triangle);
    EXPECT_LT(oracleDistance(got.point, corner(mesh, g, 0), corner(mesh, g, 1), corner(mesh, g, 2)),
              1e-9);
  }
}

TEST_F(InsertionSurfaceOnBumpySphere, TrianglesWithinMatchesBruteForce) {
  const TriangleMesh& mesh = surface_.mesh();
  std::uniform_real_distribution<double> radius(0.0, 0.4 * radius_);
  std::size_t total = 0;
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d p = randomPoint(1.3 * radius_);
    const double r = radius(rng_);
    const std::vector<int> got = surface_.trianglesWithin(p, r);
    ASSERT_TRUE(std::is_sorted(got.begin(), got.end()));
    total += got.size();
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      const double d =
          oracleDistance(p, corner(mesh, t, 0), corner(mesh, t, 1), corner(mesh, t, 2));
      if (std::abs(d - r) < 1e-9)
        continue;  // on the sphere's rim: either answer is right
      const bool listed = std::binary_search(got.begin(), got.end(), static_cast<int>(t));
      EXPECT_EQ(listed, d < r) << "query " << n << " triangle " << t << " distance " << d;
    }
  }
  EXPECT_GT(total, 1000U);
}

// --- analytic cases ------------------------------------------------------------

TriangleMesh unitSquare(bool swapped) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  if (swapped)
    std::swap(mesh.triangles[0], mesh.triangles[1]);
  return mesh;
}

TEST(InsertionSurface, TiesGoToTheLowerTriangleIndex) {
  for (const bool swapped : {false, true}) {
    const InsertionSurface surface(unitSquare(swapped));
    // Straight through the shared diagonal.
    const auto hit = surface.firstHit({0.5, 0.5, 1.0}, {0.5, 0.5, -1.0});
    ASSERT_TRUE(hit.has_value());
    EXPECT_EQ(hit->triangle, 0);
    EXPECT_DOUBLE_EQ(hit->t, 0.5);
    EXPECT_EQ(hit->point, Eigen::Vector3d(0.5, 0.5, 0.0));
    const auto closest = surface.closestPoint({0.25, 0.25, 2.0});
    EXPECT_EQ(closest.triangle, 0);
    EXPECT_DOUBLE_EQ(closest.distance, 2.0);
    EXPECT_EQ(surface.trianglesWithin({0.5, 0.5, 0.5}, 0.5), (std::vector<int>{0, 1}));
  }
}

TEST(InsertionSurface, AnalyticQueriesOnASquare) {
  const InsertionSurface surface(unitSquare(false));
  EXPECT_EQ(surface.normal(0), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(surface.adjacency().openEdgeCount(), 4U);
  EXPECT_FALSE(surface.firstHit({2, 2, 1}, {2, 2, -1}).has_value());           // beside
  EXPECT_FALSE(surface.firstHit({0.5, 0.2, 1}, {0.5, 0.2, 0.1}).has_value());  // stops short
  EXPECT_FALSE(surface.firstHit({0, 0.5, 0}, {1, 0.5, 0}).has_value());        // in the plane
  const auto end_on = surface.firstHit({0.7, 0.2, 1}, {0.7, 0.2, 0});          // ends on it
  ASSERT_TRUE(end_on.has_value());
  EXPECT_EQ(end_on->t, 1.0);
  EXPECT_EQ(end_on->triangle, 0);
  const auto corner_region = surface.closestPoint({2, 3, 0});
  EXPECT_EQ(corner_region.point, Eigen::Vector3d(1, 1, 0));
  EXPECT_DOUBLE_EQ(corner_region.distance, std::sqrt(5.0));
  const auto edge_region = surface.closestPoint({0.5, -2, 1});
  EXPECT_EQ(edge_region.point, Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(edge_region.triangle, 0);
  EXPECT_TRUE(surface.trianglesWithin({3, 3, 3}, 1.0).empty());
  EXPECT_EQ(surface.trianglesWithin({0.9, 0.1, 0.0}, 0.0), (std::vector<int>{0}));
  EXPECT_EQ(surface.boundsMin(), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(surface.boundsMax(), Eigen::Vector3d(1, 1, 0));
}

// Across a cylindrical airway of radius a the lumen is 2a wide (less the faceting
// of 60 sides); an open plane has no opposite wall.
TEST(InsertionSurface, LumenWidthIsTheAirwayDiameter) {
  const double a = 3.0;
  const double half = M_PI * a;
  const InsertionSurface airway(testing::airwayCylinder(a, half, 2.0 * half / 60.0));
  const double faceting = 2.0 * a * (1.0 - std::cos(M_PI / 60.0));
  for (double x : {-5.0, 0.3, 4.1}) {
    for (double phi : {0.1, 1.3, 2.9, -2.2}) {
      const Eigen::Vector3d on_wall(x, a * std::sin(phi), a * std::cos(phi));
      EXPECT_NEAR(airway.lumenWidth(on_wall), 2.0 * a, faceting + 1e-6) << x << " " << phi;
      // A point just outside the wall measures the same airway.
      EXPECT_NEAR(airway.lumenWidth(1.02 * on_wall), 2.0 * a, faceting + 0.07);
    }
  }
  EXPECT_TRUE(std::isinf(airway.lumenWidth(Eigen::Vector3d(0.0, 0.0, a), 5.0)));
  const InsertionSurface wall(testing::flatWall(10.0, 1.0));
  EXPECT_TRUE(std::isinf(wall.lumenWidth(Eigen::Vector3d(0.2, 0.3, 0.0))));
}

TEST(InsertionSurface, MoveKeepsTheQueries) {
  InsertionSurface moved(unitSquare(false));
  InsertionSurface target(std::move(moved));
  EXPECT_EQ(target.triangleCount(), 2U);
  EXPECT_TRUE(target.firstHit({0.5, 0.2, 1}, {0.5, 0.2, -1}).has_value());
}

TEST(InsertionSurface, DegenerateTrianglesAreToleratedButNeverHit) {
  TriangleMesh mesh = unitSquare(false);
  mesh.vertices.push_back({0.5, 0.5, 0.0});
  mesh.triangles.push_back({0, 2, 4});  // collinear: zero area
  mesh.triangles.push_back({4, 4, 4});  // a point
  const InsertionSurface surface(mesh);
  EXPECT_EQ(surface.normal(2), Eigen::Vector3d::Zero());
  const auto hit = surface.firstHit({0.25, 0.25, 1}, {0.25, 0.25, -1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->triangle, 0);
  EXPECT_DOUBLE_EQ(surface.closestPoint({0.5, 0.5, 3}).distance, 3.0);
  EXPECT_EQ(surface.trianglesWithin({0.5, 0.5, 1}, 1.01), (std::vector<int>{0, 1, 2, 3}));
}

TEST(InsertionSurface, RejectsEmptyInvalidAndDegenerateMeshes) {
  EXPECT_THROW(InsertionSurface{TriangleMesh{}}, std::invalid_argument);
  TriangleMesh vertices_only;
  vertices_only.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(InsertionSurface{vertices_only}, std::invalid_argument);
  TriangleMesh bad_index = unitSquare(false);
  bad_index.triangles.push_back({0, 1, 4});
  EXPECT_THROW(InsertionSurface{bad_index}, std::invalid_argument);
  TriangleMesh negative_index = unitSquare(false);
  negative_index.triangles[1][2] = -1;
  EXPECT_THROW(InsertionSurface{negative_index}, std::invalid_argument);
  TriangleMesh not_finite = unitSquare(false);
  not_finite.vertices[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(InsertionSurface{not_finite}, std::invalid_argument);
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  flat.triangles = {{0, 1, 2}, {2, 2, 0}};
  EXPECT_THROW(InsertionSurface{flat}, std::invalid_argument);
}

TEST(InsertionSurface, RejectsBadQueries) {
  const InsertionSurface surface(unitSquare(false));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(surface.firstHit({nan, 0, 0}, {0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(surface.closestPoint({0, nan, 0}), std::invalid_argument);
  EXPECT_THROW(surface.trianglesWithin({0, 0, 0}, -1.0), std::invalid_argument);
  EXPECT_THROW(surface.trianglesWithin({0, 0, 0}, nan), std::invalid_argument);
}

TEST(TrianglePrimitives, ClosestPointRegions) {
  const Eigen::Vector3d a(0, 0, 0);
  const Eigen::Vector3d b(2, 0, 0);
  const Eigen::Vector3d c(0, 2, 0);
  EXPECT_EQ(closestPointOnTriangle({0.5, 0.5, 4}, a, b, c), Eigen::Vector3d(0.5, 0.5, 0));
  EXPECT_EQ(closestPointOnTriangle({-1, -1, 0}, a, b, c), a);
  EXPECT_EQ(closestPointOnTriangle({3, -1, 0}, a, b, c), b);
  EXPECT_EQ(closestPointOnTriangle({-1, 3, 1}, a, b, c), c);
  EXPECT_TRUE(closestPointOnTriangle({2, 2, 0}, a, b, c).isApprox(Eigen::Vector3d(1, 1, 0)));
  // A zero-area triangle falls back to its edges.
  EXPECT_EQ(closestPointOnTriangle({1, 1, 0}, a, b, Eigen::Vector3d(1, 0, 0)),
            Eigen::Vector3d(1, 0, 0));
  EXPECT_FALSE(segmentTriangleHit({0.5, 0.5, 1}, {0, 0, -1}, a, a, a).has_value());
}

}  // namespace
}  // namespace bullseye
