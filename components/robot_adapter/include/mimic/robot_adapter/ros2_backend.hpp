#pragma once
// The ros2 backend: a real (or simulated) ROS 2 robot run by ros2_control, driven over DDS with
// ROS 2's names, types and QoS, no ROS installation (docs/ros2.md). mimic's safety filter and the
// adapter's own limits stay in front of it; this backend only carries the setpoints.
//
//   commands  interface forward_command: std_msgs/Float64MultiArray on /<ns>/<controller>/commands
//             (forward_command_controller: one position per controller joint, its order);
//             interface joint_trajectory: trajectory_msgs/JointTrajectory on
//             /<ns>/<controller>/joint_trajectory, one point, time_from_start one command period
//             (joint_trajectory_controller). ROS 2 default QoS (reliable, keep last 10).
//   state     sensor_msgs/JointState on /<ns>/joint_states (joint_state_broadcaster), read best
//             effort (matches reliable and best-effort writers); any order, unknown joints ignored.
//   base      geometry_msgs/Twist on cmd_vel_topic when one is set (a mobile base's controller).
//
// activate() waits (start_timeout_s) for a state that has every commanded joint and starts from
// it: the robot is never commanded toward a posture it is not in. fault() is set while the state
// is older than state_timeout_s or nothing subscribes to the command topic (the controller is not
// loaded, or vanished); no command is sent then and the adapter holds at the measured position.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/dds.hpp"
#include "mimic/robot_adapter/backend.hpp"
#include "mimic/ros2/joint_map.hpp"
#include "mimic/ros2/msgs.hpp"

namespace mimic::robot_adapter {

struct Ros2BackendOptions {
  std::string ros_namespace;  // "" = the root namespace
  std::string controller = "forward_position_controller";
  std::string interface = "forward_command";        // forward_command | joint_trajectory
  std::vector<std::string> controller_joints;       // ROS 2 names, the controller's order
  std::map<std::string, std::string> joint_names;   // profile name -> ROS 2 name
  std::string joint_states_topic = "joint_states";  // relative to the namespace
  std::string cmd_vel_topic;                        // "" = the base is not commanded
  double state_timeout_s = 0.25;
  double start_timeout_s = 10;
  double time_from_start_s = 0;  // joint_trajectory: 0 = the command period
};

class Ros2Backend final : public Backend {
 public:
  Ros2Backend(Ros2BackendOptions o, dds::Participant& participant);
  const char* name() const override { return "ros2"; }
  void configure(const robot_model::RobotProfile& profile) override;
  void activate(const std::vector<double>& q0) override;
  void write_command(const BackendCommand& cmd) override;
  void advance(double dt_s) override;
  const BackendState& read_state() const override { return state_; }
  void deactivate() override;
  std::string fault() const override { return fault_; }
  std::vector<std::pair<std::string, uint64_t>> counters() const override;

  // The DDS topics in use (for the start-up log and the docs).
  const std::string& command_topic() const { return command_topic_; }
  const std::string& state_topic() const { return state_topic_; }

 private:
  void take_state(int64_t now_ns);
  void update_fault(int64_t now_ns);
  void send(double dt_s);
  std::pair<size_t, int64_t> oldest_joint() const;

  Ros2BackendOptions opt_;
  dds::Participant& participant_;
  std::vector<std::string> profile_names_;
  std::optional<ros2::JointMap> map_;
  std::vector<size_t> order_;  // controller joint k -> profile index
  std::vector<bool> commanded_, in_msg_;
  std::vector<int64_t> last_seen_ns_;  // monotonic receipt of each joint's last position (0: never)
  std::string command_topic_, state_topic_;
  std::unique_ptr<dds::Writer<ros2::Float64MultiArray>> forward_out_;
  std::unique_ptr<dds::Writer<ros2::JointTrajectory>> trajectory_out_;
  std::unique_ptr<dds::Writer<ros2::Twist>> twist_out_;
  std::unique_ptr<dds::Reader<ros2::JointState>> state_in_;
  ros2::Float64MultiArray forward_msg_;
  ros2::JointTrajectory trajectory_msg_;
  ros2::Twist twist_msg_;
  BackendCommand cmd_;
  BackendState state_;
  bool active_ = false;
  int64_t activate_ns_ = 0;
  std::string fault_;
  uint64_t states_ = 0, states_partial_ = 0, states_invalid_ = 0, unknown_names_ = 0;
  uint64_t sent_ = 0, withheld_ = 0, faults_ = 0;
};

}  // namespace mimic::robot_adapter
