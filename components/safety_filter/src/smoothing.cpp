#include "mimic/safety_filter/smoothing.hpp"

#include <algorithm>

#include "mimic/core/clock.hpp"

namespace mimic::safety_filter {

Smoother::Smoother(const SafetyFilterConfig& cfg, const std::vector<JointLimits>& limits)
    : ma_enabled_(cfg.moving_average.enabled),
      kalman_enabled_(cfg.kalman.enabled),
      limits_(limits),
      hold_ns_(seconds_to_ns(cfg.watchdog.hold_after_s)),
      max_pred_ns_(seconds_to_ns(cfg.kalman.max_prediction_s)),
      goal_window_ns_(seconds_to_ns(cfg.limits.goal_window_s)) {
  const size_t n = limits.size();
  int window = 1;
  if (cfg.moving_average.enabled) {
    window =
        cfg.moving_average.window > 0
            ? cfg.moving_average.window
            : moving_average_window(cfg.moving_average.cutoff_hz, cfg.moving_average.input_rate_hz);
  }
  ma_ = MovingAverage(n, window);
  KalmanParams kp;
  kp.measurement_var = cfg.kalman.measurement_noise_rad * cfg.kalman.measurement_noise_rad;
  kp.process_noise = cfg.kalman.process_noise;
  kp.constrained = cfg.kalman.constrained;
  for (const auto& l : limits) {
    KalmanBounds b;
    b.lo = Eigen::Vector3d(l.lower, -l.v_max, -l.a_max);
    b.hi = Eigen::Vector3d(l.upper, l.v_max, l.a_max);
    kf_.emplace_back(kp, b);
  }
  p_out_.assign(n, 0.0);
  v_out_.assign(n, 0.0);
  a_out_.assign(n, 0.0);
  upd_mono_.assign(n, 0);
  upd_src_.assign(n, 0);
  targeted_.assign(n, 0);
  goal_val_.assign(n * kGoalRing, 0.0);
  goal_t_.assign(n * kGoalRing, 0);
  goal_head_.assign(n, 0);
  goal_count_.assign(n, 0);
}

void Smoother::reset() {
  std::fill(goal_count_.begin(), goal_count_.end(), 0);
  ma_.reset_all();
  for (auto& k : kf_) k.clear();
  std::fill(targeted_.begin(), targeted_.end(), 0);
  std::fill(upd_mono_.begin(), upd_mono_.end(), 0);
  std::fill(upd_src_.begin(), upd_src_.end(), 0);
}

bool Smoother::update(size_t i, double q, int64_t source_stamp_ns, int64_t now, bool& fault) {
  fault = false;
  if (upd_mono_[i] != 0 && now - upd_mono_[i] > hold_ns_) {  // this joint's stream was stale
    ma_.reset(i);
    kf_[i].clear();
    goal_count_[i] = 0;
    upd_mono_[i] = 0;
    upd_src_[i] = 0;
  }
  const double y = ma_enabled_ ? ma_.push(i, q) : q;
  double dt;
  const bool src_ok = upd_src_[i] > 0 && source_stamp_ns > upd_src_[i] &&
                      source_stamp_ns - upd_src_[i] < 1'000'000'000;
  if (src_ok) {
    dt = ns_to_seconds(source_stamp_ns - upd_src_[i]);
  } else if (upd_mono_[i] > 0) {
    dt = ns_to_seconds(now - upd_mono_[i]);
  } else {
    dt = 0;
  }
  dt = std::clamp(dt, 1e-4, 0.5);
  bool bounded = false;
  if (kalman_enabled_) {
    MinJerkKalman& kf = kf_[i];
    if (!kf.initialized() || upd_mono_[i] == 0) {
      kf.reset(y);
    } else if (kf.step(y, dt)) {
      bounded = true;
    }
    if (!kf.state().allFinite()) {  // cannot happen with finite, bounded input; never keep it
      fault = true;
      kf.reset(y);
    }
    p_out_[i] = kf.state()[0];
    v_out_[i] = kf.state()[1];
    a_out_[i] = kf.state()[2];
  } else {
    const auto& l = limits_[i];
    v_out_[i] = upd_mono_[i] > 0 ? std::clamp((y - p_out_[i]) / dt, -l.v_max, l.v_max) : 0.0;
    p_out_[i] = y;  // clipped (and counted) when the command is made
    a_out_[i] = 0;
  }
  upd_mono_[i] = now;
  push_goal(i, std::clamp(q, limits_[i].lower, limits_[i].upper), now);
  upd_src_[i] = source_stamp_ns;
  targeted_[i] = 1;
  return bounded;
}

void Smoother::goal(size_t i, int64_t now, double& p, double& v) const {
  // The estimate extrapolated to now; beyond the prediction horizon the goal stands still.
  const int64_t age = now - upd_mono_[i];
  const double tau = ns_to_seconds(std::clamp<int64_t>(age, 0, max_pred_ns_));
  p = p_out_[i] + v_out_[i] * tau + 0.5 * a_out_[i] * tau * tau;
  v = age > max_pred_ns_ ? 0.0 : v_out_[i] + a_out_[i] * tau;
}

void Smoother::push_goal(size_t i, double q, int64_t now) {
  const size_t slot = i * kGoalRing + goal_head_[i];
  goal_val_[slot] = q;
  goal_t_[slot] = now;
  goal_head_[i] = (goal_head_[i] + 1) % kGoalRing;
  goal_count_[i] = std::min(goal_count_[i] + 1, kGoalRing);
}

bool Smoother::goal_range(size_t i, int64_t now, double& lo, double& hi) const {
  const int64_t since = now - goal_window_ns_;
  lo = 1e300;
  hi = -1e300;
  for (size_t k = 0; k < goal_count_[i]; ++k) {
    const size_t slot =
        i * kGoalRing + (goal_head_[i] + kGoalRing - 1 - k) % kGoalRing;  // newest first
    if (goal_t_[slot] < since && k > 0) break;  // the newest one always counts
    lo = std::min(lo, goal_val_[slot]);
    hi = std::max(hi, goal_val_[slot]);
  }
  return goal_count_[i] > 0;
}

}  // namespace mimic::safety_filter
