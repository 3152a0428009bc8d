// gamepad_gateway logic: SDL values -> GamepadState (buttons, sticks, triggers, IMU frame, kind)
// and the publish schedule. No SDL devices, no DDS, no sleeps.
#include <SDL2/SDL_gamecontroller.h>
#include <SDL2/SDL_sensor.h>
#include <gtest/gtest.h>

#include <cmath>

#include "mimic/gamepad_gateway/estop_button.hpp"
#include "mimic/gamepad_gateway/gateway.hpp"
#include "mimic/gamepad_gateway/mapping.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/msg/buttons.hpp"

namespace mimic::gamepad_gateway {
namespace {

TEST(MappingTest, EverySdlButtonMapsToTheIdlBitOfTheSameName) {
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_A), msg::BUTTON_A);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_B), msg::BUTTON_B);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_X), msg::BUTTON_X);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_Y), msg::BUTTON_Y);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_BACK), msg::BUTTON_BACK);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_GUIDE), msg::BUTTON_GUIDE);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_START), msg::BUTTON_START);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_LEFTSTICK), msg::BUTTON_LEFT_STICK);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_RIGHTSTICK), msg::BUTTON_RIGHT_STICK);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_LEFTSHOULDER), msg::BUTTON_LEFT_SHOULDER);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER), msg::BUTTON_RIGHT_SHOULDER);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_DPAD_UP), msg::BUTTON_DPAD_UP);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_DPAD_DOWN), msg::BUTTON_DPAD_DOWN);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_DPAD_LEFT), msg::BUTTON_DPAD_LEFT);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_DPAD_RIGHT), msg::BUTTON_DPAD_RIGHT);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_MISC1), msg::BUTTON_MISC1);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_PADDLE1), msg::BUTTON_PADDLE1);
  EXPECT_EQ(button_bit(SDL_CONTROLLER_BUTTON_PADDLE4), msg::BUTTON_PADDLE4);
  EXPECT_FALSE(button_bit(SDL_CONTROLLER_BUTTON_TOUCHPAD).has_value()) << "no IDL bit for it";
  EXPECT_FALSE(button_bit(SDL_CONTROLLER_BUTTON_INVALID).has_value());
  for (uint32_t bit = 0; bit <= msg::BUTTON_PADDLE4; ++bit) {
    const auto sdl = sdl_button_for_bit(bit);
    ASSERT_TRUE(sdl.has_value()) << bit;
    EXPECT_EQ(button_bit(*sdl), bit);
  }
}

TEST(MappingTest, SticksAreNormalisedWithUpAndRightPositive) {
  EXPECT_FLOAT_EQ(stick_axis(0, false), 0.0f);
  EXPECT_FLOAT_EQ(stick_axis(32767, false), 1.0f);
  EXPECT_FLOAT_EQ(stick_axis(-32768, false), -1.0f) << "clamped: -32768/32767 is beyond -1";
  // SDL's y is down-positive: up (-32768) is +1 in mimic
  EXPECT_FLOAT_EQ(stick_axis(-32768, true), 1.0f);
  EXPECT_FLOAT_EQ(stick_axis(32767, true), -1.0f);
  EXPECT_NEAR(stick_axis(16384, false), 0.5, 1e-4);
}

TEST(MappingTest, TriggersAreZeroToOne) {
  EXPECT_FLOAT_EQ(trigger_axis(0), 0.0f);
  EXPECT_FLOAT_EQ(trigger_axis(32767), 1.0f);
  EXPECT_FLOAT_EQ(trigger_axis(-100), 0.0f);
  EXPECT_NEAR(trigger_axis(16384), 0.5, 1e-4);
}

TEST(MappingTest, RadialDeadZoneIsContinuousAndStillReachesFullScale) {
  EXPECT_FLOAT_EQ(radial_deadzone({0.1f, 0.0f}, 0.125).x, 0.0f);
  EXPECT_FLOAT_EQ(radial_deadzone({0.08f, 0.08f}, 0.125).y, 0.0f)
      << "radial: |(0.08, 0.08)| < 0.125";
  EXPECT_NEAR(radial_deadzone({0.5f, 0.0f}, 0.125).x, (0.5 - 0.125) / 0.875, 1e-6);
  EXPECT_NEAR(radial_deadzone({0.13f, 0.0f}, 0.125).x, 0.005 / 0.875, 1e-5)
      << "no jump at the edge";
  EXPECT_FLOAT_EQ(radial_deadzone({0.0f, 1.0f}, 0.125).y, 1.0f);
  EXPECT_FLOAT_EQ(radial_deadzone({0.0f, -1.0f}, 0.125).y, -1.0f);
  const Stick d = radial_deadzone({1.0f, 1.0f}, 0.125);  // a square gate's corner
  EXPECT_NEAR(std::hypot(d.x, d.y), 1.0, 1e-6);
  EXPECT_NEAR(d.x, d.y, 1e-6) << "direction kept";
  EXPECT_FLOAT_EQ(radial_deadzone({0.3f, -0.2f}, 0.0).x, 0.3f) << "0 = no dead zone";
}

