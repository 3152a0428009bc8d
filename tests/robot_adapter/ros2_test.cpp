// The robot adapter's ros2 backend as real processes over real DDS: robot_adapter drives
// ros2_control_sim (a simulated ros2_control robot: joint_state_broadcaster + a forward_command or
// joint_trajectory controller on ROS 2's topic names, type names and QoS, its own joint orders and
// a joint mimic does not know). Observed through the same interfaces users have: robot/joint_state
// and mimic/health of both processes, and the robot's own rt/<ns>/joint_states read as ROS 2's
// sensor_msgs/JointState. Commands in -> the ROS 2 robot follows (four vendor pairs, both
// controller interfaces); its state going silent or its controller unloaded -> the adapter holds,
// sends nothing, and says why; no robot or a bad joint list -> a start-up error that names the
// topic.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_model/profile.hpp"
#include "mimic/ros2/msgs.hpp"
#include "mimic/ros2/names.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::robot_adapter {
namespace {

using std::chrono::milliseconds;

struct Names {
  std::string mimic_ns, ros_ns;
};
Names unique_names() {
  static int n = 0;
  const std::string s = "ra2_" + std::to_string(getpid()) + "_" + std::to_string(++n);
  return {s, "/" + s};
}

robot_model::RobotProfile load(const std::string& id) {
  auto p = robot_model::RobotProfile::load_by_id(id);
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

// "[a,b,c]" for --set
std::string yaml_list(const std::vector<std::string>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s + "]";
}

struct Ros2Probe : test::HealthProbe {
  explicit Ros2Probe(const Names& n)
      : HealthProbe(test::domain_for(), n.mimic_ns, "fast", "probe"), names(n) {
    if (!ok()) throw std::runtime_error("probe participant");
    states = participant->reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
    commands =
        participant->writer<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
    estop = participant->writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    ros_states = participant->reader<ros2::JointState>(*ros2::dds_topic("joint_states", n.ros_ns),
                                                       dds::Qos::ros2_sensor_data());
  }
  std::unique_ptr<test::Process> start_sim(const std::string& vendor,
                                           std::vector<std::string> extra) const {
    extra.insert(extra.end(), {"--set", "namespace=" + names.ros_ns, "--set", "robot=nao_v5"});
    auto p = std::make_unique<test::Process>(args(ROS2_CONTROL_SIM_EXE, vendor, std::move(extra)));
    return p;
  }
  std::unique_ptr<test::Process> start_adapter(const std::string& vendor,
                                               std::vector<std::string> extra) const {
    extra.insert(extra.end(), {"--set", "backend=ros2", "--set", "ros2.namespace=" + names.ros_ns,
                               "--set", "robot=nao_v5", "--set", "startup_hold_s=0.2", "--set",
                               "camera_rate_hz=0", "--set", "speech.output=off"});
    return std::make_unique<test::Process>(args(ROBOT_ADAPTER_EXE, vendor, std::move(extra)));
  }
  std::optional<msg::Health> wait_node(const std::string& node,
                                       const std::function<bool(const msg::Health&)>& pred,
                                       milliseconds timeout,
                                       const std::function<void()>& tick = {}) {
    return wait_any_health([&](const msg::Health& h) { return h.node_name() == node && pred(h); },
                           timeout, tick, milliseconds(10));
  }
  bool enable() {
    if (!estop->wait_for_readers(1, milliseconds(20000))) return false;
    msg::EStop e;
    e.enable(true);
    e.source("ros2_test");
    estop->write(e);
    return wait_node(
               "robot_adapter",
               [](const msg::Health& h) { return test::counter_or(h, "enabled") == 1; },
               milliseconds(10000))
        .has_value();
  }
  void send(const robot_model::RobotProfile& p, const std::vector<double>& q) {
    msg::JointCommand c;
    c.robot(p.id());
    c.names(p.joint_names());
    c.positions(q);
    c.header().source_stamp_ns(wall_now_ns());
    commands->write(c);
  }
  Names names;
  std::unique_ptr<dds::Reader<msg::JointState>> states;
  std::unique_ptr<dds::Writer<msg::JointCommand>> commands;
  std::unique_ptr<dds::Writer<msg::EStop>> estop;
  std::unique_ptr<dds::Reader<ros2::JointState>> ros_states;
};

// A reachable target: the start posture with a few joints moved well inside their limits.
std::vector<double> target_of(const robot_model::RobotProfile& p) {
  auto q = *p.posture();
  for (const char* name : {"HeadYaw", "LShoulderPitch", "RElbowRoll", "LKneePitch"}) {
    const auto i = p.index(name);
    if (!i) throw std::runtime_error(std::string("no joint ") + name);
    const auto& j = p.joints()[*i];
    q[*i] = std::clamp(q[*i] + 0.25, j.lower_rad + 0.05, j.upper_rad - 0.05);
  }
  return q;
}

double max_error(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return a.size() == b.size() ? m : 1e9;
}

struct Case {
  const char* adapter;
  const char* sim;
  const char* interface;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.adapter << "->" << c.sim << " " << c.interface;
}

class FollowsTest : public testing::TestWithParam<Case> {};

TEST_P(FollowsTest, TheRos2RobotFollowsTheCommandsInItsOwnJointOrder) {
  const Case c = GetParam();
  const auto profile = load("nao_v5");
  // the controller's joints in an order of its own (reversed), told to both sides
  auto order = profile.joint_names();
  std::reverse(order.begin(), order.end());
  Ros2Probe probe(unique_names());
  auto sim = probe.start_sim(
      c.sim, {"--set", std::string("interface=") + c.interface, "--set",
              "controller_joints=" + yaml_list(order), "--set", "joint_state_order=sorted"});
  ASSERT_TRUE(sim->started());
  auto adapter =
      probe.start_adapter(c.adapter, {"--set", std::string("ros2.interface=") + c.interface,
                                      "--set", "ros2.controller_joints=" + yaml_list(order)});
  ASSERT_TRUE(adapter->started());
  ASSERT_TRUE(probe.enable()) << adapter->output();

  const auto target = target_of(profile);
  // the adapter's robot/joint_state (from the ROS 2 robot's state) reaches the target
  const auto reached = probe.HealthProbe::wait_sample<msg::JointState>(
      *probe.states,
      [&](const msg::JointState& s) {
        return s.names() == profile.joint_names() && max_error(s.positions(), target) < 0.01;
      },
      milliseconds(20000), [&] { probe.send(profile, target); });
  ASSERT_TRUE(reached.has_value()) << "robot/joint_state never reached the target\n"
                                   << adapter->output();
  // and so does the robot's own ROS 2 state, read by name (sorted order, an extra joint)
  const auto ros = probe.HealthProbe::wait_sample<ros2::JointState>(
      *probe.ros_states,
      [&](const ros2::JointState& s) {
        if (s.name().size() != profile.joint_names().size() + 1) return false;
        for (size_t k = 0; k < s.name().size(); ++k) {
          const auto i = profile.index(s.name()[k]);
          if (!i) continue;  // the extra joint
          if (std::abs(s.position()[k] - target[*i]) > 0.01) return false;
        }
        return std::is_sorted(s.name().begin(), s.name().end() - 1);
      },
      milliseconds(5000), [&] { probe.send(profile, target); });
  EXPECT_TRUE(ros.has_value()) << "rt/<ns>/joint_states does not show the target by name";
  const auto h = probe.wait_node(
      "robot_adapter",
      [](const msg::Health& x) { return test::counter_or(x, "ros2_commands_sent", 0) > 50; },
      milliseconds(5000));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  EXPECT_EQ(test::counter_or(*h, "ros2_link_fault"), 0u);
  EXPECT_GT(test::counter_or(*h, "ros2_unknown_joint_names", 0), 0u);  // the extra joint, ignored
  const auto s = probe.wait_node(
      "ros2_control_sim",
      [](const msg::Health& x) { return test::counter_or(x, "commands", 0) > 50; },
      milliseconds(5000));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(test::counter_or(*s, "commands_rejected"), 0u);
  adapter->signal(SIGTERM);
  EXPECT_EQ(adapter->wait(milliseconds(10000)), std::optional<int>(0));
  sim->signal(SIGTERM);
  EXPECT_EQ(sim->wait(milliseconds(10000)), std::optional<int>(0));
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, FollowsTest,
                         testing::Values(Case{"fast", "fast", "forward_command"},
                                         Case{"cyclone", "cyclone", "joint_trajectory"},
                                         Case{"fast", "cyclone", "joint_trajectory"},
                                         Case{"cyclone", "fast", "forward_command"}),
                         [](const testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.adapter) + "_to_" + i.param.sim + "_" +
                                  i.param.interface;
                         });

// The robot link failing while the operator commands: the adapter holds and reports it, and the
// robot gets no command from then on.
void expect_hold_on(const std::string& fault_option, const std::string& expected_text) {
  const auto profile = load("nao_v5");
  Ros2Probe probe(unique_names());
  auto sim = probe.start_sim("fast", {"--set", fault_option + "=6"});
  auto adapter = probe.start_adapter("fast", {});
  ASSERT_TRUE(sim->started() && adapter->started());
  ASSERT_TRUE(probe.enable()) << adapter->output();
  const auto target = target_of(profile);
  const auto tick = [&] { probe.send(profile, target); };
  const auto held = probe.wait_node(
      "robot_adapter",
      [&](const msg::Health& h) {
        return h.status() == msg::STATUS_STALE &&
               h.last_error().find(expected_text) != std::string::npos &&
               test::counter_or(h, "robot_holds", 0) > 20;
      },
      milliseconds(30000), tick);
  ASSERT_TRUE(held.has_value()) << "no hold reported\n" << adapter->output();
  EXPECT_EQ(test::counter_or(*held, "ros2_link_fault"), 1u);
  EXPECT_GE(test::counter_or(*held, "ros2_link_faults"), 1u);
  // no more commands reach the robot: its command count stands still over half a second of
  // the adapter's cycles, while the operator keeps commanding
  const auto first = probe.wait_node(
      "ros2_control_sim", [](const msg::Health&) { return true; }, milliseconds(5000), tick);
  ASSERT_TRUE(first.has_value());
  const uint64_t c0 = test::counter_or(*first, "commands");
  const auto withheld0 = test::counter_or(*held, "ros2_commands_withheld");
  const auto later = probe.wait_node(
      "robot_adapter",
      [&](const msg::Health& h) {
        return test::counter_or(h, "ros2_commands_withheld", 0) > withheld0 + 50;
      },
      milliseconds(10000), tick);
  ASSERT_TRUE(later.has_value());
  const auto second = probe.wait_node(
      "ros2_control_sim", [](const msg::Health&) { return true; }, milliseconds(5000), tick);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(test::counter_or(*second, "commands"), c0)
      << "commands reached the robot during a hold";
  adapter->signal(SIGTERM);
  EXPECT_EQ(adapter->wait(milliseconds(10000)), std::optional<int>(0));
  sim->signal(SIGTERM);
  sim->wait(milliseconds(10000));
}

TEST(Ros2Link, RobotStateGoingSilentHoldsAndReports) {
  expect_hold_on("stop_state_after_s", "robot state stale");
}

TEST(Ros2Link, ControllerUnloadedHoldsAndReports) {
  expect_hold_on("unload_controller_after_s",
                 "controller 'forward_position_controller' not reachable");
}

TEST(Ros2Link, NoRobotIsAStartUpErrorNamingTheTopic) {
  Ros2Probe probe(unique_names());
  auto adapter = probe.start_adapter("fast", {"--set", "ros2.start_timeout_s=1"});
  ASSERT_TRUE(adapter->started());
  EXPECT_EQ(adapter->wait(milliseconds(30000)), std::optional<int>(3));
  EXPECT_NE(adapter->output().find("rt" + probe.names.ros_ns + "/joint_states"), std::string::npos)
      << adapter->output();
  EXPECT_NE(adapter->output().find("joint_state_broadcaster"), std::string::npos);
}

TEST(Ros2Link, UnknownControllerJointIsAStartUpError) {
  Ros2Probe probe(unique_names());
  auto adapter =
      probe.start_adapter("fast", {"--set", "ros2.controller_joints=[HeadYaw,no_such_joint]"});
  ASSERT_TRUE(adapter->started());
  EXPECT_EQ(adapter->wait(milliseconds(30000)), std::optional<int>(3));
  EXPECT_NE(adapter->output().find("no_such_joint"), std::string::npos) << adapter->output();
}

TEST(Ros2Link, BadRosNamespaceIsAStartUpError) {
  Ros2Probe probe(unique_names());
  auto adapter = probe.start_adapter("fast", {"--set", "ros2.namespace=/robot 1"});
  ASSERT_TRUE(adapter->started());
  const auto rc = adapter->wait(milliseconds(30000));
  ASSERT_TRUE(rc.has_value());
  EXPECT_NE(*rc, 0);
  EXPECT_NE(adapter->output().find("namespace"), std::string::npos) << adapter->output();
}

}  // namespace
}  // namespace mimic::robot_adapter
