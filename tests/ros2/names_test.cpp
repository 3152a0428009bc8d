// libs/ros2 in-process: ROS 2 names -> DDS topics, time, joint-name maps.
#include <gtest/gtest.h>

#include <limits>

#include "mimic/ros2/joint_map.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::ros2 {
namespace {

TEST(Names, RosTopicsBecomeRtTopicsInTheirNamespace) {
  EXPECT_EQ(*dds_topic("/joint_states"), "rt/joint_states");
  EXPECT_EQ(*dds_topic("joint_states"), "rt/joint_states");
  EXPECT_EQ(*dds_topic("joint_states", "/robot1"), "rt/robot1/joint_states");
  EXPECT_EQ(*dds_topic("joint_states", "robot1/"), "rt/robot1/joint_states") << "lenient ns";
  EXPECT_EQ(*dds_topic("/abs/topic", "/robot1"), "rt/abs/topic");
  EXPECT_EQ(*dds_topic("ctrl/commands", "/a/b"), "rt/a/b/ctrl/commands");
  EXPECT_EQ(*ros_topic("rt/a/b"), "/a/b");
  EXPECT_FALSE(ros_topic("robot/joint_state").has_value());
  EXPECT_FALSE(ros_topic("rt/").has_value());
}

TEST(Names, InvalidNamesAreErrorsThatSayWhy) {
  struct Bad {
    const char* topic;
    const char* ns;
    const char* says;
  };
  for (const Bad& b :
       {Bad{"", "", "empty"}, Bad{"~/private", "", "private"}, Bad{"a//b", "", "empty token"},
        Bad{"a/", "", "end with"}, Bad{"9lives", "", "digit"}, Bad{"a b", "", "character ' '"},
        Bad{"x", "/bad ns", "namespace"}, Bad{"a-b", "", "character '-'"}}) {
    auto r = dds_topic(b.topic, b.ns);
    ASSERT_FALSE(r) << b.topic;
    EXPECT_NE(r.error().message.find(b.says), std::string::npos)
        << b.topic << ": " << r.error().message;
  }
}

TEST(Time, NanosecondsRoundTripIncludingBeforeTheEpoch) {
  for (int64_t ns : {int64_t{0}, int64_t{1}, int64_t{999'999'999},
                     int64_t{1'766'534'400'123'456'789}, int64_t{-1}, int64_t{-1'500'000'000}}) {
    const Time t = to_time(ns);
    EXPECT_LT(t.nanosec(), 1'000'000'000u) << ns;
    EXPECT_EQ(to_ns(t), ns);
    EXPECT_EQ(to_ns(to_duration(ns)), ns);
  }
  EXPECT_EQ(to_time(-1).sec(), -1);
  EXPECT_EQ(to_time(-1).nanosec(), 999'999'999u);
}

JointState state(std::vector<std::string> names, std::vector<double> pos) {
  JointState s;
  s.name(std::move(names));
  s.position(std::move(pos));
  return s;
}

TEST(JointMapTest, MapsAnyOrderIgnoresUnknownJointsAndRenames) {
  auto m = JointMap::create({"HeadYaw", "HeadPitch", "LElbowRoll"}, {{"HeadYaw", "head_pan"}});
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->ros_names(), (std::vector<std::string>{"head_pan", "HeadPitch", "LElbowRoll"}));
  std::vector<double> q(3, 9.0), v(3, 9.0), e(3, 9.0);
  std::vector<bool> seen(3, false);
  const auto u =
      m->apply(state({"LElbowRoll", "wheel", "head_pan"}, {-1.0, 5.0, 0.5}), q, v, e, seen);
  EXPECT_TRUE(u.valid);
  EXPECT_EQ(u.matched, 2u);
  EXPECT_EQ(u.unknown, 1u);
  EXPECT_EQ(q, (std::vector<double>{0.5, 9.0, -1.0}));  // HeadPitch missing: left as it was
  EXPECT_EQ(v[0], 0.0);                                 // no velocities in the message: 0
  EXPECT_EQ(seen, (std::vector<bool>{true, false, true}));
  auto order = m->command_order({"LElbowRoll", "head_pan"});
  ASSERT_TRUE(order);
  EXPECT_EQ(*order, (std::vector<size_t>{2, 0}));
  EXPECT_EQ(*m->command_order({}), (std::vector<size_t>{0, 1, 2}));
}

TEST(JointMapTest, InconsistentStatesAndBadMapsAreRefused) {
  auto m = JointMap::create({"a", "b"}, {});
  ASSERT_TRUE(m);
  std::vector<double> q(2, 0.0), v(2, 0.0), e(2, 0.0);
  std::vector<bool> seen(2, false);
  EXPECT_FALSE(m->apply(state({"a", "b"}, {1.0}), q, v, e, seen).valid);
  EXPECT_FALSE(
      m->apply(state({"a"}, {std::numeric_limits<double>::quiet_NaN()}), q, v, e, seen).valid);
  // a NaN on a joint mimic does not know is not mimic's business
  EXPECT_TRUE(
      m->apply(state({"x", "a"}, {std::numeric_limits<double>::quiet_NaN(), 1.0}), q, v, e, seen)
          .valid);
  EXPECT_EQ(q[0], 1.0);
  EXPECT_FALSE(JointMap::create({"a"}, {{"zz", "q"}}));
  EXPECT_FALSE(JointMap::create({"a", "b"}, {{"a", "b"}}));  // two joints named b
  EXPECT_FALSE(m->command_order({"a", "c"}));
  EXPECT_FALSE(m->command_order({"a", "a"}));
}

}  // namespace
}  // namespace mimic::ros2
