#include "geometry/tube_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "geometry/angles.hpp"
#include "geometry/frames.hpp"

namespace bullseye {
namespace {

double signedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    volume += mesh.corner(t, 0).dot(mesh.corner(t, 1).cross(mesh.corner(t, 2))) / 6.0;
  return volume;
}

TEST(TubeMesh, AStraightCappedTubeIsTheClosedOutwardPrism) {
  const int sides = 12;
  const double r = 0.5;
  const double length = 3.0;
  const TriangleMesh tube =
      tubeMesh(tubeRingsThrough({{0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {0, 0, length}}, {r}), sides,
               TubeEnds::Capped);
  EXPECT_EQ(tube.vertices.size(), 4u * sides + 2u);
  EXPECT_EQ(tube.triangles.size(), 3u * 2u * sides + 2u * sides);
  const MeshAdjacency adjacency(tube);
  EXPECT_EQ(adjacency.openEdgeCount(), 0u);
  EXPECT_EQ(adjacency.nonManifoldEdgeCount(), 0u);
  // Outward winding gives the positive volume of the inscribed regular prism.
  const double prism = 0.5 * sides * r * r * std::sin(2.0 * kPi / sides) * length;
  EXPECT_NEAR(signedVolume(tube), prism, 1e-12);
}

TEST(TubeMesh, RingsLieOnTheirCirclesAndDoNotTwist) {
  // A quarter circle of radius 10 in the x-z plane: rings follow the tangent.
  std::vector<TubeRing> rings;
  for (int i = 0; i <= 20; ++i) {
    const double a = 0.5 * kPi * i / 20.0;
    rings.push_back({{10.0 * (1.0 - std::cos(a)), 0.0, 10.0 * std::sin(a)},
                     {std::sin(a), 0.0, std::cos(a)},
                     0.2 + 0.05 * i});
  }
  const int sides = 16;
  const TriangleMesh tube = tubeMesh(rings, sides, TubeEnds::Open);
  ASSERT_EQ(tube.vertices.size(), rings.size() * sides);
  EXPECT_EQ(MeshAdjacency(tube).openEdgeCount(), 2u * sides);
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const Eigen::Vector3d t = rings[i].tangent.normalized();
    for (int k = 0; k < sides; ++k) {
      const Eigen::Vector3d d =
          tube.vertices[i * sides + static_cast<std::size_t>(k)] - rings[i].centre;
      EXPECT_NEAR(d.norm(), rings[i].radius_mm, 1e-12);
      EXPECT_NEAR(d.dot(t), 0.0, 1e-12);
    }
    // Parallel transport in a plane keeps vertex 0 at the same angle to the plane's
    // normal (y) from ring to ring: no twist.
    const Eigen::Vector3d d0 = (tube.vertices[i * sides] - rings[i].centre).normalized();
    const Eigen::Vector3d first = (tube.vertices[0] - rings[0].centre).normalized();
    EXPECT_NEAR(d0.y(), first.y(), 1e-9) << "ring " << i;
  }
}

TEST(TubeMesh, NegativeRadiiCollapseToTheCentreAndBadInputsThrow) {
  const TriangleMesh tube =
      tubeMesh({{{0, 0, 0}, {0, 0, 1}, -1.0}, {{0, 0, 1}, {0, 0, 1}, 1.0}}, 3, TubeEnds::Open);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(tube.vertices[static_cast<std::size_t>(k)], Eigen::Vector3d::Zero());
  EXPECT_THROW(tubeMesh({{}}, 8, TubeEnds::Open), std::invalid_argument);
  EXPECT_THROW(tubeMesh({{}, {}}, 2, TubeEnds::Open), std::invalid_argument);
  EXPECT_THROW(tubeMesh({{{0, 0, 0}, Eigen::Vector3d::Zero(), 1.0}, {}}, 8, TubeEnds::Open),
               std::invalid_argument);
  EXPECT_THROW(tubeRingsThrough({{0, 0, 0}}, {1.0}), std::invalid_argument);
  EXPECT_THROW(tubeRingsThrough({{0, 0, 0}, {0, 0, 1}, {0, 0, 2}}, {1.0, 2.0}),
               std::invalid_argument);
  EXPECT_THROW(tubeRingsThrough({{1, 1, 1}, {1, 1, 1}}, {1.0}), std::invalid_argument);
  // A repeated centre inside the line keeps its neighbour's direction.
  const auto rings =
      tubeRingsThrough({{0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 2}}, {1.0});
  for (const TubeRing& r : rings)
    EXPECT_NEAR(r.tangent.normalized().z(), 1.0, 1e-12);
}

TEST(AnyPerpendicular, IsAUnitVectorAtRightAnglesForEveryDirection) {
  for (const Eigen::Vector3d& v :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 3),
        Eigen::Vector3d(-5, 0.1, 0), Eigen::Vector3d(0.9, 0.1, 0.2), Eigen::Vector3d(1e-8, 0, 0)}) {
    const Eigen::Vector3d p = anyPerpendicular(v);
    EXPECT_NEAR(p.norm(), 1.0, 1e-12) << v.transpose();
    EXPECT_NEAR(p.dot(v.normalized()), 0.0, 1e-12) << v.transpose();
  }
}

}  // namespace
}  // namespace bullseye
