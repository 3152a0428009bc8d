#pragma once
// gamepad_gateway: one GamepadState per connected pad on "operator/gamepad" (SDL2 game
// controllers: Joy-Cons, Pro controller, any pad SDL has a mapping for), with hot-plug.
#include <memory>
#include <optional>
#include <string>

#include "mimic/core/runtime.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/gamepad_gateway/estop_button.hpp"
#include "mimic/gamepad_gateway/gateway.hpp"
#include "mimic/gamepad_gateway/sdl_gamepads.hpp"
#include "mimic/gamepad_gateway/virtual_pad.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/msg/buttons.hpp"

namespace mimic::gamepad_gateway {

struct GamepadGatewayConfig {
  double rate_hz = 60;
  double poll_hz = 250;
  double stick_deadzone = 0.125;
  double change_threshold = 0.02;
  int expected_pads = 1;
  bool imu = true;
  bool joycons_combined = false;
  bool joycons_vertical = true;
  bool button_labels = true;
  std::string joycon_pair_imu = "right";
  std::string mappings_file;
  std::string virtual_test_device = "none";
  std::string virtual_test_press;
  double virtual_test_press_period_s = 2;
  std::string estop_button = "guide";
  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, "periodic GamepadState per pad (changes go out at once, up to poll_hz)",
      config::Range{1, 1000});
    v("poll_hz", poll_hz, "SDL polling rate: the latency of on-change messages (>= rate_hz)",
      config::Range{10, 1000});
    v("stick_deadzone", stick_deadzone, "radial stick dead zone (0 = none)", config::Range{0, 0.9});
    v("change_threshold", change_threshold,
      "stick/trigger movement that triggers an immediate message", config::Range{0, 1});
    v("expected_pads", expected_pads, "fewer connected pads = health DEGRADED",
      config::Range{0, 16});
    v("imu", imu, "enable accelerometer and gyroscope on pads that have them");
    v("joycons_combined", joycons_combined,
      "SDL HIDAPI: a left + right Joy-Con pair is one pad (joycon_pair) instead of two");
    v("joycons_vertical", joycons_vertical,
      "SDL HIDAPI: single Joy-Cons held upright (one per hand) instead of sideways");
    v("button_labels", button_labels,
      "Nintendo face buttons by label (A = the button printed A) instead of by position");
    v("joycon_pair_imu", joycon_pair_imu, "combined Joy-Cons: whose IMU is published",
      config::OneOf{{"left", "right"}});
    v("mappings_file", mappings_file,
      "extra SDL game-controller mappings (gamecontrollerdb.txt format)");
    v("estop_button", estop_button,
      "a press of this button on any pad engages the latching e-stop on safety/estop (\"\" = "
      "none); only "
      "safety_estop action=reset clears it. Joy-Con / Pro controller: guide = Home",
      config::OneOf{msg::button_names(true)});
    v("virtual_test_device", virtual_test_device,
      "DEVICE SIMULATOR for tests/demos: attach one SDL virtual pad of this kind (none = off)",
      config::OneOf{{"none", "generic", "pro", "joycon_left", "joycon_right", "joycon_pair"}});
    v("virtual_test_press", virtual_test_press,
      "DEVICE SIMULATOR: the simulated pad presses this button for 0.2 s every "
      "virtual_test_press_period_s, "
      "first after one period (\"\" = never; needs virtual_test_device)",
      config::OneOf{msg::button_names(true)});
    v("virtual_test_press_period_s", virtual_test_press_period_s, "period of virtual_test_press",
      config::Range{0.5, 3600});
  }
};

class GamepadGatewayNode {
 public:
  static constexpr const char* kName = "gamepad_gateway";
  static constexpr const char* kDescription =
      "gamepad_gateway: publishes every connected gamepad (Joy-Cons, Pro controller, SDL2 game "
      "controllers) on operator/gamepad (docs/devices.md); its e-stop button engages safety/estop.";
  using Config = GamepadGatewayConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  void report(Context& ctx);
  void simulate_press(int64_t now);
  void engage_estop(const PadState& st);

  Config cfg_;
  Ticker poll_;  // poll_hz
  int64_t next_report_ns_ = 0;
  std::unique_ptr<dds::Writer<msg::GamepadState>> out_;
  std::unique_ptr<dds::Writer<msg::EStop>> estop_out_;
  std::unique_ptr<dds::Reader<msg::EStop>> estop_in_;  // sees resets: then our engage is withdrawn
  bool engaged_ = false;
  std::optional<EStopButton> estop_button_;
  msg::GamepadState msg_;
  std::unique_ptr<SdlGamepads> pads_;
  std::optional<GamepadGateway> gateway_;
  std::optional<VirtualPad> simulator_;
  std::optional<uint32_t> press_bit_;  // virtual_test_press
  int64_t press_t0_ns_ = 0;
  bool press_down_ = false;
  uint64_t reported_unmapped_ = 0;
};

}  // namespace mimic::gamepad_gateway
