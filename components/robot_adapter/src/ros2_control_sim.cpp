// ros2_control_sim: a simulated ROS 2 robot as ros2_control presents one, for the robot adapter's
// ros2 backend when no ROS 2 robot is at hand (docs/ros2.md). No ROS installation: ROS 2's topic
// names, type names, layouts and QoS through mimic's DDS facade, the same as a ROS 2 robot's.
//
//   joint_state_broadcaster    sensor_msgs/JointState on /<ns>/joint_states at rate_hz, its own
//                              joint order (joint_state_order) plus extra_joints mimic does not
//                              know
//   forward_command_controller std_msgs/Float64MultiArray on /<ns>/<controller>/commands, one
//                              position per controller joint in its order; a wrong size or a
//                              non-finite value is refused (counted), as the controller does
//   joint_trajectory_controller (interface joint_trajectory) trajectory_msgs/JointTrajectory on
//                              /<ns>/<controller>/joint_trajectory: the last point's positions
//   hardware                   the robot profile's joints as first-order lags with its velocity
//                              and position limits (the adapter's kinematic backend)
//
// Fault injection for tests and drills: stop_state_after_s (the broadcaster goes silent),
// unload_controller_after_s (the controller is unloaded: its subscription goes away).
#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/robot_adapter/kinematic_backend.hpp"
#include "mimic/robot_model/profile.hpp"
#include "mimic/ros2/msgs.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::robot_adapter {
namespace {

struct SimConfig {
  std::string robot = "nao_v5";
  std::string ros_namespace;
  std::string controller = "forward_position_controller";
  std::string interface = "forward_command";
  std::vector<std::string> controller_joints;
  std::string joint_state_order = "sorted";
  std::vector<std::string> extra_joints{"sim_base_wheel_joint"};
  std::string state_reliability = "reliable";
  double rate_hz = 100;
  double time_constant_s = 0.03;
  double stop_state_after_s = 0;
  double unload_controller_after_s = 0;
  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot profile id (robots/<id>/): joints, limits, start posture",
      config::OneOf{{"nao_v5", "head_2dof", "bimanual"}});
    v("namespace", ros_namespace, "ROS 2 namespace (\"\" = the root)");
    v("controller", controller, "the controller's name (its command topic is under it)");
    v("interface", interface,
      "forward_command (Float64MultiArray on <controller>/commands) | joint_trajectory "
      "(JointTrajectory on <controller>/joint_trajectory)",
      config::OneOf{{"forward_command", "joint_trajectory"}});
    v("controller_joints", controller_joints,
      "the controller's joints in its order (its `joints` parameter; empty = the profile's joints "
      "in "
      "the profile's order)");
    v("joint_state_order", joint_state_order,
      "order of /joint_states: sorted (by name) | profile | reversed",
      config::OneOf{{"sorted", "profile", "reversed"}});
    v("extra_joints", extra_joints,
      "joints reported in /joint_states that the profile does not have (position 0)");
    v("state_reliability", state_reliability,
      "QoS of /joint_states: reliable (ROS 2's default) | best_effort",
      config::OneOf{{"reliable", "best_effort"}});
    v("rate_hz", rate_hz, "controller manager update rate = /joint_states rate",
      config::Range{1, 1000});
    v("time_constant_s", time_constant_s, "each joint follows its command with this lag",
      config::Range{0, 5});
    v("stop_state_after_s", stop_state_after_s,
      "fault injection: /joint_states stops after this long (0 = never)", config::Range{0, 1e6});
    v("unload_controller_after_s", unload_controller_after_s,
      "fault injection: the controller is unloaded after this long (0 = never)",
      config::Range{0, 1e6});
  }
};

class Ros2ControlSimNode {
 public:
  static constexpr const char* kName = "ros2_control_sim";
  static constexpr const char* kDescription =
      "ros2_control_sim: a simulated ros2_control robot on ROS 2's DDS topics (joint_states, a "
      "forward_command or joint_trajectory controller), for the robot adapter's ros2 backend "
      "(docs/ros2.md).";
  using Config = SimConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    auto p = robot_model::RobotProfile::load_by_id(cfg.robot);
    if (!p) throw StartError("robot profile: " + p.error().message);
    profile_.emplace(std::move(*p));
    const auto names = profile_->joint_names();
    // the controller's order (its `joints` parameter)
    if (cfg.controller_joints.empty()) {
      controller_names_ = names;
    } else {
      controller_names_ = cfg.controller_joints;
    }
    for (const auto& n : controller_names_) {
      const auto i = profile_->index(n);
      if (!i)
        throw config::ConfigError("controller_joints: '" + n + "' is not a joint of " + cfg.robot);
      controller_index_.push_back(*i);
    }
    // the broadcaster's order
    std::vector<size_t> order(names.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    if (cfg.joint_state_order == "sorted") {
      std::sort(order.begin(), order.end(),
                [&](size_t a, size_t b) { return names[a] < names[b]; });
    } else if (cfg.joint_state_order == "reversed") {
      std::reverse(order.begin(), order.end());
    }
    state_index_ = order;
    std::vector<std::string> state_names;
    for (size_t i : order) state_names.push_back(names[i]);
    for (const auto& x : cfg.extra_joints) state_names.push_back(x);
    state_msg_.name(state_names);

    auto& dp = ctx.participant();
    auto topic = [&](const std::string& t) {
      auto d = ros2::dds_topic(t, cfg.ros_namespace);
      if (!d) throw config::ConfigError(d.error().message);
      return *d;
    };
    dds::Qos state_qos = dds::Qos::ros2_default();
    if (cfg.state_reliability == "best_effort")
      state_qos.reliability = dds::Qos::Reliability::best_effort;
    state_out_ = dp.writer<ros2::JointState>(topic("joint_states"), state_qos);
    command_topic_ = topic(
        cfg.controller + (cfg.interface == "joint_trajectory" ? "/joint_trajectory" : "/commands"));
    load_controller(ctx);

    KinematicOptions ko;
    ko.time_constant_s = cfg.time_constant_s;
    hardware_.emplace(ko);
    hardware_->configure(*profile_);
    ticker_ = std::make_unique<Ticker>(seconds_to_ns(1.0 / cfg.rate_hz));
    log().info("ros2_control_sim: {} ({} joints), {} on {}, joint_states on {} ({})", cfg.robot,
               names.size(), cfg.controller, command_topic_, state_out_->topic(),
               cfg.state_reliability);
  }

