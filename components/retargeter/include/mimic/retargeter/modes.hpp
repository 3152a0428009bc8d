#pragma once
// Operating modes (seed 002 Algorithm 1) and the blend that makes every mode change jump-free.
//   idle --START--> menu;  menu --X--> gamepad;  menu --A--> full body;  any --B--> idle.
// Gamepad mode: sticks walk, posture buttons (default d-pad up/down/left: stand/sit/crouch).
// Full-body mode: arms, head and legs mimic the operator; walking within a limited area.
// Calibration mode (requested by `mimic calibrate` on robot/mode_request): the retargeter is
// silent.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mimic::retargeter {

enum class Mode : uint8_t { idle = 0, gamepad = 1, full_body = 2, calibration = 3 };
const char* mode_name(Mode m);
std::optional<Mode> mode_from_name(const std::string& name);

class ModeMachine {
 public:
  struct Event {
    bool mode_changed = false;
    std::string posture;  // non-empty: a posture button was pressed (gamepad mode)
  };
  explicit ModeMachine(Mode initial) : mode_(initial) {}
  // The buttons of the newest gamepad sample (bit i = BUTTON_i); acts on presses (rising edges).
  Event on_buttons(uint32_t buttons, const std::map<std::string, std::string>& posture_buttons);
  Event request(Mode m);
  Mode mode() const { return mode_; }
  bool menu() const { return menu_; }

 private:
  Mode mode_;
  bool menu_ = false;
  uint32_t last_buttons_ = 0;
};

// Minimum-jerk blend from a start vector to whatever the mappings produce, over duration_s:
// out = from + s(t) (target - from), s = 10t^3 - 15t^4 + 6t^5.
class Blend {
 public:
  void start(const std::vector<double>& from, int64_t now_ns, double duration_s);
  // Blends targets (joints with set[i]) in place; joints not set are not touched.
  void apply(std::vector<double>& q, const std::vector<uint8_t>& set, int64_t now_ns) const;
  bool active(int64_t now_ns) const { return !from_.empty() && now_ns < start_ns_ + duration_ns_; }
  void cancel() { from_.clear(); }

 private:
  std::vector<double> from_;
  int64_t start_ns_ = 0, duration_ns_ = 0;
};

}  // namespace mimic::retargeter
