#pragma once
// Hard limits for one joint, applied to every command (docs/safety.md, "Hard limits").
//
// The limiter keeps the previous command (q_p, v_p) and chooses the next one, dt later, as the
// point closest to the desired motion inside these constraints. Hard, in priority order:
//   1. position:     lower <= q <= upper
//   2. velocity:     |q - q_p| <= v_max * dt
//   3. acceleration: |(q - q_p)/dt - v_p| <= a_max * dt
//   4. braking:      v^2 / (2 a_max) + v dt <= distance to the position limit ahead
//                    (the command can always stop inside the limits without exceeding a_max)
// and soft:
//   5. measured window: the command stays within w of the measured position,
//                    w = v_max (T + min(age, T)) + |v_meas| loop_delay
//                    (T = the command period, age = how old the measurement is, loop_delay = how
//                    far the measured state trails the command: command -> robot cycle ->
//                    joint_state); relative to the robot (moving at v_meas) the command approaches
//                    the window's edges no faster than it can stop at them (the braking bound of
//                    4). Where that conflicts with 1-4 (the robot stopped short, or lags more than
//                    w) the command brakes at a_max toward the window: it overshoots the window by
//                    at most the distance it needs to stop, v_rel^2 / (2 a_max), and never jumps. A
//                    stuck robot (v_meas = 0) is never run ahead of by more than w = v_max (T +
//                    age) when the command starts at rest inside the window.
//   6. goal range:   goal_lo - goal_tol <= q <= goal_hi + goal_tol (the range of the recent
//   targets):
//                    approached no faster than the command can stop at its edge (fixed: a goal that
//                    reverses leaves its turning point as the edge), so a reversing goal is not
//                    overshot by more than goal_tol; the price is lag behind a fast goal,
//                    v^2 / (2 a_max) - goal_tol. Soft like 5, and below it.
// Constraints 1-4 are consistent along any trajectory that obeyed them; if they ever conflict (an
// "override", never expected) the position wins.
// The desired velocity moves with the goal and closes the remaining gap e = p_des - (q_p + v_des
// dt) no faster than it can stop (relative to the goal) there:
//   v = v_des + clamp(e/dt, -b(|e|), b(|e|)),  b(e) = max(-a dt + sqrt(a^2 dt^2 + 2 a e), min(e/dt,
//   a dt))
// so a far or stationary goal (posture, hold) is reached without overshoot, and a goal that moves
// smoothly (the Kalman estimate) passes through unchanged.
#include <cstdint>

#include "mimic/robot_model/motion_limits.hpp"

namespace mimic::safety_filter {

struct JointLimits {
  double lower = 0;  // rad
  double upper = 0;  // rad
  double v_max = 0;  // rad/s
  double a_max = 0;  // rad/s^2
};

enum LimitFlag : uint8_t {
  kLimitPosition = 1,      // the desired position was outside the position limits
  kLimitVelocity = 2,      // velocity (or the measured window) changed the command
  kLimitAcceleration = 4,  // acceleration or braking changed the command
  kLimitOverride = 8,      // the hard constraints conflicted: the position won (never expected)
  kLimitGoal = 16,         // braked so as not to overshoot the recent targets' range (constraint 6)
};

struct LimiterInput {
  double p_des = 0;          // desired position
  double v_des = 0;          // desired velocity (0 for a stationary goal)
  double q_meas = 0;         // measured position
  double v_meas = 0;         // measured velocity (0 if unknown)
  double dt = 0.01;          // time since the previous command, 0 < dt <= 3 periods
  double period = 0.01;      // command period T
  double meas_age = 0;       // age of q_meas (s)
  double loop_delay = 0.03;  // how far the measured state trails the command (s), see the window
  double goal_lo =
      -1e300;  // the range the command may not leave by more than goal_tol (constraint 6;
  double goal_hi = 1e300;  //   the recent targets while following; unbounded otherwise)
  double goal_tol = 0;
  double speed_scale = 1;  // scales the approach speed (not the hard limits), e.g. safe posture
};

struct LimiterState {
  double q = 0;
  double v = 0;
  double dt =
      0;  // length of the step that set v (0: none yet, e.g. after a reset to the measured state)
};

using robot_model::braking_speed;  // the discrete braking bound
                                   // (mimic/robot_model/motion_limits.hpp)

// The measured window w (constraint 5) for this input.
double window(const JointLimits& lim, const LimiterInput& in);

// Computes the next command from state s (updated in place); returns LimitFlag bits.
uint8_t limit_step(const JointLimits& lim, const LimiterInput& in, LimiterState& s);

}  // namespace mimic::safety_filter
