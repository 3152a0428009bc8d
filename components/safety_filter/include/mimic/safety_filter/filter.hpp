#pragma once
// The safety filter chain (docs/safety.md), as a library without DDS: the node feeds it the
// messages it receives and publishes what it returns. SafetyFilter is the front that composes the
// stages, one per file, as the config sections are:
//
//   target -> target_check.hpp (robot, sizes, names, NaN/inf; tracking gate)
//          -> jump.hpp (joint-space and Cartesian jumps, settling)
//          -> smoothing.hpp (moving average eq. 1 -> constrained Kalman filter eqs. 2-5) -> goal
//   command(now) -> mode.hpp (e-stop > disabled > deadman > robot state > stale/hold/safe
//          posture > following; code and reason) + activation ramp
//          -> limiter.hpp (hard limits relative to the measured state) -> joint command
//   walk target -> walk.hpp (speed and acceleration limits) -> walk command
//   deadman.hpp: the deadman button from the gamepads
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
#include "mimic/safety_filter/mode.hpp"
#include "mimic/safety_filter/smoothing.hpp"
#include "mimic/safety_filter/status.hpp"
#include "mimic/safety_filter/target_check.hpp"
#include "mimic/safety_filter/walk.hpp"

namespace mimic::safety_filter {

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
  int moving_average_window() const { return smoother_.window(); }
  const std::vector<double>& safe_posture() const { return safe_q_; }
  const std::vector<double>& measured() const { return q_meas_; }
  const MinJerkKalman& kalman(size_t joint) const { return smoother_.kalman(joint); }
  const std::vector<std::string>& missing_chains() const { return jump_.missing_chains(); }

 private:
  SafetyFilter() = default;
  void reset_pipeline() { smoother_.reset(); }
  void set_mode(Mode m, int64_t now_ns);
  void start_ramp(int64_t now_ns);
  Mode evaluate_mode(int64_t now_ns) const;
  ModeContext recent_context(int64_t now_ns) const;
  ModeContext mode_context(int64_t now_ns) const;
  void count(Kind k) { ++counters_[static_cast<size_t>(k)]; }
  void reject(Kind k, std::string why, int64_t now_ns);
  uint8_t compute_code(int64_t now_ns) const;
  bool walk_allowed(int64_t now_ns) const;

  SafetyFilterConfig cfg_;
  std::string robot_;
  std::vector<std::string> names_;
  std::vector<JointLimits> limits_;
  std::vector<double> safe_q_;
  std::string safe_name_;
  size_t n_ = 0;
  double period_s_ = 0.01;
  int64_t hold_ns_ = 0, safe_ns_ = 0, state_timeout_ns_ = 0, ramp_ns_ = 0, startup_ns_ = 0;
  int64_t start_ns_ = 0;
  void started(int64_t now_ns) {
    if (start_ns_ == 0) start_ns_ = now_ns;
  }

  // the stages
  TargetCheck check_;
  JumpDetector jump_;
  Smoother smoother_;
  WalkLimiter walk_;

  // targets
  Rejection rejection_;          // scratch of the newest refused target
  std::vector<double> restart_;  // where a restarted stream's untargeted joints are
  int64_t last_ref_ns_ = 0;      // last well-formed target (monotonic)
  std::vector<double> goal_q_;   // joints not targeted keep this
  int64_t last_target_ns_ = 0;   // last accepted target (monotonic)
  int64_t newest_source_stamp_ = 0;
  bool gate_hold_ = false;
  std::string gate_reason_;

  // robot state
  std::vector<std::string> state_names_;
  std::vector<size_t> state_idx_;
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
  // The last limit, as figures: the command path records it without formatting (no allocation per
  // command); reason() writes the text.
  enum class LimitNote : uint8_t { none, kalman_bounded, position, velocity, acceleration, braked };
  LimitNote limit_note_ = LimitNote::none;
  size_t limit_joint_ = 0;
  mutable std::string limit_reason_;  // rendered by mode_context()
  std::string reject_reason_;
};

}  // namespace mimic::safety_filter
