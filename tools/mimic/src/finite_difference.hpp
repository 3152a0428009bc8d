#pragma once
// `mimic monitor`'s independent limit oracle for one joint of one stream (robot/joint_command or
// robot/joint_state): velocity and acceleration from finite differences of the positions over the
// messages' publish stamps, never from the velocity field the publisher filled in.
//
// The safety filter and the robot adapter stamp a sample with the wall time of the step that
// computed it (Writer::write(msg, stamp)), so a step published late (preempted before the write)
// does not shorten the next interval. J (stamp_jitter_s) bounds how far the interval between two
// stamps may still differ from the interval the publisher moved the joint in. A sample counts as a
// violation only if no timing within J of the stamps satisfies the limit:
//   velocity (every pair of consecutive samples, dt = t1 - t0 > 0; a position jump is this check):
//     |q1 - q0| > v_max (1 + velocity_tolerance) (dt + J)
//   acceleration (on anchors: the next sample at least W = acceleration_window_s after the previous
//   anchor; two consecutive anchor intervals Ta, Tb with positions changed by dqa, dqb):
//     va in dqa / [Ta - J, Ta + J], vb in dqb / [Tb - J, Tb + J] (intervals)
//     distance(va, vb) > a_max (1 + acceleration_tolerance) ((Ta + Tb) / 2 + J)
// A stamp not after the previous one (duplicate, reordered, clock step) is counted and the
// differences restart at that sample; nothing is ever divided by an interval shorter than W - J >
// 0. Ratios (observed / allowed, the same allowances) are kept for the worst sample: <= 1 is
// within.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace mimic::cli {

struct FdSettings {
  double jitter_s = 0.0005;
  double velocity_tolerance = 0.01;
  double acceleration_tolerance = 0.05;
  double window_s = 0.008;
};

struct FdResult {
  bool velocity = false;  // this sample broke the velocity limit
  bool acceleration =
      false;             // this sample closed an anchor interval that broke the acceleration limit
  bool skipped = false;  // stamp not after the previous one: differences restart here
  double velocity_ratio = 0;  // observed / allowed (0 when not evaluated)
  double acceleration_ratio = 0;
};

class JointDifferencer {
 public:
  FdResult add(int64_t stamp_ns, double q, double v_max, double a_max, const FdSettings& s) {
    FdResult r;
    if (!has_prev_ || stamp_ns <= prev_t_) {
      r.skipped = has_prev_;
      restart(stamp_ns, q);
      return r;
    }
    const double dt = ns_to_seconds(stamp_ns - prev_t_);
    const double allowed_step = v_max * (1 + s.velocity_tolerance) * (dt + s.jitter_s);
    const double step = std::fabs(q - prev_q_);
    r.velocity_ratio = allowed_step > 0 ? step / allowed_step : (step > 0 ? INFINITY : 0);
    r.velocity = r.velocity_ratio > 1;
    prev_t_ = stamp_ns;
    prev_q_ = q;

    const double T = ns_to_seconds(stamp_ns - anchor_t_);
    if (T < s.window_s || T - s.jitter_s <= 0) return r;
    const double dq = q - anchor_q_;
    const double lo = std::min(dq / (T + s.jitter_s), dq / (T - s.jitter_s));
    const double hi = std::max(dq / (T + s.jitter_s), dq / (T - s.jitter_s));
    if (has_velocity_) {
      const double gap = std::max({0.0, lo - v_hi_, v_lo_ - hi});
      const double allowed =
          a_max * (1 + s.acceleration_tolerance) * (0.5 * (T + v_T_) + s.jitter_s);
      r.acceleration_ratio = allowed > 0 ? gap / allowed : (gap > 0 ? INFINITY : 0);
      r.acceleration = r.acceleration_ratio > 1;
    }
    has_velocity_ = true;
    v_lo_ = lo;
    v_hi_ = hi;
    v_T_ = T;
    anchor_t_ = stamp_ns;
    anchor_q_ = q;
    return r;
  }

 private:
  void restart(int64_t t, double q) {
    has_prev_ = true;
    prev_t_ = anchor_t_ = t;
    prev_q_ = anchor_q_ = q;
    has_velocity_ = false;
  }
  bool has_prev_ = false, has_velocity_ = false;
  int64_t prev_t_ = 0, anchor_t_ = 0;
  double prev_q_ = 0, anchor_q_ = 0;
  double v_lo_ = 0, v_hi_ = 0,
         v_T_ = 0;  // velocity interval of the last anchor interval, its length
};

}  // namespace mimic::cli
