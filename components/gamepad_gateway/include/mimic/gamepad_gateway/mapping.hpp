#pragma once
// From SDL's game-controller values to mimic's GamepadState (devices.idl). Pure functions; the
// SDL enums are passed as ints so this header needs no SDL.
//
//   buttons   SDL_GameControllerButton -> bit BUTTON_* of GamepadState.buttons (explicit table)
//   sticks    SDL -32768..32767, y down-positive -> -1..1, up and right positive, radial dead zone
//   triggers  SDL 0..32767 -> 0..1
//   IMU       SDL (x right, y up, z toward the player) -> pad frame (x forward, y left, z up):
//             (x, y, z) -> (-z, -x, y); accelerometer m/s^2, gyroscope rad/s (SDL's units)
//   kind      SDL_GameControllerType -> "joycon_left" | "joycon_right" | "joycon_pair" | "pro" |
//   "generic"
#include <cstdint>
#include <optional>
#include <string>

namespace mimic::msg {
class GamepadState;
}

namespace mimic::gamepad_gateway {

enum class PadKind { generic, pro, joycon_left, joycon_right, joycon_pair };

const char* to_string(PadKind k);
std::optional<PadKind> parse_kind(const std::string& s);
PadKind kind_from_sdl_type(int sdl_controller_type);

// BUTTON_* bit for an SDL_GameControllerButton; nullopt for buttons mimic has no bit for
// (SDL_CONTROLLER_BUTTON_TOUCHPAD) and for invalid values.
std::optional<uint32_t> button_bit(int sdl_button);
// The inverse: SDL_GameControllerButton for a BUTTON_* bit.
std::optional<int> sdl_button_for_bit(uint32_t bit);

float stick_axis(int16_t raw, bool invert);
float trigger_axis(int16_t raw);

struct Stick {
  float x = 0;
  float y = 0;
};
// Radial dead zone: |s| < deadzone -> 0; beyond, the magnitude is rescaled so the output is
// continuous and still reaches 1 (each component clamped to -1..1).
Stick radial_deadzone(Stick s, double deadzone);

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};
Vec3 sdl_sensor_to_pad_frame(const float v[3]);

// One pad's state, as published.
struct PadState {
  uint32_t pad_id = 0;  // SDL joystick instance id: stable while connected, new on re-plug
  std::string name;
  PadKind kind = PadKind::generic;
  bool connected = true;
  uint32_t buttons = 0;
  Stick left;
  Stick right;
  float left_trigger = 0;
  float right_trigger = 0;
  bool has_imu = false;
  Vec3 accel_mps2;
  Vec3 gyro_radps;
  int64_t stamp_ns = 0;  // CLOCK_REALTIME when read
};

// True when buttons or connection differ, or a stick/trigger moved by more than threshold.
// The IMU does not count: it changes continuously and rides along with the periodic messages.
bool input_changed(const PadState& a, const PadState& b, double threshold);

inline constexpr const char* kPadFrameId = "gamepad";  // IMU axes: x forward, y left, z up
void to_msg(const PadState& s, msg::GamepadState& out);

}  // namespace mimic::gamepad_gateway
