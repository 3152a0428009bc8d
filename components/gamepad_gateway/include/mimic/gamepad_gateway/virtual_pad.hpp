#pragma once
// DEVICE SIMULATOR - not a gamepad driver. An SDL virtual joystick (SDL_JoystickAttachVirtualEx)
// with a game-controller layout and the USB vendor/product ids of the chosen kind, so SDL
// reports it exactly as it would the real pad (game-controller type, mapping, hot-plug events)
// and the gateway reads it through the same code as real hardware. Like OpenHMD's null devices,
// it exists for tests and demonstrations: it lives only inside the process that created it, and
// the gateway attaches one only when `virtual_test_device` is set (default: none).
//
// Requires SDL's game-controller subsystem to be up (an open SdlGamepads).
#include <cstdint>
#include <string>

#include "mimic/core/expected.hpp"
#include "mimic/gamepad_gateway/mapping.hpp"

namespace mimic::gamepad_gateway {

// Axis indices of the simulated device (SDL_GameControllerAxis order).
enum class PadAxis { left_x = 0, left_y, right_x, right_y, left_trigger, right_trigger };

class VirtualPad {
 public:
  // USB ids used: pro 057e:2009, joycon_left 057e:2006, joycon_right 057e:2007,
  // joycon_pair 057e:2008 (Nintendo), generic 0000:0000.
  static Expected<VirtualPad> attach(PadKind kind, const std::string& name);
  VirtualPad(VirtualPad&& o) noexcept;
  VirtualPad& operator=(VirtualPad&& o) noexcept;
  VirtualPad(const VirtualPad&) = delete;
  VirtualPad& operator=(const VirtualPad&) = delete;
  ~VirtualPad();  // detaches (a hot-unplug)

  // bit: BUTTON_* of devices.idl.
  bool set_button(uint32_t bit, bool down);
  // raw: the SDL game-controller value it should read back as (sticks -32768..32767, y
  // down-positive; triggers 0..32767).
  bool set_axis(PadAxis axis, int16_t raw);
  void detach();
  bool attached() const { return joystick_ != nullptr; }
  // SDL joystick instance id = GamepadState.pad_id.
  uint32_t instance_id() const { return instance_id_; }

 private:
  VirtualPad() = default;
  void* joystick_ = nullptr;  // SDL_Joystick*
  uint32_t instance_id_ = 0;
};

}  // namespace mimic::gamepad_gateway
