#include "mimic/robot_adapter/ros2_backend.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::robot_adapter {
namespace {

std::string topic_or_throw(const std::string& topic, const std::string& ns) {
  auto t = ros2::dds_topic(topic, ns);
  if (!t) throw std::invalid_argument(t.error().message);
  return *t;
}

}  // namespace

Ros2Backend::Ros2Backend(Ros2BackendOptions o, dds::Participant& participant)
    : opt_(std::move(o)), participant_(participant) {}

void Ros2Backend::configure(const robot_model::RobotProfile& profile) {
  profile_names_ = profile.joint_names();
  auto map = ros2::JointMap::create(profile_names_, opt_.joint_names);
  if (!map) throw std::invalid_argument(map.error().message);
  map_.emplace(std::move(*map));
  auto order = map_->command_order(opt_.controller_joints);
  if (!order) throw std::invalid_argument(order.error().message);
  order_ = std::move(*order);
  const size_t n = profile_names_.size();
  commanded_.assign(n, false);
  for (size_t i : order_) commanded_[i] = true;
  in_msg_.assign(n, false);
  last_seen_ns_.assign(n, 0);
  state_.positions.assign(n, 0.0);
  state_.velocities.assign(n, 0.0);
  state_.efforts.assign(n, 0.0);
  cmd_.positions.assign(n, 0.0);

  std::vector<std::string> controller_names;
  for (size_t i : order_) controller_names.push_back(map_->ros_names()[i]);
  state_topic_ = topic_or_throw(opt_.joint_states_topic, opt_.ros_namespace);
  // the state: best effort matches a reliable or a best-effort joint_state_broadcaster
  state_in_ = participant_.reader<ros2::JointState>(state_topic_, dds::Qos::ros2_sensor_data());
  if (opt_.interface == "joint_trajectory") {
    command_topic_ = topic_or_throw(opt_.controller + "/joint_trajectory", opt_.ros_namespace);
    trajectory_out_ =
        participant_.writer<ros2::JointTrajectory>(command_topic_, dds::Qos::ros2_default());
    trajectory_msg_.joint_names(controller_names);
    trajectory_msg_.points().resize(1);
  } else if (opt_.interface == "forward_command") {
    command_topic_ = topic_or_throw(opt_.controller + "/commands", opt_.ros_namespace);
    forward_out_ =
        participant_.writer<ros2::Float64MultiArray>(command_topic_, dds::Qos::ros2_default());
    ros2::MultiArrayDimension dim;
    dim.label("joints");
    dim.size(static_cast<uint32_t>(order_.size()));
    dim.stride(static_cast<uint32_t>(order_.size()));
    forward_msg_.layout().dim({dim});
    forward_msg_.data().assign(order_.size(), 0.0);
  } else {
    throw std::invalid_argument("ros2.interface: '" + opt_.interface +
                                "' is not forward_command or joint_trajectory");
  }
  if (!opt_.cmd_vel_topic.empty()) {
    twist_out_ = participant_.writer<ros2::Twist>(
        topic_or_throw(opt_.cmd_vel_topic, opt_.ros_namespace), dds::Qos::ros2_default());
  }
}

void Ros2Backend::take_state(int64_t now_ns) {
  ros2::JointState m;
  while (state_in_->take_next(m)) {
    ++states_;
    std::fill(in_msg_.begin(), in_msg_.end(), false);
    const auto u = map_->apply(m, state_.positions, state_.velocities, state_.efforts, in_msg_);
    if (!u.valid) {
      ++states_invalid_;
      continue;
    }
    unknown_names_ += u.unknown;
    bool partial = false;
    for (size_t i = 0; i < in_msg_.size(); ++i) {
      if (in_msg_[i]) {
        last_seen_ns_[i] = now_ns;
      } else if (commanded_[i]) {
        partial = true;
      }
    }
    if (partial) ++states_partial_;
  }
}

// The commanded joint whose position is oldest, and since when (0: one never reported).
std::pair<size_t, int64_t> Ros2Backend::oldest_joint() const {
  size_t oldest = order_.empty() ? 0 : order_[0];
  for (size_t i : order_)
    if (last_seen_ns_[i] < last_seen_ns_[oldest]) oldest = i;
  return {oldest, order_.empty() ? 0 : last_seen_ns_[oldest]};
}

