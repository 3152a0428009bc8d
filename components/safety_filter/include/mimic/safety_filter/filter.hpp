#pragma once
// The safety filter chain (docs/safety.md), as a library without DDS: the node feeds it the
// messages it receives and publishes what it returns.
//
//   target -> NaN/inf + name/robot checks -> tracking gate -> joint-space and Cartesian jump
//          -> moving average (eq. 1) -> constrained Kalman filter (eqs. 2-5) -> goal
//   command(now) -> mode (e-stop > deadman > robot state > stale/hold/safe posture > following,
//          activation ramp) -> hard limits relative to the measured state -> joint command
//
// Times are monotonic nanoseconds supplied by the caller, so everything is testable without
// sleeping. Nothing here allocates after create() on the paths that run per target or command
// (as long as the joint names of the messages do not change).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mimic/core/estop.hpp"
#include "mimic/core/expected.hpp"
#include "mimic/robot_model/profile.hpp"
#include "mimic/safety_filter/config.hpp"
#include "mimic/safety_filter/deadman.hpp"
#include "mimic/safety_filter/jump.hpp"
#include "mimic/safety_filter/kalman.hpp"
#include "mimic/safety_filter/limiter.hpp"
#include "mimic/safety_filter/moving_average.hpp"

namespace mimic::safety_filter {

// SafetyStatus codes (idl/safety.idl SAFETY_*), repeated here so the library needs no message
// types.
enum Code : uint8_t {
  kOk = 0,
  kLimited = 1,
  kRejected = 2,
  kHolding = 3,
  kStale = 4,
  kDeadman = 5,
  kEstopped = 6,
  kFault = 7,
};

// Intervention kinds; each has a counter (SafetyStatus.counters, Health counters).
enum class Kind : uint8_t {
  nan_rejected,             // target with NaN/inf
  robot_rejected,           // target for another robot profile
  name_rejected,            // target naming a joint the profile does not have
  malformed_rejected,       // sizes differ, no joints, a joint twice
  gate_rejected,            // low confidence / several persons (seed 002)
  jump_rejected,            // a joint moved more than its threshold since the previous target
  cartesian_jump_rejected,  // a chain tip moved more than the threshold (seed 003)
  kalman_bounded,           // the Kalman estimate was projected onto the bounds
  clip_position,            // command clipped at a position limit
  clip_velocity,            // ... at the velocity limit or the measured-state window
  clip_acceleration,        // ... by the acceleration limit (or braking before a limit)
  limit_override,           // the hard limits conflicted: the position won (never expected)
  step_reengaged,  // a rejected jump that lasted (jump.settle_frames): accepted through the ramp
  goal_braked,     // braked so as not to overshoot the recent targets (limits.goal_overshoot_rad)
  stale_hold,      // targets stale: holding
  safe_posture,    // targets stale longer: moving to the safe posture
  deadman,         // deadman released (or its gamepad went silent)
  estop,           // e-stop engaged
  joint_state_stale,     // robot/joint_state stale: holding
  joint_state_rejected,  // joint_state for another robot, missing joints, NaN
  walk_rejected,         // walk target for another robot or with NaN/inf
  walk_clipped,          // walk target clipped to the speed limits
  fault,                 // a non-finite command was computed (never expected)
  count
};
constexpr size_t kKindCount = static_cast<size_t>(Kind::count);
const char* kind_name(Kind k);

enum class Mode : uint8_t {
  waiting_robot,   // no joint_state yet: nothing is published
  disabled,        // not enabled (start, after an e-stop reset): holding until an operator's enable
  waiting_target,  // no target yet: holding the start position
  following,
  holding,       // stale targets or untrustworthy tracking: stopped
  safe_posture,  // stale for longer: moving to the safe posture
  deadman,
  estop,
  robot_stale,  // joint_state stopped arriving: stopped
};
const char* mode_name(Mode m);

enum class Verdict : uint8_t {
  accepted,
  wrong_robot,
  malformed,
  unknown_joint,
  non_finite,
  gate,
  joint_jump,
  cartesian_jump,
};
const char* verdict_name(Verdict v);

struct TargetView {
  std::string_view robot;
  const std::vector<std::string>& names;
  const std::vector<double>& positions;
  const std::vector<double>& velocities;
  double tracking_confidence = 1.0;
  uint32_t persons_in_view = 1;
  int64_t source_stamp_ns = 0;
  uint8_t mode = 0;  // JointTarget.mode (MODE_*): whether the deadman applies (deadman.modes)
};

struct JointStateView {
  std::string_view robot;
  const std::vector<std::string>& names;
  const std::vector<double>& positions;
  const std::vector<double>& velocities;
};

struct Command {
  std::vector<double> positions;  // profile order
  std::vector<double> velocities;
  int64_t source_stamp_ns = 0;  // of the newest accepted target (0 before the first)
};

struct WalkOutput {
  double forward_mps = 0;
  double side_mps = 0;
  double turn_radps = 0;
  int64_t source_stamp_ns = 0;
};

class SafetyFilter {
 public:
  // Validates cfg against the profile (posture names, joint overrides, deadman button).
  static Expected<std::unique_ptr<SafetyFilter>> create(const robot_model::RobotProfile& profile,
                                                        const SafetyFilterConfig& cfg);

