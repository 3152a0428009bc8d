// ros2_gateway as a real process over real DDS, observed through a probe that is a mimic node and
// a ROS 2 node at once (ROS 2's topic names, type names and QoS): mimic topics appear as ROS 2
// topics with the values converted (stamps, quaternion order, TF frame names), ROS 2 inputs reach
// mimic topics, malformed ROS 2 inputs are refused and counted, a bad mapping file is a config
// error naming the entry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <limits>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/ros2/msgs.hpp"
#include "process.hpp"

namespace mimic::ros2_gateway {
namespace {

using std::chrono::milliseconds;

std::string unique(const std::string& what) {
  static int n = 0;
  return what + std::to_string(getpid()) + "_" + std::to_string(++n);
}

std::string write_mapping(const std::string& text) {
  const std::string path = std::string(ROS2_GATEWAY_TEST_DIR) + "/" + unique("mapping") + ".yaml";
  std::ofstream(path) << text;
  return path;
}

struct GatewayProbe : test::HealthProbe {
  GatewayProbe() : HealthProbe(test::domain_for(), unique("gw"), "cyclone", "probe") {}
  std::unique_ptr<test::Process> start(const std::string& vendor, const std::string& mapping,
                                       const std::string& ros_ns) {
    return std::make_unique<test::Process>(args(
        ROS2_GATEWAY_EXE, vendor, {"--set", "mapping=" + mapping, "--set", "namespace=" + ros_ns}));
  }
};

class GatewayTest : public testing::TestWithParam<const char*> {};

TEST_P(GatewayTest, MimicTopicsAppearAsRos2TopicsAndRos2InputsReachMimic) {
  GatewayProbe probe;
  ASSERT_TRUE(probe.ok());
  const std::string ns = "/" + unique("r");
  const std::string mapping = write_mapping(
      "publish:\n"
      "  - {kind: joint_state, from: robot/joint_state, to: joint_states}\n"
      "  - {kind: body_tf, from: operator/body_pose, to: tf, parent_frame: world, "
      "frame_prefix: \"op/\"}\n"
      "  - {kind: hand_target, from: robot/hand_target, to: hands}\n"
      "subscribe:\n"
      "  - {kind: walk_twist, from: cmd_vel, to: robot/walk_target}\n");
  auto& p = *probe.participant;
  auto js_out = p.writer<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
  auto body_out = p.writer<msg::BodyPose>("operator/body_pose", dds::Qos::sensor_stream());
  auto hand_out = p.writer<msg::HandTarget>("robot/hand_target", dds::Qos::sensor_stream());
  auto js_in = p.reader<ros2::JointState>("rt" + ns + "/joint_states", dds::Qos::ros2_default());
  auto tf_in = p.reader<ros2::TFMessage>("rt" + ns + "/tf", dds::Qos::ros2_default());
  auto left_in = p.reader<ros2::PoseStamped>("rt" + ns + "/hands/left", dds::Qos::ros2_default());
  auto twist_out = p.writer<ros2::Twist>("rt" + ns + "/cmd_vel", dds::Qos::ros2_default());
  auto walk_in = p.reader<msg::WalkCommand>("robot/walk_target", dds::Qos::sensor_stream());

  // the mapping's relative ROS 2 names resolve in the gateway's namespace
  auto gw = probe.start(GetParam(), mapping, ns);
  ASSERT_TRUE(gw->started());

  msg::JointState js;
  js.names({"HeadYaw", "HeadPitch"});
  js.positions({0.25, -0.5});
  js.velocities({0.0, 0.0});
  js.efforts({0.0, 0.0});
  msg::BodyPose body;
  msg::Segment seg;
  seg.id(1);
  seg.position().z(0.9);
  seg.orientation().w(0.8);
  seg.orientation().z(0.6);
  body.segments({seg});
  msg::HandTarget hands;
  hands.left().valid(true);
  hands.left().pose().position().x(0.3);
  hands.left().pose().orientation().w(1);
  const auto tick = [&] {
    js_out->write(js);
    body_out->write(body);
    hand_out->write(hands);
  };
  const auto ros_js = test::HealthProbe::wait_sample<ros2::JointState>(
      *js_in, [](const ros2::JointState& s) { return s.name().size() == 2; }, milliseconds(20000),
      tick);
  ASSERT_TRUE(ros_js.has_value()) << gw->output();
  EXPECT_EQ(ros_js->position(), js.positions());
  EXPECT_GT(ros_js->header().stamp().sec(), 1'700'000'000);  // the publish stamp: wall time
  const auto tf = test::HealthProbe::wait_sample<ros2::TFMessage>(
      *tf_in, [](const ros2::TFMessage& m) { return m.transforms().size() == 1; },
      milliseconds(10000), tick);
  ASSERT_TRUE(tf.has_value());
  const auto& t = tf->transforms()[0];
  EXPECT_EQ(t.header().frame_id(), "world");
  EXPECT_EQ(t.child_frame_id(), "op/Pelvis");
  EXPECT_EQ(t.transform().rotation().w(), 0.8);  // (w, x, y, z) -> (x, y, z, w)
  EXPECT_EQ(t.transform().rotation().z(), 0.6);
  EXPECT_EQ(t.transform().translation().z(), 0.9);
  const auto left = test::HealthProbe::wait_sample<ros2::PoseStamped>(
      *left_in, [](const ros2::PoseStamped&) { return true; }, milliseconds(10000), tick);
  ASSERT_TRUE(left.has_value());
  EXPECT_EQ(left->pose().position().x(), 0.3);

  // ROS 2 -> mimic: a Twist becomes robot/walk_target; a NaN one is refused and counted
  ros2::Twist go;
  go.linear().x(0.1);
  go.angular().z(0.2);
  ros2::Twist bad = go;
  bad.linear().y(std::numeric_limits<double>::quiet_NaN());
  const auto walk = test::HealthProbe::wait_sample<msg::WalkCommand>(
      *walk_in, [](const msg::WalkCommand& w) { return w.forward_mps() == 0.1; },
      milliseconds(10000),
      [&] {
        twist_out->write_verbatim(bad);
        twist_out->write_verbatim(go);
      });
  ASSERT_TRUE(walk.has_value());
  EXPECT_EQ(walk->turn_radps(), 0.2);
  EXPECT_EQ(walk->robot(), "nao_v5");
  EXPECT_GT(walk->header().source_stamp_ns(), 0);
  const auto h = probe.wait_any_health(
      [](const msg::Health& x) {
        return x.node_name() == "ros2_gateway" &&
               test::counter_or(x, "walk_twist_robot_walk_target_refused", 0) > 0;
      },
      milliseconds(10000), [&] { twist_out->write_verbatim(bad); });
  ASSERT_TRUE(h.has_value()) << "the NaN twist was not counted as refused";
  // nothing non-finite got through
  for (const auto& w : walk_in->take_all()) EXPECT_TRUE(std::isfinite(w.side_mps()));
  gw->signal(SIGTERM);
  EXPECT_EQ(gw->wait(milliseconds(10000)), std::optional<int>(0));
}

INSTANTIATE_TEST_SUITE_P(Vendors, GatewayTest, testing::Values("fast", "cyclone"));

TEST(GatewayConfig, ABadMappingFileIsAConfigErrorNamingTheEntry) {
  GatewayProbe probe;
  const std::string mapping = write_mapping(
      "publish:\n  - {kind: joint_state, from: robot/joint_state, to: /x}\n"
      "  - {kind: teleport, from: a, to: /b}\n");
  auto gw = probe.start("fast", mapping, "");
  ASSERT_TRUE(gw->started());
  EXPECT_EQ(gw->wait(milliseconds(30000)), std::optional<int>(2));
  EXPECT_NE(gw->output().find("publish[1]: kind 'teleport'"), std::string::npos) << gw->output();
}

}  // namespace
}  // namespace mimic::ros2_gateway
