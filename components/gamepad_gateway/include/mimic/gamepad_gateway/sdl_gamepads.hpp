#pragma once
// Every game controller SDL2 sees, with hot-plug: SDL's game-controller API (SDL 2.26), headless
// (only the game-controller subsystem is initialised: no video, no window, no SDL signal
// handlers). One instance per process: SDL's state is global.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/gamepad_gateway/mapping.hpp"

namespace mimic::gamepad_gateway {

struct SdlOptions {
  bool joycons_combined = false;  // SDL_JOYSTICK_HIDAPI_COMBINE_JOY_CONS
  bool joycons_vertical = true;   // SDL_JOYSTICK_HIDAPI_VERTICAL_JOY_CONS
  bool button_labels = true;      // SDL_GAMECONTROLLER_USE_BUTTON_LABELS
  std::string mappings_file;      // gamecontrollerdb.txt format; "" = none
  double stick_deadzone = 0.125;  // radial, 0..1
  bool imu = true;                // enable accelerometer + gyroscope where the pad has them
  bool pair_imu_right = true;     // combined Joy-Cons: which Joy-Con's IMU (one per message)
};

struct SdlCounters {
  uint64_t connects = 0;
  uint64_t disconnects = 0;
  uint64_t unmapped_joysticks = 0;  // joysticks SDL has no game-controller mapping for
  uint64_t open_failures = 0;
  uint64_t sensor_failures = 0;  // a sensor the pad has could not be enabled or read
};

class SdlGamepads {
 public:
  // Sets SDL's hints, initialises the game-controller subsystem and loads mappings_file.
  static Expected<std::unique_ptr<SdlGamepads>> open(const SdlOptions& options);
  ~SdlGamepads();
  SdlGamepads(const SdlGamepads&) = delete;
  SdlGamepads& operator=(const SdlGamepads&) = delete;

  // Pumps SDL's events: opens game controllers that appeared, closes those that went away
  // (appended to `removed` with connected = false and neutral inputs) and reads every pad.
  // A button pressed and released between two polls is reported as held in this poll.
  void poll(int64_t wall_ns, std::vector<PadState>& removed);

  const std::vector<PadState>& pads() const;  // connected pads, as of the last poll
  const SdlCounters& counters() const;
  // Name and GUID of the last joystick without a mapping ("" = none), for diagnostics.
  const std::string& last_unmapped() const;

 private:
  struct Impl;
  explicit SdlGamepads(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::gamepad_gateway
