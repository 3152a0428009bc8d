#pragma once
// The adapter's command logic, independent of DDS and of the backend: which setpoint the robot
// gets every control cycle. Inputs are the DDS messages, outputs a BackendCommand.
//
// - joint_command: checked (robot id, joint names, sizes, finite values); a bad one is ignored
//   and the robot keeps its previous goal. A good one is clipped into the position limits again.
// - every cycle the setpoint moves toward the goal within the profile's velocity limits
//   (x velocity_scale) and acceleration limits (x acceleration_scale), brakes so that it stops at
//   the goal without overshoot and inside the position limits (robot_model/motion_limits.hpp; the
//   command's velocities, when it has them, are the goal's velocity), and does not run further
//   than tracking_window_rad ahead of the measured position (it brakes instead). So a command that
//   did not come through the safety filter (any writer on robot/joint_command) still cannot move a
//   joint faster, or accelerate it harder, than its limits: the last line of defence.
// - late commands are dropped, not executed: a joint_command whose publish stamp (the wall time
//   of the safety filter step that computed it) is more than max_command_age_s old on receipt, or
//   has none, is refused and counted (rejected_late); only accepted commands keep the source
//   alive, so a stream of late commands ends in the lost-source hold. Needs the clocks of the
//   publishing and the robot machine synchronised (chrony / PTP) to well within the age.
// - lost command source: no valid joint_command for command_timeout_s after one arrived -> hold
//   the last setpoint until commands return (they are then followed again, velocity-limited).
// - posture_request: a profile posture reached at limited velocity (blend_time_s spreads it),
//   honoured only while no command source is active; refused (counted) otherwise.
// - walk_command: base velocity, clipped to the configured maxima, zeroed when it goes stale.
// - e-stop (mimic/core/estop.hpp): engage latches: hold the measured position, zero the walk,
//   ignore joint commands and postures until a reset; a reset does not restart: commands, postures
//   and walking need an enable, as they do after start (the adapter starts disabled, and latched if
//   its persisted state says so). Works with no safety filter running.
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/estop.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_adapter/backend.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::robot_adapter {

struct LogicOptions {
  double command_timeout_s = 0.2;
  double max_command_age_s = 0.1;  // 0 = accept commands of any age (replaying old recordings)
  double startup_hold_s = 1.0;     // joint commands are ignored this long after reset(), so that a
                                   // latched e-stop (transient local) arrives before any motion
  double velocity_scale = 1.0;
  double acceleration_scale = 1.0;
  double tracking_window_rad = 0.35;  // the setpoint brakes instead of running further ahead of the
                                      // measured position than this
  double walk_timeout_s = 0.2;
  double max_forward_mps = 0.3;
  double max_side_mps = 0.2;
  double max_turn_radps = 1.0;
};

struct LogicCounters {
  uint64_t commands = 0;            // joint_command samples received
  uint64_t applied = 0;             // accepted as the new goal
  uint64_t rejected_robot = 0;      // wrong robot id
  uint64_t rejected_names = 0;      // joint names are not the profile's
  uint64_t rejected_size = 0;       // positions (or velocities) of the wrong length
  uint64_t rejected_nonfinite = 0;  // NaN / inf in positions or velocities
  uint64_t rejected_late = 0;       // publish stamp older than max_command_age_s, or none
  uint64_t ignored_estop = 0;       // valid but ignored: e-stop latched
  uint64_t ignored_disabled = 0;    // valid but ignored: not enabled (start, after a reset)
  uint64_t ignored_startup = 0;     // valid but ignored: within startup_hold_s of the start
  uint64_t position_clips = 0;      // commands with a position outside the limits (clipped)
  uint64_t velocity_clips = 0;      // cycles in which a commanded move was slowed to v_max
  uint64_t acceleration_clips = 0;  // cycles in which a commanded move was limited to a_max
  uint64_t tracking_clips = 0;    // cycles in which the setpoint braked: too far ahead of the robot
  uint64_t source_lost = 0;       // times the command source was lost
  uint64_t postures = 0;          // posture moves started
  uint64_t postures_refused = 0;  // refused: a command source is active, e-stop, not enabled
  uint64_t postures_rejected = 0;  // unknown posture or wrong robot
  uint64_t walk_commands = 0;
  uint64_t walk_rejected = 0;  // wrong robot or non-finite
  uint64_t walk_clips = 0;     // clipped to the configured maxima
  uint64_t walk_timeouts = 0;  // a moving base stopped because walk commands stopped
  uint64_t estops = 0;         // engage messages
  uint64_t estop_resets = 0;   // resets that cleared the latch
  uint64_t robot_holds = 0;    // cycles held because the robot could not be commanded
};

enum class Goal { neutral, command, hold, posture, estop };

class AdapterLogic {
 public:
  AdapterLogic(const robot_model::RobotProfile& profile, LogicOptions options);

  // At activate: setpoint = goal = the measured start posture; commands are accepted from
  // now_ns + startup_hold_s on.
  // start_wall_ns: resets and enables published before it are history (ignored).
  void reset(const std::vector<double>& q_measured, int64_t now_ns = 0, int64_t start_wall_ns = 0);
  // The persisted e-stop latch, at start.
  void restore_estop(bool latched, std::string source, std::string reason);

  // now_ns: monotonic receipt time; wall_now_ns: wall-clock receipt time (the age check)
  void on_joint_command(const msg::JointCommand& c, int64_t now_ns, int64_t wall_now_ns);
  void on_walk_command(const msg::WalkCommand& w, int64_t now_ns);
  void on_posture_request(const msg::PostureRequest& p, int64_t now_ns);
  EStopLatch::Change on_estop(const msg::EStop& e, const std::vector<double>& q_measured);
  // The robot cannot be commanded (Backend::fault(): its link is down): the setpoint and the goal
  // are where it is, the walk is zero, not latched. Called every cycle while the fault lasts; the
  // commands that arrive meanwhile are followed again, velocity-limited, from there once it ends.
  void hold_position(const std::vector<double>& q_measured);

  // One control cycle of dt_s (the time since the previous one): the setpoints for the backend.
  // q_measured (the robot's positions now) bounds how far the setpoint may run ahead; without it
  // (empty) only the velocity, acceleration and position limits apply.
  const BackendCommand& tick(int64_t now_ns, double dt_s,
                             const std::vector<double>& q_measured = {});

  const LogicCounters& counters() const { return c_; }
  bool estopped() const { return latch_.latched(); }
  bool enabled() const { return latch_.enabled(); }
  const EStopLatch& estop() const { return latch_; }
  std::string estop_reason() const;
  bool source_lost() const { return lost_; }
  bool source_active(int64_t now_ns) const;  // a valid joint_command within command_timeout_s
  Goal goal_kind() const { return goal_kind_; }
  int64_t applied_source_stamp_ns() const { return applied_stamp_ns_; }
  const std::vector<double>& goal() const { return goal_; }
  const std::vector<double>& setpoint() const { return cmd_.positions; }
  const std::string& last_rejection() const { return last_rejection_; }
  const std::string& posture_name() const { return posture_name_; }

 private:
  bool map_names(const std::vector<std::string>& names);
  const robot_model::RobotProfile& profile_;
  LogicOptions opt_;
  size_t n_;
  std::vector<double> vmax_, amax_;
  std::vector<double> vel_;       // the setpoint's velocity (its last step / dt)
  std::vector<double> goal_vel_;  // the goal's velocity: the command's velocities, else 0
  double dt_prev_ = 0.01;         // the previous cycle's dt
  LogicCounters c_;
  BackendCommand cmd_;
  std::vector<double> goal_, posture_speed_;
  Goal goal_kind_ = Goal::neutral;
  bool have_source_ = false, lost_ = false;
  EStopLatch latch_;
  int64_t last_valid_ns_ = 0, last_walk_ns_ = 0;
  int64_t applied_stamp_ns_ = 0;
  int64_t accept_after_ns_ = 0;
  bool hold_pending_ = false;
  BaseVelocity walk_;
  std::string last_rejection_, posture_name_;
  std::vector<std::string> cached_names_;
  std::vector<size_t> cached_map_;  // message index -> profile index
  bool cached_ok_ = false;
};

}  // namespace mimic::robot_adapter
