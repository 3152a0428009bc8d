#pragma once
// Walking (docs/safety.md "Walking"): robot/walk_target -> robot/walk_command. The target is
// clipped to the speed limits; the command moves toward it within the acceleration limits and is
// zero while walking is not allowed (the filter decides: e-stop, deadman, robot state, tracking)
// or the walk stream is stale.
#include <cstdint>
#include <string_view>

#include "mimic/safety_filter/config.hpp"

namespace mimic::safety_filter {

struct WalkOutput {
  double forward_mps = 0;
  double side_mps = 0;
  double turn_radps = 0;
  int64_t source_stamp_ns = 0;
};

class WalkLimiter {
 public:
  WalkLimiter() = default;
  WalkLimiter(const WalkConfig& cfg, double command_period_s);

  // A finite walk target (the filter checks robot and values); true if it was clipped.
  bool set_target(double forward_mps, double side_mps, double turn_radps, int64_t source_stamp_ns,
                  int64_t now_ns);
  // The command at now; allowed: what the filter's state allows (the stream's age is checked here).
  WalkOutput step(bool allowed, int64_t now_ns);

 private:
  WalkConfig cfg_;
  double period_s_ = 0.01;
  int64_t timeout_ns_ = 0;
  double target_[3] = {0, 0, 0};
  double out_[3] = {0, 0, 0};
  int64_t target_ns_ = 0;
  int64_t last_step_ns_ = 0;
  int64_t source_stamp_ns_ = 0;
};

}  // namespace mimic::safety_filter