void Ros2Backend::activate(const std::vector<double>& q0) {
  if (q0.size() != profile_names_.size())
    throw std::invalid_argument("activate: wrong joint count");
  // joints the robot never reports keep the profile's start posture
  for (size_t i = 0; i < q0.size(); ++i) state_.positions[i] = q0[i];
  std::fill(last_seen_ns_.begin(), last_seen_ns_.end(), 0);
  const int64_t deadline = mono_now_ns() + seconds_to_ns(opt_.start_timeout_s);
  while (oldest_joint().second == 0) {
    const int64_t now = mono_now_ns();
    if (now >= deadline) break;
    state_in_->wait(std::chrono::nanoseconds(std::min<int64_t>(deadline - now, 100'000'000)));
    take_state(mono_now_ns());
  }
  if (oldest_joint().second == 0) {
    std::vector<std::string> missing;
    for (size_t i : order_)
      if (last_seen_ns_[i] == 0) missing.push_back(map_->ros_names()[i]);
    throw std::runtime_error(fmt::format(
        "no joint state with every commanded joint on {} (ROS 2 {}) within {:g} s ({} writer(s) "
        "matched; missing: {}): is the robot's joint_state_broadcaster running, in this ROS "
        "namespace and DDS domain?",
        state_topic_, *ros2::ros_topic(state_topic_), opt_.start_timeout_s,
        state_in_->matched_writers(), fmt::join(missing, " ")));
  }
  std::vector<std::string> never;
  for (size_t i = 0; i < last_seen_ns_.size(); ++i)
    if (last_seen_ns_[i] == 0) never.push_back(profile_names_[i]);
  if (!never.empty())
    log().warn(
        "ros2: the robot reports no state for {} (held at the start posture, never commanded)",
        fmt::join(never, " "));
  cmd_.positions = state_.positions;
  state_.time_s = 0;
  activate_ns_ = mono_now_ns();
  active_ = true;
  update_fault(activate_ns_);
}

void Ros2Backend::write_command(const BackendCommand& cmd) {
  if (cmd.positions.size() != profile_names_.size())
    throw std::invalid_argument("write_command: wrong joint count");
  for (double q : cmd.positions) {
    if (!std::isfinite(q)) throw std::invalid_argument("write_command: non-finite setpoint");
  }
  cmd_ = cmd;
}

void Ros2Backend::update_fault(int64_t now_ns) {
  std::string f;
  const auto [joint, seen_ns] = oldest_joint();
  if (seen_ns == 0 || now_ns - seen_ns > seconds_to_ns(opt_.state_timeout_s)) {
    f = fmt::format("robot state stale: no position of {} on {} for more than {:g} s",
                    map_->ros_names()[joint], state_topic_, opt_.state_timeout_s);
  } else if ((forward_out_ ? forward_out_->matched_readers()
                           : trajectory_out_->matched_readers()) == 0) {
    f = fmt::format("controller '{}' not reachable: nothing subscribes to {}", opt_.controller,
                    command_topic_);
  }
  if (f.empty() != fault_.empty()) {
    if (f.empty()) {
      log().warn("ros2: robot link back ({} and {}); following commands again", state_topic_,
                 command_topic_);
    } else {
      ++faults_;
      log().warn("ros2: {}: holding, sending no commands", f);
    }
  }
  fault_ = f;
}

void Ros2Backend::send(double dt_s) {
  if (forward_out_) {
    for (size_t k = 0; k < order_.size(); ++k) forward_msg_.data()[k] = cmd_.positions[order_[k]];
    forward_out_->write(forward_msg_);
  } else {
    auto& p = trajectory_msg_.points()[0];
    p.positions().resize(order_.size());
    for (size_t k = 0; k < order_.size(); ++k) p.positions()[k] = cmd_.positions[order_[k]];
    const double t = opt_.time_from_start_s > 0 ? opt_.time_from_start_s : dt_s;
    p.time_from_start(ros2::to_duration(seconds_to_ns(t)));
    // stamp 0: "start now" for joint_trajectory_controller
    trajectory_out_->write(trajectory_msg_);
  }
  if (twist_out_) {
    twist_msg_.linear().x(cmd_.base.forward_mps);
    twist_msg_.linear().y(cmd_.base.side_mps);
    twist_msg_.angular().z(cmd_.base.turn_radps);
    twist_out_->write(twist_msg_);
  }
  ++sent_;
}

void Ros2Backend::advance(double dt_s) {
  if (!active_) return;
  const int64_t now = mono_now_ns();
  take_state(now);
  update_fault(now);
  state_.time_s = ns_to_seconds(now - activate_ns_);
  if (!fault_.empty()) {
    ++withheld_;
    return;
  }
  send(dt_s);
}

void Ros2Backend::deactivate() {
  if (!active_) return;
  active_ = false;
  // hold where the robot is: one last command at the measured position, zero base velocity
  take_state(mono_now_ns());
  cmd_.positions = state_.positions;
  cmd_.base = {};
  if (fault_.empty()) send(0.1);
}

std::vector<std::pair<std::string, uint64_t>> Ros2Backend::counters() const {
  return {{"ros2_states", states_},
          {"ros2_states_partial", states_partial_},
          {"ros2_states_invalid", states_invalid_},
          {"ros2_unknown_joint_names", unknown_names_},
          {"ros2_commands_sent", sent_},
          {"ros2_commands_withheld", withheld_},
          {"ros2_link_faults", faults_},
          {"ros2_link_fault", fault_.empty() ? 0u : 1u}};
}

}  // namespace mimic::robot_adapter
