// Hand-computed cases for the rotation maths of the analytic mappings.
#include <gtest/gtest.h>

#include <random>

#include "mimic/retargeter/joint_map.hpp"
#include "mimic/retargeter/rotations.hpp"

namespace mimic::retargeter {
namespace {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;
constexpr double kDeg = M_PI / 180.0;

Quaterniond zyx(double z, double y, double x) {
  return Quaterniond(AngleAxisd(z, Vector3d::UnitZ()) * AngleAxisd(y, Vector3d::UnitY()) *
                     AngleAxisd(x, Vector3d::UnitX()));
}

TEST(RotationsTest, RelativeRotationIgnoresWhereTheOperatorFaces) {
  const Quaterniond chest = zyx(0, 0, 0), head = zyx(30 * kDeg, 10 * kDeg, 0);
  const Quaterniond turned = zyx(90 * kDeg, 0, 0);  // the whole operator turned by 90 deg
  const Quaterniond a = relative_rotation(chest, head);
  const Quaterniond b = relative_rotation(turned * chest, turned * head);
  EXPECT_NEAR(a.angularDistance(b), 0.0, 1e-12);
  EXPECT_NEAR(a.angularDistance(head), 0.0, 1e-12);
}

TEST(RotationsTest, EulerRecoversHandComputedAngles) {
  const Euler e = euler_xyz(zyx(40 * kDeg, -20 * kDeg, 10 * kDeg));
  EXPECT_NEAR(e.z, 40 * kDeg, 1e-12);
  EXPECT_NEAR(e.y, -20 * kDeg, 1e-12);
  EXPECT_NEAR(e.x, 10 * kDeg, 1e-12);
  EXPECT_FALSE(e.gimbal_lock);
  // a pure 90 deg yaw: w = cos 45, z = sin 45
  const Euler yaw = euler_xyz(Quaterniond(std::sqrt(0.5), 0, 0, std::sqrt(0.5)));
  EXPECT_NEAR(yaw.z, M_PI / 2, 1e-12);
  EXPECT_NEAR(yaw.x, 0, 1e-12);
}

TEST(RotationsTest, EulerRoundTripsRandomRotationsAwayFromTheLock) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), p(-1.5, 1.5);
  for (int i = 0; i < 2000; ++i) {
    const Quaterniond q = zyx(u(rng), p(rng), u(rng));
    const Euler e = euler_xyz(q);
    EXPECT_NEAR(zyx(e.z, e.y, e.x).angularDistance(q), 0.0, 1e-9);
  }
}

TEST(RotationsTest, GimbalLockGivesFiniteAnglesThatStillReproduceTheRotation) {
  for (double pitch : {90 * kDeg, -90 * kDeg, 89.99999999 * kDeg}) {
    for (double z : {-150 * kDeg, 0.0, 35 * kDeg}) {
      for (double x : {0.0, 20 * kDeg, -60 * kDeg}) {
        const Quaterniond q = zyx(z, pitch, x);
        const Euler e = euler_xyz(q, 1e-6);
        ASSERT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z));
        EXPECT_TRUE(e.gimbal_lock) << pitch;
        EXPECT_EQ(e.x, 0.0);
        EXPECT_NEAR(zyx(e.z, e.y, e.x).angularDistance(q), 0.0, 1e-4) << "z " << z << " x " << x;
      }
    }
  }
}

TEST(RotationsTest, HeadingChangeIsTheYawBetweenTwoChestOrientations) {
  EXPECT_NEAR(heading_change(zyx(10 * kDeg, 0, 0), zyx(35 * kDeg, 0, 0)), 25 * kDeg, 1e-12);
  EXPECT_NEAR(heading_change(zyx(170 * kDeg, 0, 0), zyx(-170 * kDeg, 0, 0)), 20 * kDeg, 1e-12)
      << "wraps";
}

TEST(JointMapTest, ScalesOffsetsClipsAndHoldsSmallChanges) {
  JointMap sut({1.5, 0.1, 0.02, -0.5, 0.4});  // seed 001: head pitch x1.5, clipped
  EXPECT_NEAR(*sut.apply(0.2), 0.4, 1e-12);   // 1.5*0.2+0.1 = 0.4 (at the upper limit)
  EXPECT_NEAR(*sut.apply(1.0), 0.4, 1e-12);   // clipped
  EXPECT_NEAR(*sut.apply(-0.1), -0.05, 1e-12);
  EXPECT_NEAR(*sut.apply(-0.09), -0.05, 1e-12) << "0.015 change is inside the 0.02 deadband";
  EXPECT_NEAR(*sut.apply(-0.08), -0.02, 1e-12) << "0.03 change passes";
  EXPECT_NEAR(*sut.apply(std::nan("")), -0.02, 1e-12) << "NaN keeps the last output";
  JointMap fresh;
  EXPECT_FALSE(fresh.apply(INFINITY).has_value());
}

TEST(JointMapTest, NaoElbowRollRangeExcludesZero) {
  JointMap sut({1.0, 0.0, 0.0, -1.54462, -0.0349066});  // LElbowRoll limits from the URDF
  EXPECT_NEAR(*sut.apply(0.0), -0.0349066, 1e-12)
      << "a straight human elbow maps to the nearest reachable angle";
  EXPECT_NEAR(*sut.apply(0.3), -0.0349066, 1e-12);
  EXPECT_NEAR(*sut.apply(-1.0), -1.0, 1e-12);
}

}  // namespace
}  // namespace mimic::retargeter
