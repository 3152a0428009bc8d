#pragma once
// Smoothing of accepted targets (seed 004, docs/safety.md "Smoothing"): per joint, the moving
// average (eq. 1) and then the constrained minimum-jerk Kalman filter (eqs. 2-5), with the actual
// interval between targets (their source stamps, else their arrival). What the command follows:
// the estimate extrapolated to the command's time (at most kalman.max_prediction_s; beyond it the
// goal stands still) and the range of the recent targets, which bounds its overshoot.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mimic/safety_filter/config.hpp"
#include "mimic/safety_filter/kalman.hpp"
#include "mimic/safety_filter/limiter.hpp"
#include "mimic/safety_filter/moving_average.hpp"

namespace mimic::safety_filter {

class Smoother {
 public:
  Smoother() = default;
  Smoother(const SafetyFilterConfig& cfg, const std::vector<JointLimits>& limits);

  // Every joint starts afresh (a stream that was stale, a jump accepted after settling).
  void reset();
  // One accepted target value q for joint i (profile order). True if the Kalman estimate was
  // projected onto the bounds; fault: the estimate was not finite (restarted at q; never expected).
  bool update(size_t i, double q, int64_t source_stamp_ns, int64_t now_ns, bool& fault);
  // Joint i has had a target since the stream (re)started.
  bool targeted(size_t i) const { return targeted_[i] != 0; }
  // The goal of joint i at now: position and velocity (not yet clipped to the limits).
  void goal(size_t i, int64_t now_ns, double& p, double& v) const;
  // The range of joint i's targets of the last limits.goal_window_s (the newest always counts);
  // false before any.
  bool goal_range(size_t i, int64_t now_ns, double& lo, double& hi) const;

  int window() const { return ma_.window(); }
  const MinJerkKalman& kalman(size_t i) const { return kf_[i]; }

 private:
  void push_goal(size_t i, double q, int64_t now_ns);

  bool ma_enabled_ = true, kalman_enabled_ = true;
  std::vector<JointLimits> limits_;
  int64_t hold_ns_ = 0, max_pred_ns_ = 0, goal_window_ns_ = 0;
  MovingAverage ma_;
  std::vector<MinJerkKalman> kf_;
  std::vector<double> p_out_, v_out_, a_out_;  // output per joint (estimate at update time)
  std::vector<int64_t> upd_mono_, upd_src_;    // when each joint was last updated
  std::vector<char> targeted_;
  // recent accepted targets per joint (ring of kGoalRing): their range bounds the overshoot
  static constexpr size_t kGoalRing = 256;
  std::vector<double> goal_val_;  // n * kGoalRing
  std::vector<int64_t> goal_t_;   // n * kGoalRing
  std::vector<size_t> goal_head_, goal_count_;
};

}  // namespace mimic::safety_filter
