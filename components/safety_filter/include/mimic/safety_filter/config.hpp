#pragma once
// The safety filter's configuration: one struct with in-class defaults (the source of truth), used
// by the logic library and by the node (YAML keys, help text and validation come from visit()).
// docs/safety.md explains every stage and its formula.
#include <map>
#include <string>
#include <vector>

#include "mimic/core/config.hpp"
#include "mimic/core/step_driver.hpp"
#include "mimic/msg/buttons.hpp"

namespace mimic::safety_filter {

// Tracking gate (seed 002): refuse targets derived from untrustworthy tracking.
struct GateConfig {
  bool enabled = true;
  double min_confidence = 0.5;
  int max_persons = 1;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "refuse targets from low-confidence or multi-person tracking (and hold)");
    v("min_confidence", min_confidence, "JointTarget.tracking_confidence below this is refused",
      config::Range{0, 1});
    v("max_persons", max_persons,
      "JointTarget.persons_in_view above this is refused (0 = unknown is accepted)",
      config::Range{1, 100});
  }
};

// Jump rejection (seed 003): joint space and Cartesian (wrist) jumps between consecutive targets.
struct JumpConfig {
  bool joint_enabled = true;
  double joint_threshold_rad = 0.5;
  std::map<std::string, double> joint_overrides;  // joint name -> threshold (rad)
  bool cartesian_enabled = true;
  double cartesian_threshold_m = 0.10;
  std::vector<std::string> chains{"left_arm", "right_arm"};
  int settle_frames = 5;
  template <class V>
  void visit(V& v) {
    v("joint_enabled", joint_enabled,
      "reject a target in which a joint moved more than its threshold");
    v("joint_threshold_rad", joint_threshold_rad,
      "largest joint change between consecutive targets", config::Range{0.001, 10});
    v("joint_overrides", joint_overrides,
      "per-joint thresholds (rad), a map of joint names, e.g. {LHand: 1.0}",
      config::Range{0.001, 10});
    v("cartesian_enabled", cartesian_enabled,
      "reject a target that moves a chain tip (wrist) too far (KDL FK)");
    v("cartesian_threshold_m", cartesian_threshold_m,
      "largest tip displacement between consecutive targets (seed 003: 10 cm)",
      config::Range{0.001, 10});
    v("chains", chains,
      "profile chains whose tips are checked (chains the profile lacks are skipped)");
    v("settle_frames", settle_frames,
      "a jump that persists is held; once the new level has lasted this many more targets (each "
      "within the "
      "thresholds of the one before) it is accepted, through the activation ramp",
      config::Range{1, 1000});
  }
};

// Moving-average pre-filter (seed 004, eq. 1).
struct MovingAverageConfig {
  bool enabled = true;
  double input_rate_hz = 30;
  double cutoff_hz = 5;
  int window = 0;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "moving-average pre-filter on every targeted joint");
    v("input_rate_hz", input_rate_hz, "rate of robot/joint_target (f_s of eq. 1)",
      config::Range{1, 2000});
    v("cutoff_hz", cutoff_hz, "cut-off frequency (f_co of eq. 1)", config::Range{0.01, 1000});
    v("window", window,
      "window length N; 0 = from eq. 1 (N = sqrt(0.44294^2 + (fco/fs)^2) / (fco/fs))",
      config::Range{0, 1000});
  }
};

// Constrained-state Kalman filter with the minimum-jerk model (seed 004, eqs. 2-5).
struct KalmanConfig {
  bool enabled = true;
  bool constrained = true;
  double measurement_noise_rad = 0.01;
  double process_noise = 1.0e4;
  double max_prediction_s = 0.05;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "per-joint Kalman filter (state: angle, velocity, acceleration)");
    v("constrained", constrained,
      "project the estimate onto the profile's position/velocity/acceleration bounds (eq. 5)");
    v("measurement_noise_rad", measurement_noise_rad,
      "R = this^2: standard deviation of a target angle", config::Range{1e-6, 10});
    v("process_noise", process_noise,
      "Q = this * dt on the acceleration state ((rad/s^2)^2 per second)",
      config::Range{1e-6, 1e12});
    v("max_prediction_s", max_prediction_s,
      "commands between targets extrapolate the estimate at most this far", config::Range{0, 1});
  }
};

