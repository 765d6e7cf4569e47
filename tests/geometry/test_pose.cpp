#include "geometry/pose.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "geometry/angles.hpp"

namespace bullseye {
namespace {

TEST(Pose, HeadingIsZAndBendIsMinusY) {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitY();
  r.col(1) = Eigen::Vector3d::UnitZ();
  r.col(2) = Eigen::Vector3d::UnitX();
  const Pose q(r, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(q.heading().isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(q.bendDirection().isApprox(-Eigen::Vector3d::UnitZ()));
}

TEST(Pose, MatrixRoundTrip) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Pose q(r, Eigen::Vector3d(-4, 5, 6));
  const Pose back = Pose::fromMatrix(q.matrix());
  EXPECT_TRUE(back.rotation.isApprox(r));
  EXPECT_TRUE(back.position.isApprox(q.position));
}

TEST(Pose, FromMatrixRejectsNonRotations) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0;
  EXPECT_THROW(Pose::fromMatrix(m), std::invalid_argument);
  m = Eigen::Matrix4d::Identity();
  m(0, 0) = -1.0;  // a reflection: determinant -1
  EXPECT_THROW(Pose::fromMatrix(m), std::invalid_argument);
  m = Eigen::Matrix4d::Identity();
  m(3, 0) = 1.0;
  EXPECT_THROW(Pose::fromMatrix(m), std::invalid_argument);
}

TEST(Pose, RotationAboutHeadingKeepsHeadingAndTurnsBend) {
  const Pose q;
  const Pose turned = q.rotatedAboutHeading(kPi / 2.0);
  EXPECT_TRUE(turned.heading().isApprox(q.heading()));
  // A quarter turn about +z takes the bend direction -y to +x.
  EXPECT_TRUE(turned.bendDirection().isApprox(Eigen::Vector3d::UnitX()));
}

TEST(Pose, HeadingReversedFlipsHeadingKeepsBend) {
  const Pose q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix(),
               Eigen::Vector3d(1, 1, 1));
  const Pose back = q.headingReversed();
  EXPECT_TRUE(back.heading().isApprox(-q.heading()));
  EXPECT_TRUE(back.bendDirection().isApprox(q.bendDirection()));
  EXPECT_TRUE(isRotation(back.rotation));
  EXPECT_TRUE(back.headingReversed().rotation.isApprox(q.rotation));
}

TEST(Pose, RotationAngleBetween) {
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d b = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(rotationAngleBetween(a, b), 0.4, 1e-12);
}

}  // namespace
}  // namespace bullseye
