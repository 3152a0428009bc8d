#pragma once
// Gamepad button names for configuration (a deadman, an e-stop button, mode and posture buttons):
// the BUTTON_* constants of idl/devices.idl, lower-case without the prefix. One table for every
// process that reads or writes GamepadState.buttons.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mimic/msg/all.hpp"

namespace mimic::msg {

// Index = the BUTTON_* bit.
inline constexpr std::array<const char*, 20> kButtonNames{"a",
                                                          "b",
                                                          "x",
                                                          "y",
                                                          "back",
                                                          "guide",
                                                          "start",
                                                          "left_stick",
                                                          "right_stick",
                                                          "left_shoulder",
                                                          "right_shoulder",
                                                          "dpad_up",
                                                          "dpad_down",
                                                          "dpad_left",
                                                          "dpad_right",
                                                          "misc1",
                                                          "paddle1",
                                                          "paddle2",
                                                          "paddle3",
                                                          "paddle4"};
static_assert(BUTTON_A == 0 && BUTTON_BACK == 4 && BUTTON_GUIDE == 5 &&
                  BUTTON_RIGHT_SHOULDER == 10 && BUTTON_DPAD_RIGHT == 14 && BUTTON_MISC1 == 15 &&
                  BUTTON_PADDLE4 == 19,
              "kButtonNames follows the BUTTON_* bits of idl/devices.idl");

// The BUTTON_* bit of a name ("right_shoulder" -> 10); nullopt for an unknown name.
inline std::optional<uint32_t> button_bit(std::string_view name) {
  for (uint32_t i = 0; i < kButtonNames.size(); ++i) {
    if (name == kButtonNames[i]) return i;
  }
  return std::nullopt;
}

// The names, optionally with "" first (= no button), for config::OneOf.
inline std::vector<std::string> button_names(bool with_none) {
  std::vector<std::string> v;
  if (with_none) v.emplace_back("");
  for (const char* n : kButtonNames) v.emplace_back(n);
  return v;
}

}  // namespace mimic::msg
