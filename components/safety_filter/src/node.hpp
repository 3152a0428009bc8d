#pragma once
// safety_filter: between the retargeter's targets and the robot's commands (docs/safety.md).
//   in:  robot/joint_target, robot/walk_target, robot/joint_state, operator/gamepad
//   (sensor_stream),
//        safety/estop (event_latched)
//   out: robot/joint_command, robot/walk_command (sensor_stream), safety/status (state_latched)
#include <memory>
#include <optional>

#include "mimic/core/runtime.hpp"
#include "mimic/core/step_driver.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_model/profile.hpp"
#include "mimic/safety_filter/config.hpp"
#include "mimic/safety_filter/filter.hpp"

namespace mimic::safety_filter {

class SafetyFilterNode {
 public:
  static constexpr const char* kName = "safety_filter";
  static constexpr const char* kDescription =
      "safety_filter: joint targets -> limited, filtered joint commands; walking limits; e-stop, "
      "deadman, "
      "stale-input watchdog and safety status (docs/safety.md).";
  using Config = SafetyFilterConfig;

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  int64_t work(Context& ctx);  // one step (on the node thread or a DDS delivery thread)
  void drain(Context& ctx, int64_t now, bool& command_now, bool& walk_now);
  void publish_command(const Command& c, int64_t stamp_wall_ns);
  void publish_walk(const WalkOutput& w);
  void publish_status(int64_t now);
  void report(Context& ctx, int64_t now, bool force);
  void log_rejection(Verdict v);
  void on_estop_message(Context& ctx, int64_t now, bool& command_now, bool& walk_now);
  void persist(Context& ctx);

  Config cfg_;
  std::unique_ptr<robot_model::RobotProfile> profile_;
  std::unique_ptr<SafetyFilter> filter_;
  std::optional<EStopStore> store_;
  bool persist_failed_ = false;
  // Runs the step when a target, e-stop, gamepad or walk target arrives (cfg.step_thread) and at
  // the command and status deadlines.
  StepDriver driver_;
  int64_t period_ns_ = 10'000'000;
  int64_t status_period_ns_ = 100'000'000;

  std::unique_ptr<dds::Reader<msg::JointTarget>> target_in_;
  std::unique_ptr<dds::Reader<msg::WalkCommand>> walk_in_;
  std::unique_ptr<dds::Reader<msg::JointState>> state_in_;
  std::unique_ptr<dds::Reader<msg::EStop>> estop_in_;
  std::unique_ptr<dds::Reader<msg::GamepadState>> gamepad_in_;
  std::unique_ptr<dds::Writer<msg::JointCommand>> command_out_;
  std::unique_ptr<dds::Writer<msg::WalkCommand>> walk_out_;
  std::unique_ptr<dds::Writer<msg::SafetyStatus>> status_out_;

  msg::JointTarget target_;
  msg::JointState state_;
  msg::EStop estop_;
  msg::GamepadState pad_;
  msg::WalkCommand walk_target_;
  msg::JointCommand command_msg_;
  msg::WalkCommand walk_msg_;
  msg::SafetyStatus status_msg_;

  int64_t start_wall_ns_ = 0;
  int64_t last_command_ns_ = 0;
  int64_t last_walk_ns_ = 0;
  int64_t next_status_ns_ = 0;
  int64_t next_report_ns_ = 0;
  int last_code_ = -1;
  Mode last_mode_ = Mode::waiting_robot;
  uint64_t targets_received_ = 0, targets_accepted_ = 0, states_received_ = 0,
           commands_published_ = 0, walks_published_ = 0, statuses_published_ = 0,
           estops_received_ = 0, gamepads_received_ = 0;
};

}  // namespace mimic::safety_filter