TEST(MappingTest, ImuIsReexpressedInThePadFrameForwardLeftUp) {
  // SDL: x right, y up, z toward the player. A pad lying flat at rest: +g on SDL y (up).
  const float at_rest[3] = {0, SDL_STANDARD_GRAVITY, 0};
  const Vec3 a = sdl_sensor_to_pad_frame(at_rest);
  EXPECT_DOUBLE_EQ(a.z, SDL_STANDARD_GRAVITY);
  EXPECT_DOUBLE_EQ(a.x, 0);
  EXPECT_DOUBLE_EQ(a.y, 0);
  // toward the player (+z SDL) is backward: -x in the pad frame; right (+x SDL) is -y
  const float back_right[3] = {2, 0, 3};
  const Vec3 b = sdl_sensor_to_pad_frame(back_right);
  EXPECT_DOUBLE_EQ(b.x, -3);
  EXPECT_DOUBLE_EQ(b.y, -2);
  EXPECT_DOUBLE_EQ(b.z, 0);
  // yaw rate about SDL +y (up, counter-clockwise seen from above) stays about +z (up)
  const float yaw[3] = {0, 1.5f, 0};
  EXPECT_DOUBLE_EQ(sdl_sensor_to_pad_frame(yaw).z, 1.5f);
}

TEST(MappingTest, ControllerTypesMapToTheIdlKinds) {
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_JOYCON_LEFT),
            PadKind::joycon_left);
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_JOYCON_RIGHT),
            PadKind::joycon_right);
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_JOYCON_PAIR),
            PadKind::joycon_pair);
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_PRO), PadKind::pro);
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_XBOXONE), PadKind::generic);
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_VIRTUAL), PadKind::generic);
  EXPECT_EQ(kind_from_sdl_type(SDL_CONTROLLER_TYPE_UNKNOWN), PadKind::generic);
  EXPECT_STREQ(to_string(PadKind::joycon_left), "joycon_left");
  EXPECT_STREQ(to_string(PadKind::joycon_right), "joycon_right");
  EXPECT_STREQ(to_string(PadKind::joycon_pair), "joycon_pair");
  EXPECT_STREQ(to_string(PadKind::pro), "pro");
  EXPECT_STREQ(to_string(PadKind::generic), "generic");
  EXPECT_EQ(parse_kind("joycon_pair"), PadKind::joycon_pair);
  EXPECT_FALSE(parse_kind("xbox").has_value());
}

TEST(MappingTest, ToMsgFillsEveryField) {
  PadState s;
  s.pad_id = 7;
  s.name = "Pro Controller";
  s.kind = PadKind::pro;
  s.buttons = 1u << msg::BUTTON_B;
  s.left = {0.25f, -0.5f};
  s.right = {-1.0f, 1.0f};
  s.left_trigger = 0.75f;
  s.right_trigger = 1.0f;
  s.has_imu = true;
  s.accel_mps2 = {0, 0, 9.8};
  s.gyro_radps = {0.1, 0.2, 0.3};
  s.stamp_ns = 123;
  msg::GamepadState m;
  to_msg(s, m);
  EXPECT_EQ(m.header().source_stamp_ns(), 123);
  EXPECT_EQ(m.header().frame_id(), "gamepad");
  EXPECT_EQ(m.pad_id(), 7u);
  EXPECT_EQ(m.name(), "Pro Controller");
  EXPECT_EQ(m.kind(), "pro");
  EXPECT_TRUE(m.connected());
  EXPECT_EQ(m.buttons(), 2u);
  EXPECT_FLOAT_EQ(m.left_x(), 0.25f);
  EXPECT_FLOAT_EQ(m.left_y(), -0.5f);
  EXPECT_FLOAT_EQ(m.right_x(), -1.0f);
  EXPECT_FLOAT_EQ(m.right_y(), 1.0f);
  EXPECT_FLOAT_EQ(m.left_trigger(), 0.75f);
  EXPECT_FLOAT_EQ(m.right_trigger(), 1.0f);
  EXPECT_TRUE(m.has_imu());
  EXPECT_DOUBLE_EQ(m.accel_mps2().z(), 9.8);
  EXPECT_DOUBLE_EQ(m.gyro_radps().y(), 0.2);
}

// ---- publish schedule ----

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 1'000 * kMs;

PadState pad(uint32_t id) {
  PadState s;
  s.pad_id = id;
  return s;
}

