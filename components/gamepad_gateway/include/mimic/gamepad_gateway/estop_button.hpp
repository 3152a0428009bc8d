#pragma once
// The gamepad's e-stop button: a press (released -> pressed) of the configured button on any
// connected pad engages the latching e-stop on safety/estop. Holding it, releasing it or the pad
// going away does nothing more: only an explicit reset (safety_estop action=reset) clears the
// latch. A pad whose first state already has the button down counts as a press.
#include <cstdint>
#include <optional>
#include <unordered_map>

#include "mimic/gamepad_gateway/mapping.hpp"

namespace mimic::gamepad_gateway {

class EStopButton {
 public:
  // bit: the BUTTON_* bit; nullopt = no e-stop button (pressed() is always false)
  explicit EStopButton(std::optional<uint32_t> bit) : bit_(bit) {}
  bool enabled() const { return bit_.has_value(); }
  // Every published state of every pad, in order: true when this one is a press.
  bool pressed(const PadState& s) {
    if (!bit_) return false;
    const bool down = s.connected && ((s.buttons >> *bit_) & 1u) != 0;
    bool& was = down_[s.pad_id];
    const bool press = down && !was;
    was = down;
    if (!s.connected) down_.erase(s.pad_id);
    if (press) ++presses_;
    return press;
  }
  uint64_t presses() const { return presses_; }

 private:
  std::optional<uint32_t> bit_;
  std::unordered_map<uint32_t, bool> down_;
  uint64_t presses_ = 0;
};

}  // namespace mimic::gamepad_gateway