  // ---- inputs ----
  // The start of the start-up hold (watchdog.startup_hold_s); without a call, the first input.
  // start_wall_ns: resets and enables published before it are history (mimic/core/estop.hpp);
  // a latch restored before (restore_estop) stays.
  void start(int64_t now_ns, int64_t start_wall_ns = 0) {
    start_ns_ = now_ns;
    latch_.set_start_wall(start_wall_ns);
  }
  // The persisted e-stop latch, at start (before any e-stop message).
  void restore_estop(bool latched, std::string source, std::string reason) {
    latch_.restore(latched, std::move(source), std::move(reason));
  }
  Verdict on_target(const TargetView& t, int64_t now_ns);
  bool on_joint_state(const JointStateView& s, int64_t now_ns);
  // engage latches (and disables); reset clears the latch; enable arms motion (refused while
  // latched).
  EStopLatch::Change on_estop(const EStopEvent& e, int64_t now_ns);
  void on_gamepad(uint32_t pad_id, bool connected, uint32_t buttons, int64_t now_ns);
  bool on_walk_target(std::string_view robot, double forward_mps, double side_mps,
                      double turn_radps, int64_t source_stamp_ns, int64_t now_ns);

  // ---- outputs ----
  // The joint command for time now (advances the limiter), or nullptr while no joint_state has
  // arrived (never command blind).
  const Command* command(int64_t now_ns);
  // The walk command for time now (advances its acceleration limiter); nullopt without joint_state.
  std::optional<WalkOutput> walk(int64_t now_ns);

  // Status of the latest command() call, and its reason in words.
  uint8_t code() const { return code_; }
  std::string reason(int64_t now_ns) const;
  Mode mode() const { return mode_; }
  bool estop_latched() const { return latch_.latched(); }
  bool enabled() const { return latch_.enabled(); }
  const EStopLatch& estop() const { return latch_; }
  bool has_robot_state() const { return has_state_; }
  bool ramping(int64_t now_ns) const;
  uint64_t counter(Kind k) const { return counters_[static_cast<size_t>(k)]; }
  uint64_t interventions() const;
  const std::array<uint64_t, kKindCount>& counters() const { return counters_; }
  const std::string& last_rejection() const { return reject_reason_; }

  // ---- introspection (tests, docs) ----
  const std::vector<std::string>& joint_names() const { return names_; }
  const std::vector<JointLimits>& limits() const { return limits_; }
  double command_period_s() const { return period_s_; }
  int moving_average_window() const { return ma_.window(); }
  const std::vector<double>& safe_posture() const { return safe_q_; }
  const std::vector<double>& measured() const { return q_meas_; }
  const MinJerkKalman& kalman(size_t joint) const { return kf_[joint]; }
  const std::vector<std::string>& missing_chains() const { return tips_.missing(); }

 private:
  SafetyFilter() = default;
  bool map_names(const std::vector<std::string>& names, std::vector<std::string>& cache_names,
                 std::vector<size_t>& cache_idx, std::string* unknown);
  void reset_pipeline();
  void set_mode(Mode m, int64_t now_ns);
  void start_ramp(int64_t now_ns);
  Mode evaluate_mode(int64_t now_ns) const;
  void count(Kind k) { ++counters_[static_cast<size_t>(k)]; }
  void reject(Kind k, Verdict v, std::string why, int64_t now_ns);
  uint8_t compute_code(int64_t now_ns) const;