  void activate(Context& ctx) {
    const auto q0 = profile_->posture();
    if (!q0) throw StartError(q0.error().message);
    hardware_->activate(*q0);
    setpoint_ = *q0;
    start_ns_ = mono_now_ns();
    ticker_->start(start_ns_);
    ctx.set_status(msg::STATUS_OK);
  }

  StepResult step(Context& ctx) {
    if (!ticker_->wait()) return StepResult::running;
    const int64_t now = mono_now_ns();
    const double since = ns_to_seconds(now - start_ns_);
    if (cfg_.unload_controller_after_s > 0 && since > cfg_.unload_controller_after_s &&
        (forward_in_ || trajectory_in_)) {
      forward_in_.reset();
      trajectory_in_.reset();
      log().warn("controller '{}' unloaded (fault injection)", cfg_.controller);
    }
    take_commands();
    const double dt =
        last_ns_ == 0 ? ns_to_seconds(ticker_->period_ns()) : ns_to_seconds(now - last_ns_);
    last_ns_ = now;
    BackendCommand c;
    c.positions = setpoint_;
    hardware_->write_command(c);
    hardware_->advance(std::clamp(dt, 1e-4, 1.0));
    if (cfg_.stop_state_after_s == 0 || since < cfg_.stop_state_after_s) publish_state();
    ctx.set_counter("commands", commands_);
    ctx.set_counter("commands_rejected", rejected_);
    ctx.set_counter("joint_states", states_);
    ctx.set_counter("controller_loaded", (forward_in_ || trajectory_in_) ? 1 : 0);
    return StepResult::running;
  }

  void deactivate(Context&) {}

 private:
  void load_controller(Context& ctx) {
    if (cfg_.interface == "joint_trajectory")
      trajectory_in_ =
          ctx.participant().reader<ros2::JointTrajectory>(command_topic_, dds::Qos::ros2_default());
    else
      forward_in_ = ctx.participant().reader<ros2::Float64MultiArray>(command_topic_,
                                                                      dds::Qos::ros2_default());
  }

  bool accept(const std::vector<double>& values, const std::vector<size_t>& index) {
    if (values.size() != index.size()) return false;
    for (double v : values)
      if (!std::isfinite(v)) return false;
    for (size_t k = 0; k < index.size(); ++k) setpoint_[index[k]] = values[k];
    return true;
  }

  void take_commands() {
    if (forward_in_) {
      ros2::Float64MultiArray m;
      while (forward_in_->take_next(m)) {
        ++commands_;
        if (!accept(m.data(), controller_index_)) {
          ++rejected_;
          log().warn("command refused: {} values for {} joints (or not finite)", m.data().size(),
                     controller_index_.size());
        }
      }
    }
    if (trajectory_in_) {
      ros2::JointTrajectory m;
      while (trajectory_in_->take_next(m)) {
        ++commands_;
        std::vector<size_t> index;
        bool ok = !m.points().empty();
        for (const auto& n : m.joint_names()) {
          const auto i = profile_->index(n);
          if (!i)
            ok = false;
          else
            index.push_back(*i);
        }
        if (!ok || !accept(m.points().back().positions(), index)) ++rejected_;
      }
    }
  }

  void publish_state() {
    const auto& s = hardware_->read_state();
    const size_t n = state_index_.size(), extra = cfg_.extra_joints.size();
    auto& pos = state_msg_.position();
    auto& vel = state_msg_.velocity();
    auto& eff = state_msg_.effort();
    pos.assign(n + extra, 0.0);
    vel.assign(n + extra, 0.0);
    eff.assign(n + extra, 0.0);
    for (size_t k = 0; k < n; ++k) {
      pos[k] = s.positions[state_index_[k]];
      vel[k] = s.velocities[state_index_[k]];
      eff[k] = s.efforts[state_index_[k]];
    }
    state_msg_.header().stamp(ros2::to_time(wall_now_ns()));
    state_out_->write(state_msg_);
    ++states_;
  }

  Config cfg_;
  std::optional<robot_model::RobotProfile> profile_;
  std::optional<KinematicBackend> hardware_;
  std::unique_ptr<Ticker> ticker_;
  std::vector<std::string> controller_names_;
  std::vector<size_t> controller_index_, state_index_;
  std::string command_topic_;
  std::unique_ptr<dds::Writer<ros2::JointState>> state_out_;
  std::unique_ptr<dds::Reader<ros2::Float64MultiArray>> forward_in_;
  std::unique_ptr<dds::Reader<ros2::JointTrajectory>> trajectory_in_;
  ros2::JointState state_msg_;
  std::vector<double> setpoint_;
  int64_t start_ns_ = 0, last_ns_ = 0;
  uint64_t commands_ = 0, rejected_ = 0, states_ = 0;
};

}  // namespace
}  // namespace mimic::robot_adapter

int main(int argc, char** argv) {
  return mimic::run<mimic::robot_adapter::Ros2ControlSimNode>(argc, argv);
}