// Hard limits, relative to the measured state (always on).
struct LimitsConfig {
  double velocity_scale = 1.0;
  double acceleration_scale = 1.0;
  double position_margin_rad = 0.0;
  double loop_delay_s = 0.03;
  double goal_overshoot_rad = 0.02;
  double goal_window_s = 0.5;
  template <class V>
  void visit(V& v) {
    v("velocity_scale", velocity_scale, "fraction of the profile's velocity limits allowed",
      config::Range{0.01, 1});
    v("acceleration_scale", acceleration_scale,
      "fraction of the profile's acceleration limits allowed", config::Range{0.01, 1});
    v("position_margin_rad", position_margin_rad,
      "keep commands this far inside the URDF position limits", config::Range{0, 0.5});
    v("loop_delay_s", loop_delay_s,
      "how far the measured state trails the command (command -> robot cycle -> servo -> "
      "joint_state): the "
      "measured window grows by |v_meas| times this",
      config::Range{0, 1});
    v("goal_overshoot_rad", goal_overshoot_rad,
      "while following, a command goes at most this far beyond the range of the targets of the "
      "last goal_window_s "
      "(no overshoot on reversals: it brakes in time, at a_max)",
      config::Range{0, 10});
    v("goal_window_s", goal_window_s,
      "how far back the targets that bound a command's overshoot reach", config::Range{0.05, 10});
  }
};

// Stale-input watchdog.
struct WatchdogConfig {
  double hold_after_s = 0.2;
  double safe_after_s = 2.0;
  std::string safe_posture;
  double safe_velocity_scale = 0.25;
  double joint_state_timeout_s = 0.5;
  double startup_hold_s = 0.5;
  template <class V>
  void visit(V& v) {
    v("hold_after_s", hold_after_s, "no fresh joint_target for this long: stop and hold",
      config::Range{0.01, 60});
    v("safe_after_s", safe_after_s,
      "no fresh joint_target for this long: move to the safe posture (0 = never)",
      config::Range{0, 3600});
    v("safe_posture", safe_posture,
      "profile posture to move to (\"\" = the profile's neutral posture)");
    v("safe_velocity_scale", safe_velocity_scale,
      "fraction of the velocity limits used to reach the safe posture", config::Range{0.01, 1});
    v("joint_state_timeout_s", joint_state_timeout_s, "no robot/joint_state for this long: hold",
      config::Range{0.01, 60});
    v("startup_hold_s", startup_hold_s,
      "after start, hold this long before following targets (latched e-stops and gamepads arrive "
      "first)",
      config::Range{0, 60});
  }
};

// Activation ramp: blend from the measured state to the targets.
struct RampConfig {
  bool enabled = true;
  double ramp_time_s = 1.0;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "blend from the measured state after start and after every recovery");
    v("ramp_time_s", ramp_time_s, "duration of the blend", config::Range{0.01, 60});
  }
};

// Deadman: a gamepad button that must be held.
struct DeadmanConfig {
  std::string button = "right_shoulder";      // R on a Joy-Con (R) or a Pro Controller
  std::vector<std::string> modes{"gamepad"};  // full-body teleoperation has no pad in hand
  double timeout_s = 0.5;
  template <class V>
  void visit(V& v) {
    v("button", button,
      "button to hold (\"\" = no deadman): a, b, x, y, back, guide, start, left_stick, "
      "right_stick, left_shoulder, right_shoulder, dpad_up, dpad_down, dpad_left, dpad_right, "
      "misc1, paddle1..4",
      config::OneOf{msg::button_names(true)});
    v("modes", modes,
      "operating modes (JointTarget.mode: idle, gamepad, full_body, calibration) in which the "
      "button must be held; "
      "[] = always");
    v("timeout_s", timeout_s, "a gamepad silent for this long no longer holds the deadman",
      config::Range{0.01, 60});
  }
};

