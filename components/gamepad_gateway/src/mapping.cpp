#include "mimic/gamepad_gateway/mapping.hpp"

#include <SDL2/SDL_gamecontroller.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "mimic/msg/all.hpp"

namespace mimic::gamepad_gateway {
namespace {

// SDL_GameControllerButton -> BUTTON_* (devices.idl). Listed explicitly: the two enumerations
// agree today, but neither promises to.
constexpr std::array<std::pair<int, uint32_t>, 20> kButtons{{
    {SDL_CONTROLLER_BUTTON_A, msg::BUTTON_A},
    {SDL_CONTROLLER_BUTTON_B, msg::BUTTON_B},
    {SDL_CONTROLLER_BUTTON_X, msg::BUTTON_X},
    {SDL_CONTROLLER_BUTTON_Y, msg::BUTTON_Y},
    {SDL_CONTROLLER_BUTTON_BACK, msg::BUTTON_BACK},
    {SDL_CONTROLLER_BUTTON_GUIDE, msg::BUTTON_GUIDE},
    {SDL_CONTROLLER_BUTTON_START, msg::BUTTON_START},
    {SDL_CONTROLLER_BUTTON_LEFTSTICK, msg::BUTTON_LEFT_STICK},
    {SDL_CONTROLLER_BUTTON_RIGHTSTICK, msg::BUTTON_RIGHT_STICK},
    {SDL_CONTROLLER_BUTTON_LEFTSHOULDER, msg::BUTTON_LEFT_SHOULDER},
    {SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, msg::BUTTON_RIGHT_SHOULDER},
    {SDL_CONTROLLER_BUTTON_DPAD_UP, msg::BUTTON_DPAD_UP},
    {SDL_CONTROLLER_BUTTON_DPAD_DOWN, msg::BUTTON_DPAD_DOWN},
    {SDL_CONTROLLER_BUTTON_DPAD_LEFT, msg::BUTTON_DPAD_LEFT},
    {SDL_CONTROLLER_BUTTON_DPAD_RIGHT, msg::BUTTON_DPAD_RIGHT},
    {SDL_CONTROLLER_BUTTON_MISC1, msg::BUTTON_MISC1},
    {SDL_CONTROLLER_BUTTON_PADDLE1, msg::BUTTON_PADDLE1},
    {SDL_CONTROLLER_BUTTON_PADDLE2, msg::BUTTON_PADDLE2},
    {SDL_CONTROLLER_BUTTON_PADDLE3, msg::BUTTON_PADDLE3},
    {SDL_CONTROLLER_BUTTON_PADDLE4, msg::BUTTON_PADDLE4},
}};

}  // namespace

const char* to_string(PadKind k) {
  switch (k) {
    case PadKind::generic: return "generic";
    case PadKind::pro: return "pro";
    case PadKind::joycon_left: return "joycon_left";
    case PadKind::joycon_right: return "joycon_right";
    case PadKind::joycon_pair: return "joycon_pair";
  }
  return "generic";
}

std::optional<PadKind> parse_kind(const std::string& s) {
  for (auto k : {PadKind::generic, PadKind::pro, PadKind::joycon_left, PadKind::joycon_right,
                 PadKind::joycon_pair}) {
    if (s == to_string(k)) return k;
  }
  return std::nullopt;
}

PadKind kind_from_sdl_type(int t) {
  switch (t) {
    case SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_PRO: return PadKind::pro;
    case SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_JOYCON_LEFT: return PadKind::joycon_left;
    case SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_JOYCON_RIGHT: return PadKind::joycon_right;
    case SDL_CONTROLLER_TYPE_NINTENDO_SWITCH_JOYCON_PAIR: return PadKind::joycon_pair;
    default: return PadKind::generic;
  }
}

std::optional<uint32_t> button_bit(int sdl_button) {
  for (const auto& [sdl, bit] : kButtons) {
    if (sdl == sdl_button) return bit;
  }
  return std::nullopt;
}

std::optional<int> sdl_button_for_bit(uint32_t bit) {
  for (const auto& [sdl, b] : kButtons) {
    if (b == bit) return sdl;
  }
  return std::nullopt;
}

float stick_axis(int16_t raw, bool invert) {
  const float v = std::clamp(static_cast<float>(raw) / 32767.0f, -1.0f, 1.0f);
  return invert ? -v : v;
}

float trigger_axis(int16_t raw) {
  return std::clamp(static_cast<float>(raw) / 32767.0f, 0.0f, 1.0f);
}

Stick radial_deadzone(Stick s, double deadzone) {
  const double m = std::hypot(static_cast<double>(s.x), static_cast<double>(s.y));
  if (m <= deadzone || m == 0) return {0, 0};
  const double scale = std::min(1.0, (m - deadzone) / (1.0 - deadzone)) / m;
  return {std::clamp(static_cast<float>(s.x * scale), -1.0f, 1.0f),
          std::clamp(static_cast<float>(s.y * scale), -1.0f, 1.0f)};
}

Vec3 sdl_sensor_to_pad_frame(const float v[3]) { return {-v[2], -v[0], v[1]}; }

bool input_changed(const PadState& a, const PadState& b, double threshold) {
  if (a.connected != b.connected || a.buttons != b.buttons) return true;
  const float t = static_cast<float>(threshold);
  auto moved = [t](float x, float y) { return std::fabs(x - y) > t; };
  return moved(a.left.x, b.left.x) || moved(a.left.y, b.left.y) || moved(a.right.x, b.right.x) ||
         moved(a.right.y, b.right.y) || moved(a.left_trigger, b.left_trigger) ||
         moved(a.right_trigger, b.right_trigger);
}

void to_msg(const PadState& s, msg::GamepadState& m) {
  m.header().source_stamp_ns(s.stamp_ns);
  m.header().frame_id(kPadFrameId);
  m.pad_id(s.pad_id);
  m.name(s.name);
  m.kind(to_string(s.kind));
  m.connected(s.connected);
  m.buttons(s.buttons);
  m.left_x(s.left.x);
  m.left_y(s.left.y);
  m.right_x(s.right.x);
  m.right_y(s.right.y);
  m.left_trigger(s.left_trigger);
  m.right_trigger(s.right_trigger);
  m.has_imu(s.has_imu);
  m.accel_mps2().x(s.accel_mps2.x);
  m.accel_mps2().y(s.accel_mps2.y);
  m.accel_mps2().z(s.accel_mps2.z);
  m.gyro_radps().x(s.gyro_radps.x);
  m.gyro_radps().y(s.gyro_radps.y);
  m.gyro_radps().z(s.gyro_radps.z);
}

}  // namespace mimic::gamepad_gateway