TEST(PublishScheduleTest, NewPadAtOnceThenEveryPeriod) {
  PublishSchedule sut({100 * kMs, 0.02});
  EXPECT_TRUE(sut.due(pad(1), kT0));
  EXPECT_FALSE(sut.due(pad(1), kT0 + 50 * kMs));
  EXPECT_FALSE(sut.due(pad(1), kT0 + 99 * kMs));
  EXPECT_TRUE(sut.due(pad(1), kT0 + 100 * kMs));
  EXPECT_FALSE(sut.due(pad(1), kT0 + 150 * kMs));
  EXPECT_TRUE(sut.due(pad(2), kT0 + 150 * kMs)) << "pads are scheduled independently";
}

TEST(PublishScheduleTest, ChangesGoOutImmediately) {
  PublishSchedule sut({100 * kMs, 0.02});
  PadState s = pad(1);
  ASSERT_TRUE(sut.due(s, kT0));
  s.buttons = 1u << msg::BUTTON_A;
  EXPECT_TRUE(sut.due(s, kT0 + 1 * kMs)) << "button down";
  EXPECT_FALSE(sut.due(s, kT0 + 2 * kMs)) << "held: no change";
  s.buttons = 0;
  EXPECT_TRUE(sut.due(s, kT0 + 3 * kMs)) << "button up";
  s.left.y = 0.015f;
  EXPECT_FALSE(sut.due(s, kT0 + 4 * kMs)) << "below the change threshold";
  s.left.y = 0.03f;
  EXPECT_TRUE(sut.due(s, kT0 + 5 * kMs));
  s.right_trigger = 0.5f;
  EXPECT_TRUE(sut.due(s, kT0 + 6 * kMs));
  s.gyro_radps.z = 3.0;
  EXPECT_FALSE(sut.due(s, kT0 + 7 * kMs)) << "the IMU alone is no change";
  EXPECT_TRUE(sut.due(s, kT0 + 106 * kMs)) << "periodic";
}

TEST(PublishScheduleTest, SlowDriftBeyondTheThresholdIsCaught) {
  // The comparison is with the last published state, not the previous poll.
  PublishSchedule sut({1000 * kMs, 0.02});
  PadState s = pad(1);
  ASSERT_TRUE(sut.due(s, kT0));
  int published = 0;
  for (int i = 1; i <= 30; ++i) {
    s.left.x = 0.001f * static_cast<float>(i);
    published += sut.due(s, kT0 + i * kMs) ? 1 : 0;
  }
  EXPECT_EQ(published, 1) << "0.03 drift in 0.001 steps: one message, when it exceeded 0.02";
}

TEST(PublishScheduleTest, AForgottenPadStartsOver) {
  PublishSchedule sut({100 * kMs, 0.02});
  ASSERT_TRUE(sut.due(pad(1), kT0));
  sut.forget(1);
  EXPECT_TRUE(sut.due(pad(1), kT0 + 1 * kMs));
}

// The e-stop button's edge logic: a press (released -> pressed) on any pad is an engage, a pad
// that first appears with the button down too; holding, releasing, other buttons and a pad going
// away are not; pads are tracked apart; no button configured = never.
TEST(EStopButtonTest, APressOnAnyPadIsOneEngage) {
  EStopButton sut(msg::BUTTON_GUIDE);
  auto state = [](uint32_t pad, uint32_t buttons, bool connected = true) {
    PadState s;
    s.pad_id = pad;
    s.buttons = buttons;
    s.connected = connected;
    return s;
  };
  const uint32_t guide = 1u << msg::BUTTON_GUIDE, a = 1u << msg::BUTTON_A;
  EXPECT_FALSE(sut.pressed(state(1, 0)));
  EXPECT_FALSE(sut.pressed(state(1, a)));
  EXPECT_TRUE(sut.pressed(state(1, a | guide)));
  EXPECT_FALSE(sut.pressed(state(1, guide))) << "held";
  EXPECT_TRUE(sut.pressed(state(2, guide))) << "another pad, first seen with the button down";
  EXPECT_FALSE(sut.pressed(state(1, 0))) << "released";
  EXPECT_TRUE(sut.pressed(state(1, guide)));
  EXPECT_FALSE(sut.pressed(state(2, 0, false))) << "pad 2 went away";
  EXPECT_TRUE(sut.pressed(state(2, guide))) << "plugged in again with the button down";
  EXPECT_EQ(sut.presses(), 4u);
  EStopButton none(std::nullopt);
  EXPECT_FALSE(none.enabled());
  EXPECT_FALSE(none.pressed(state(1, 0xFFFFFu)));
  EXPECT_EQ(msg::button_bit("guide"), msg::BUTTON_GUIDE);
  EXPECT_EQ(msg::button_bit("paddle4"), msg::BUTTON_PADDLE4);
  EXPECT_FALSE(msg::button_bit("Home").has_value());
}

}  // namespace
}  // namespace mimic::gamepad_gateway