  SafetyFilterConfig cfg_;
  std::string robot_;
  std::vector<std::string> names_;
  std::vector<JointLimits> limits_;
  std::vector<double> jump_thr_;
  std::vector<double> safe_q_;
  std::string safe_name_;
  size_t n_ = 0;
  double period_s_ = 0.01;
  int64_t period_ns_ = 10'000'000;
  int64_t hold_ns_ = 0, safe_ns_ = 0, state_timeout_ns_ = 0, ramp_ns_ = 0, max_pred_ns_ = 0,
          startup_ns_ = 0;
  int64_t start_ns_ = 0;
  void started(int64_t now_ns) {
    if (start_ns_ == 0) start_ns_ = now_ns;
  }

  // pipeline
  MovingAverage ma_;
  std::vector<MinJerkKalman> kf_;
  TipKinematics tips_;
  std::vector<double> ref_q_;  // previous well-formed target per joint (is a step consistent?)
  std::vector<char> ref_valid_;
  std::vector<double> acc_q_;  // last accepted target per joint (the jump reference)
  std::vector<char> acc_valid_;
  std::vector<Eigen::Vector3d> acc_tips_;
  bool acc_tips_valid_ = false;
  int step_frames_ = 0;           // consecutive rejected jumps, each consistent with the one before
  bool step_hold_ = false;        // a jump that persists: holding
  std::vector<double> ref_full_;  // full vector of the previous target (for FK)
  std::vector<Eigen::Vector3d> ref_tips_, new_tips_;
  bool ref_tips_valid_ = false;
  int64_t last_ref_ns_ = 0;
  std::vector<double> scratch_full_;
  std::vector<double> p_out_, v_out_, a_out_;  // chain output per joint (estimate at update time)
  std::vector<int64_t> upd_mono_, upd_src_;    // when each joint was last updated
  std::vector<char> targeted_;
  // recent accepted targets per joint (ring of kGoalRing): their range bounds the overshoot
  static constexpr size_t kGoalRing = 256;
  std::vector<double> goal_val_;  // n_ * kGoalRing
  std::vector<int64_t> goal_t_;   // n_ * kGoalRing
  std::vector<size_t> goal_head_, goal_count_;
  void push_goal(size_t i, double q, int64_t now_ns);
  bool goal_range(size_t i, int64_t now_ns, double& lo, double& hi) const;
  std::vector<double> goal_q_;  // joints not targeted keep this
  int64_t last_target_ns_ = 0;  // last accepted target (monotonic)
  int64_t newest_source_stamp_ = 0;
  bool gate_hold_ = false;
  std::string gate_reason_;

  // name caches
  std::vector<std::string> target_names_, state_names_;
  std::vector<size_t> target_idx_, state_idx_;
  std::vector<char> seen_;

  // robot state
  bool has_state_ = false;
  int64_t last_state_ns_ = 0;
  std::vector<double> q_meas_, v_meas_;

  // e-stop, deadman
  EStopLatch latch_;
  std::string reset_by_;  // who reset the last e-stop (the disabled reason says so)
  DeadmanTracker deadman_;
  uint32_t deadman_modes_ = 0;  // bit m: the deadman applies in mode m (0 = in every mode)
  uint8_t target_mode_ = 0;     // mode of the newest well-formed target
  // An unknown mode (> MODE_CALIBRATION) needs the deadman too: fail safe.
  bool deadman_applies() const {
    return deadman_.enabled() && (deadman_modes_ == 0 || target_mode_ > 3 ||
                                  ((deadman_modes_ >> target_mode_) & 1u) != 0);
  }

  // command generation
  std::vector<LimiterState> ls_;
  Command cmd_;
  bool has_cmd_ = false;
  int64_t last_cmd_ns_ = 0;
  Mode mode_ = Mode::waiting_robot;
  int64_t mode_since_ns_ = 0;
  bool ramp_active_ = false;
  int64_t ramp_t0_ns_ = 0;
  std::vector<double> ramp_from_;

  // status
  uint8_t code_ = kStale;
  std::array<uint64_t, kKindCount> counters_{};
  int64_t last_limit_ns_ = 0, last_reject_ns_ = 0;
  std::string limit_reason_, reject_reason_;

  // walk
  struct WalkState {
    double target[3] = {0, 0, 0};
    double out[3] = {0, 0, 0};
    int64_t target_ns = 0;
    int64_t last_step_ns = 0;
    int64_t source_stamp_ns = 0;
  } walk_;
};

}  // namespace mimic::safety_filter
