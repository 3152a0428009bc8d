#include "mimic/safety_filter/walk.hpp"

#include <algorithm>

#include "mimic/core/clock.hpp"

namespace mimic::safety_filter {

WalkLimiter::WalkLimiter(const WalkConfig& cfg, double command_period_s)
    : cfg_(cfg), period_s_(command_period_s), timeout_ns_(seconds_to_ns(cfg.timeout_s)) {}

bool WalkLimiter::set_target(double fwd, double side, double turn, int64_t source_stamp_ns,
                             int64_t now) {
  const double lim[3] = {cfg_.max_forward_mps, cfg_.max_side_mps, cfg_.max_turn_radps};
  const double in[3] = {fwd, side, turn};
  bool clipped = false;
  for (int k = 0; k < 3; ++k) {
    target_[k] = std::clamp(in[k], -lim[k], lim[k]);
    clipped = clipped || target_[k] != in[k];
  }
  target_ns_ = now;
  source_stamp_ns_ = source_stamp_ns;
  return clipped;
}

WalkOutput WalkLimiter::step(bool allowed, int64_t now) {
  allowed = allowed && target_ns_ != 0 && now - target_ns_ <= timeout_ns_;
  const double dt =
      last_step_ns_ == 0 ? period_s_ : std::clamp(ns_to_seconds(now - last_step_ns_), 0.0, 0.1);
  last_step_ns_ = now;
  if (!allowed) {
    out_[0] = out_[1] = out_[2] = 0;
  } else {
    const double acc[3] = {cfg_.max_linear_accel_mps2, cfg_.max_linear_accel_mps2,
                           cfg_.max_turn_accel_radps2};
    for (int k = 0; k < 3; ++k) {
      out_[k] = std::clamp(target_[k], out_[k] - acc[k] * dt, out_[k] + acc[k] * dt);
    }
  }
  return WalkOutput{out_[0], out_[1], out_[2], source_stamp_ns_};
}

}  // namespace mimic::safety_filter