// Walking: robot/walk_target -> robot/walk_command.
struct WalkConfig {
  double max_forward_mps = 0.1;
  double max_side_mps = 0.05;
  double max_turn_radps = 0.5;
  double max_linear_accel_mps2 = 0.5;
  double max_turn_accel_radps2 = 2.0;
  double timeout_s = 0.2;
  template <class V>
  void visit(V& v) {
    v("max_forward_mps", max_forward_mps, "forward/backward speed limit", config::Range{0, 10});
    v("max_side_mps", max_side_mps, "sideways speed limit", config::Range{0, 10});
    v("max_turn_radps", max_turn_radps, "turn rate limit", config::Range{0, 10});
    v("max_linear_accel_mps2", max_linear_accel_mps2, "forward and side acceleration limit",
      config::Range{0.001, 100});
    v("max_turn_accel_radps2", max_turn_accel_radps2, "turn acceleration limit",
      config::Range{0.001, 100});
    v("timeout_s", timeout_s, "no fresh walk_target for this long: walk command zero",
      config::Range{0.01, 60});
  }
};

struct SafetyFilterConfig {
  std::string robot = "nao_v5";
  double command_rate_hz = 100;
  double command_lifespan_s = 0.1;
  double status_rate_hz = 10;
  std::string step_thread = "dds";
  std::string state_dir;
  GateConfig gate;
  JumpConfig jump;
  MovingAverageConfig moving_average;
  KalmanConfig kalman;
  LimitsConfig limits;
  WatchdogConfig watchdog;
  RampConfig ramp;
  DeadmanConfig deadman;
  WalkConfig walk;
  template <class V>
  void visit(V& v) {
    v("robot", robot,
      "robot profile id (robots/<id>/<id>.yaml); targets for another robot are refused");
    v("command_rate_hz", command_rate_hz,
      "a command goes out at least this often (holding, ramping, stale, between targets); "
      "its period is the dt of 'never more than v_max*dt ahead of the measured position'",
      config::Range{10, 1000});
    v("command_lifespan_s", command_lifespan_s,
      "DDS lifespan of robot/joint_command: a command not taken within this long after it was "
      "written expires "
      "in the readers' caches, so a stalled robot adapter never executes it (the adapter also "
      "refuses commands "
      "older than its max_command_age_s on receipt; clocks in sync; 0 = infinite)",
      config::Range{0, 10});
    v("status_rate_hz", status_rate_hz, "safety/status rate (also sent on every code change)",
      config::Range{0.1, 100});
    v("step_thread", step_thread,
      "where a target's step runs: dds = on the DDS delivery thread that brought it (no wake-up "
      "hand-off; the step is bounded and never blocks), node = the listener wakes the node's "
      "thread (docs/latency.md)",
      step_thread_choices());
    v("state_dir", state_dir,
      "where the e-stop latch is persisted across restarts (\"\" = $MIMIC_STATE_DIR, else "
      "$XDG_STATE_HOME/mimic, else ~/.local/state/mimic)");
    v.section("gate", gate, "tracking gate (seed 002)");
    v.section("jump", jump, "jump rejection (seed 003)");
    v.section("moving_average", moving_average, "moving-average pre-filter (seed 004, eq. 1)");
    v.section("kalman", kalman,
              "constrained-state Kalman filter, minimum-jerk model (seed 004, eqs. 2-5)");
    v.section("limits", limits, "hard limits relative to the measured state (always on)");
    v.section("watchdog", watchdog, "stale-input watchdog");
    v.section("ramp", ramp, "activation ramp");
    v.section("deadman", deadman, "deadman button on operator/gamepad");
    v.section("walk", walk, "walking velocity limits");
  }
};

}  // namespace mimic::safety_filter
