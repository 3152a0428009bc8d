// The OpenHMD path against the real library (libopenhmd 0.3): its simulated null headset, and its
// "External Device", whose IMU samples the test feeds so that OpenHMD's own fusion produces a
// known rotation. Checks that the conversion to the operator frame holds for what OpenHMD
// actually returns (quaternion order x,y,z,w; y up, -z forward).
#include <gtest/gtest.h>

#include <cmath>

#include "mimic/headset_gateway/openhmd_headset.hpp"

namespace mimic::headset_gateway {
namespace {

constexpr float kG = 9.80665f;

TEST(OpenHmdTest, NullHeadsetIsListedAndReadsTheIdentityPose) {
  auto sut = OpenHmdHeadset::open(-1, "HMD Null Device");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  EXPECT_EQ((*sut)->info().product, "HMD Null Device");
  EXPECT_TRUE((*sut)->info().is_null());
  EXPECT_TRUE((*sut)->info().is_hmd());
  const auto r = (*sut)->read();
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_EQ(r->raw_xyzw[3], 1.0f) << "OpenHMD's identity is (0,0,0,1) in x,y,z,w order";
  EXPECT_DOUBLE_EQ(r->orientation.w, 1.0);
  EXPECT_DOUBLE_EQ(r->orientation.x, 0.0);
  EXPECT_DOUBLE_EQ(r->orientation.y, 0.0);
  EXPECT_DOUBLE_EQ(r->orientation.z, 0.0);
  EXPECT_FALSE(r->position_valid) << "the null headset does not track position";
}

TEST(OpenHmdTest, AutomaticSelectionNeverPicksASimulatedDevice) {
  // Passes on a machine with a real headset too: whatever is opened is not simulated.
  auto sut = OpenHmdHeadset::open(-1, "");
  if (sut.has_value()) {
    EXPECT_FALSE((*sut)->info().is_null());
    EXPECT_FALSE((*sut)->info().is_external());
  } else {
    EXPECT_NE(sut.error().message.find("HMD Null Device"), std::string::npos)
        << sut.error().message;
  }
}

TEST(OpenHmdTest, ExternalDeviceYawAboutUpBecomesYawLeftInTheOperatorFrame) {
  auto sut = OpenHmdHeadset::open(-1, "External Device");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  // 1 rad/s about OpenHMD +y (up) for 1 s, gravity along +y: OpenHMD integrates a 1 rad yaw.
  for (int i = 0; i < 100; ++i)
    ASSERT_TRUE((*sut)->feed_external_imu(0.01f, {0, 1, 0}, {0, kG, 0}));
  const auto r = (*sut)->read();
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->raw_xyzw[1], std::sin(0.5), 1e-3) << "OpenHMD's y component";
  EXPECT_NEAR(r->orientation.w, std::cos(0.5), 1e-3);
  EXPECT_NEAR(r->orientation.x, 0, 1e-3);
  EXPECT_NEAR(r->orientation.y, 0, 1e-3);
  EXPECT_NEAR(r->orientation.z, std::sin(0.5), 1e-3) << "about operator +z (up): turned left";
}

TEST(OpenHmdTest, ExternalDevicePitchUpBecomesNegativeRotationAboutOperatorY) {
  auto sut = OpenHmdHeadset::open(-1, "External Device");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  // 0.5 rad/s about OpenHMD +x (right) for 1 s: the head pitches up 0.5 rad. The accelerometer
  // sees gravity rotate in the sensor frame as it would on a real headset.
  for (int i = 1; i <= 100; ++i) {
    const float a = 0.005f * static_cast<float>(i);
    ASSERT_TRUE(
        (*sut)->feed_external_imu(0.01f, {0.5f, 0, 0}, {0, kG * std::cos(a), -kG * std::sin(a)}));
  }
  const auto r = (*sut)->read();
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->orientation.w, std::cos(0.25), 2e-3);
  EXPECT_NEAR(r->orientation.x, 0, 2e-3);
  EXPECT_NEAR(r->orientation.y, -std::sin(0.25), 2e-3)
      << "pitch up = negative about operator +y (left)";
  EXPECT_NEAR(r->orientation.z, 0, 2e-3);
}

TEST(OpenHmdTest, TheNullHeadsetTakesNoExternalSamples) {
  auto sut = OpenHmdHeadset::open(-1, "HMD Null Device");
  ASSERT_TRUE(sut.has_value());
  EXPECT_FALSE((*sut)->feed_external_imu(0.01f, {0, 1, 0}, {0, kG, 0}));
}

}  // namespace
}  // namespace mimic::headset_gateway
