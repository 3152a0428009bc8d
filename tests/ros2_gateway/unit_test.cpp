// ros2_gateway's conversions and mapping file, in-process (no DDS).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mimic/ros2/names.hpp"
#include "mimic/ros2_gateway/convert.hpp"
#include "mimic/ros2_gateway/mapping.hpp"

namespace mimic::ros2_gateway {
namespace {

TEST(Convert, JointStateKeepsNamesValuesAndStampsThePublishTime) {
  msg::JointState m;
  m.header().publish_stamp_ns(1'766'534'400'123'456'789);
  m.header().source_stamp_ns(5);
  m.header().frame_id("nao_v5");
  m.names({"HeadYaw", "HeadPitch"});
  m.positions({0.5, -0.25});
  m.velocities({1.0, 2.0});
  m.efforts({0.1, 0.2});
  const auto r = to_ros(m);
  EXPECT_EQ(r.header().stamp().sec(), 1'766'534'400);
  EXPECT_EQ(r.header().stamp().nanosec(), 123'456'789u);
  EXPECT_EQ(r.header().frame_id(), "nao_v5");
  EXPECT_EQ(r.name(), m.names());
  EXPECT_EQ(r.position(), m.positions());
  EXPECT_EQ(r.velocity(), m.velocities());
  EXPECT_EQ(r.effort(), m.efforts());
}

TEST(Convert, BodyPoseBecomesTfFramesWithRosQuaternionOrder) {
  msg::BodyPose b;
  b.header().publish_stamp_ns(2'000'000'001);
  msg::Segment s;
  s.id(1);  // MVN's pelvis
  s.position().x(1);
  s.position().y(2);
  s.position().z(3);
  s.orientation().w(0.5);
  s.orientation().x(0.1);
  s.orientation().y(0.2);
  s.orientation().z(0.3);
  b.segments({s});
  s.id(99);
  b.segments().push_back(s);
  const auto tf = to_tf(b, "operator", "op/");
  ASSERT_EQ(tf.transforms().size(), 2u);
  const auto& t = tf.transforms()[0];
  EXPECT_EQ(t.header().frame_id(), "operator");
  EXPECT_EQ(t.child_frame_id(), "op/Pelvis");
  EXPECT_EQ(tf.transforms()[1].child_frame_id(), "op/segment_99");
  EXPECT_EQ(t.header().stamp().sec(), 2);
  EXPECT_EQ(t.header().stamp().nanosec(), 1u);
  EXPECT_EQ(t.transform().translation().z(), 3);
  EXPECT_EQ(t.transform().rotation().x(), 0.1);
  EXPECT_EQ(t.transform().rotation().z(), 0.3);
  EXPECT_EQ(t.transform().rotation().w(), 0.5);
}

TEST(Convert, InvalidHandGoalIsNotPublished) {
  msg::HandTarget h;
  h.left().valid(true);
  h.left().pose().orientation().w(1);
  EXPECT_TRUE(to_pose(h, true).has_value());
  EXPECT_FALSE(to_pose(h, false).has_value());
  EXPECT_EQ(to_pose(h, true)->pose().orientation().w(), 1);
}

TEST(Convert, RosInputsAreCheckedBeforeTheyBecomeMimicTopics) {
  ros2::Twist t;
  t.linear().x(0.2);
  t.angular().z(-0.5);
  const auto w = to_walk(t, "nao_v5");
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->forward_mps(), 0.2);
  EXPECT_EQ(w->turn_radps(), -0.5);
  EXPECT_EQ(w->robot(), "nao_v5");
  t.linear().y(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(to_walk(t, "nao_v5").has_value());

  ros2::JointState s;
  s.name({"HeadYaw", "HeadPitch"});
  s.position({0.1, 0.2});
  ASSERT_TRUE(to_target(s, "nao_v5").has_value());
  EXPECT_EQ(to_target(s, "nao_v5")->names(), s.name());
  s.position({0.1});
  EXPECT_FALSE(to_target(s, "nao_v5").has_value());
  s.position({0.1, std::numeric_limits<double>::infinity()});
  EXPECT_FALSE(to_target(s, "nao_v5").has_value());
  s.position({0.1, 0.2});
  s.velocity({1.0});
  EXPECT_FALSE(to_target(s, "nao_v5").has_value());
}

TEST(Mapping, TheBuiltInMappingParsesAndNamesRosTopics) {
  auto m = parse_mapping(YAML::Load(default_mapping_yaml()), "");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_FALSE(m->empty());
  bool tf = false;
  for (const auto& x : *m) {
    EXPECT_TRUE(x.publish) << "the default takes nothing in: " << x.kind;
    EXPECT_EQ(x.dds_ros.rfind("rt/", 0), 0u);
    tf = tf || (x.kind == "body_tf" && x.dds_ros == "rt/tf");
  }
  EXPECT_TRUE(tf);
}

TEST(Mapping, RelativeRosNamesResolveInTheNamespace) {
  auto m = parse_mapping(
      YAML::Load("subscribe: [{kind: walk_twist, from: cmd_vel, to: robot/walk_target}]"), "/r1");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->size(), 1u);
  EXPECT_FALSE((*m)[0].publish);
  EXPECT_EQ((*m)[0].dds_ros, "rt/r1/cmd_vel");
}

TEST(Mapping, EveryMistakeIsAnErrorNamingTheEntry) {
  struct Bad {
    const char* yaml;
    const char* says;
  };
  for (const Bad& b : {
           Bad{"publish: [{kind: joint_state, from: robot/joint_state, to: /a, colour: red}]",
               "unknown key 'colour'"},
           Bad{"publish: [{kind: teleport, from: a, to: /b}]", "kind 'teleport'"},
           Bad{"publish: [{kind: joint_state, from: robot/joint_state}]", "required"},
           Bad{"publish: [{kind: joint_state, from: robot/joint_state, to: /bad name}]",
               "character ' '"},
           Bad{"publish: [{kind: joint_state, from: /joint_states, to: /x}]", "ROS 2 name"},
           Bad{"publish: [{kind: joint_state, from: robot/joint_state, to: /x, qos: fastest}]",
               "fastest"},
           Bad{"publish: [{kind: joint_state, from: robot/joint_state, to: /x},"
               " {kind: joint_command, from: robot/joint_command, to: /x}]",
               "two entries"},
           Bad{"publish_everything: true", "unknown key 'publish_everything'"},
           Bad{"publish: {kind: joint_state}", "must be a list"},
       }) {
    auto m = parse_mapping(YAML::Load(b.yaml), "");
    ASSERT_FALSE(m) << b.yaml;
    EXPECT_NE(m.error().message.find(b.says), std::string::npos)
        << b.yaml << " -> " << m.error().message;
  }
  EXPECT_FALSE(load_mapping("/nonexistent/mapping.yaml", ""));
}

}  // namespace
}  // namespace mimic::ros2_gateway
