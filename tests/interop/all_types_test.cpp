// Every mimic message type, with every field set to a non-default value, sent from this process to
// a peer process that echoes it back unchanged, and checked field by field; for every pair of
// backends, and against a peer built with Cyclone's own idlc C generator (wire compatibility).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <string>
#include <thread>

#include "mimic/core/dds.hpp"
#include "mimic/msg/introspect.hpp"
#include "process.hpp"
#include "topics.hpp"

#ifndef MIMIC_PEER_EXE
#error "MIMIC_PEER_EXE must be defined"
#endif
#ifdef MIMIC_C_ECHO_EXE
constexpr const char* kCEchoExe = MIMIC_C_ECHO_EXE;
#else
constexpr const char* kCEchoExe = "";
#endif

namespace mimic {
namespace {

using std::chrono::milliseconds;

struct Pair {
  const char* local;  // vendor of this process
  const char* peer;   // "fast", "cyclone" (facade peer) or "idlc-c" (Cyclone C program)
  int domain;
};

void PrintTo(const Pair& p, std::ostream* os) { *os << p.local << "->" << p.peer; }

std::string PairName(const testing::TestParamInfo<Pair>& info) {
  std::string s = std::string(info.param.local) + "_to_" + info.param.peer;
  for (auto& c : s) c = (c == '-') ? '_' : c;
  return s;
}

class AllTypesTest : public testing::TestWithParam<Pair> {
 protected:
  void SetUp() override {
    const Pair& p = GetParam();
    // A domain per pair and (mostly) per run: the C peer cannot use topic namespaces, so runs
    // are separated by domain (10..39), and echoes are matched by (seq, publish stamp) anyway.
    domain_ = p.domain + static_cast<int>(getpid() % 4) * 6;
    std::vector<std::string> argv;
    if (std::strcmp(p.peer, "idlc-c") == 0) {
      argv = {kCEchoExe, "--domain", std::to_string(domain_), "--timeout", "120"};
    } else {
      argv = {MIMIC_PEER_EXE, "--domain", std::to_string(domain_), "--vendor", p.peer,
              "--timeout",    "120"};
    }
    peer_ = std::make_unique<test::Process>(argv);
    ASSERT_TRUE(peer_->started());
    ASSERT_TRUE(peer_->wait_for_line("ready", milliseconds(20000))) << "peer did not start";
    dds::DdsConfig cfg;
    cfg.vendor = p.local;
    cfg.domain_id = domain_;
    auto part = dds::Participant::create(cfg, "all_types_test");
    ASSERT_TRUE(part) << part.error().message;
    participant_ = *part;
  }
  void TearDown() override {
    participant_.reset();
    if (peer_) {
      peer_->signal(SIGTERM);
      EXPECT_EQ(peer_->wait(milliseconds(5000)), std::optional<int>(0));
    }
  }

  // Sends sut until its echo comes back; returns the echo, and leaves in sut the exact version
  // that was echoed (write() stamps header.seq and publish_stamp_ns). Resending covers the moment
  // when our reader has matched the peer's writer but the peer's writer has not matched it yet.
  template <class T>
  std::optional<T> round_trip(T& sut) {
    const std::string base = interop::topic_base<T>();
    auto out = participant_->writer<T>(base + "/ping", dds::Qos::command());
    auto in = participant_->reader<T>(base + "/pong", dds::Qos::command());
    if (!out->wait_for_readers(1, milliseconds(15000))) return std::nullopt;
    const int64_t deadline = mono_now_ns() + 15'000'000'000LL;
    std::map<uint64_t, T> sent;
    int64_t next_send = 0;
    while (mono_now_ns() < deadline) {
      if (mono_now_ns() >= next_send) {
        if (!out->write(sut)) return std::nullopt;
        sent[sut.header().seq()] = sut;
        next_send = mono_now_ns() + 500'000'000;
      }
      if (!in->wait(std::chrono::milliseconds(50))) continue;
      for (auto& echo : in->take_all()) {
        // (seq, publish stamp) identifies our own sample even if another run shares the domain
        auto it = sent.find(echo.header().seq());
        if (it == sent.end() ||
            it->second.header().publish_stamp_ns() != echo.header().publish_stamp_ns())
          continue;
        sut = it->second;
        return echo;
      }
    }
    return std::nullopt;
  }

  template <class T>
  void check_type(uint64_t seed) {
    SCOPED_TRACE(msg::TypeName<T>::value);
    T sut;
    msg::fill_nondefault(sut, seed);
    auto echo = round_trip(sut);  // write() stamps header.seq/publish_stamp_ns into sut
    ASSERT_TRUE(echo.has_value()) << "no echo for " << msg::TypeName<T>::value;
    EXPECT_NE(sut, T()) << "the sample must differ from a default one";
    const auto diffs = msg::diff(sut, *echo);
    for (const auto& d : diffs) ADD_FAILURE() << msg::TypeName<T>::value << ": " << d;
    EXPECT_TRUE(diffs.empty());
    EXPECT_TRUE(sut == *echo);  // and fastddsgen's own operator==
  }

  // The same for a ROS 2 type (no mimic header: no seq to tell our samples apart; each type has
  // its own topics and the pair its own domain, so the first echo is the one of this sample).
  template <class T>
  std::optional<T> round_trip_plain(const T& sut, const std::string& ping,
                                    const std::string& pong) {
    auto out = participant_->writer<T>(ping, dds::Qos::command());
    auto in = participant_->reader<T>(pong, dds::Qos::command());
    if (!out->wait_for_readers(1, milliseconds(15000))) return std::nullopt;
    const int64_t deadline = mono_now_ns() + 15'000'000'000LL;
    int64_t next_send = 0;
    while (mono_now_ns() < deadline) {
      if (mono_now_ns() >= next_send) {
        if (!out->write_verbatim(sut)) return std::nullopt;
        next_send = mono_now_ns() + 500'000'000;
      }
      if (!in->wait(std::chrono::milliseconds(50))) continue;
      if (auto echo = in->take_latest()) return echo;
    }
    return std::nullopt;
  }

  template <class T>
  void check_ros2_type(uint64_t seed) {
    SCOPED_TRACE(msg::TypeName<T>::value);
    T sut;
    msg::fill_nondefault(sut, seed);
    const std::string base = interop::topic_base<T>();
    auto echo = round_trip_plain(sut, base + "/ping", base + "/pong");
    ASSERT_TRUE(echo.has_value()) << "no echo for " << msg::TypeName<T>::value << " on " << base;
    EXPECT_NE(sut, T()) << "the sample must differ from a default one";
    const auto diffs = msg::diff(sut, *echo);
    for (const auto& d : diffs) ADD_FAILURE() << msg::TypeName<T>::value << ": " << d;
    EXPECT_TRUE(sut == *echo);
  }

  template <class... Ts>
  void check_ros2_all(msg::TypeList<Ts...>) {
    uint64_t seed = 500;
    (check_ros2_type<Ts>(seed += 1000), ...);
  }

  template <class... Ts>
  void check_all(msg::TypeList<Ts...>) {
    uint64_t seed = 1000;
    (check_type<Ts>(seed += 1000), ...);
  }

  int domain_ = 0;
  std::unique_ptr<test::Process> peer_;
  std::shared_ptr<dds::Participant> participant_;
};

TEST_P(AllTypesTest, EveryMessageTypeSurvivesTheRoundTripFieldByField) {
  check_all(msg::AllMessages{});
}

// Every ROS 2 type (idl/ros2) under ROS 2's type names and on ROS 2 topic names ("rt/..."): against
// the C peer, types generated by Cyclone's idlc from the same IDL.
TEST_P(AllTypesTest, EveryRos2TypeSurvivesTheRoundTripFieldByField) {
  check_ros2_all(msg::Ros2Messages{});
}

// sensor_msgs/JointState on ROS 2's /joint_states (DDS "rt/joint_states", type
// "sensor_msgs::msg::dds_::JointState_"), read by the peer and echoed back.
TEST_P(AllTypesTest, JointStatesOnTheRos2TopicReachThePeer) {
  sensor_msgs::msg::dds_::JointState_ sut;
  sut.header().stamp().sec(1766534400);
  sut.header().stamp().nanosec(123456789);
  sut.name({"HeadYaw", "HeadPitch", "LShoulderPitch"});
  sut.position({0.1, -0.25, 1.5});
  sut.velocity({0.0, 0.5, -0.125});
  auto echo = round_trip_plain(sut, interop::kJointStates, interop::kJointStatesEcho);
  ASSERT_TRUE(echo.has_value()) << "nothing came back from " << interop::kJointStates;
  EXPECT_TRUE(msg::diff(sut, *echo).empty());
  EXPECT_TRUE(sut == *echo);
}

TEST_P(AllTypesTest, OneMegabyteImageSurvivesTheRoundTrip) {
  msg::ColorImage sut;
  msg::fill_nondefault(sut, 7);
  sut.width(1024);
  sut.height(341);
  sut.step(3 * 1024);
  sut.data().resize(1 << 20);
  for (size_t i = 0; i < sut.data().size(); ++i)
    sut.data()[i] = static_cast<uint8_t>((i * 31) ^ (i >> 9));
  auto echo = round_trip(sut);
  ASSERT_TRUE(echo.has_value());
  ASSERT_EQ(echo->data().size(), size_t{1} << 20);
  EXPECT_TRUE(echo->data() == sut.data());
  EXPECT_TRUE(msg::diff(sut, *echo).empty());
}

TEST(FillTest, FillSetsEveryFieldToANonDefaultValue) {
  msg::JointTarget sut;
  msg::fill_nondefault(sut, 0);
  for (const auto& [path, value] : msg::flatten(sut)) {
    EXPECT_NE(value, "0") << path;
    EXPECT_NE(value, "\"\"") << path;
    EXPECT_NE(value, "false") << path;
  }
}

INSTANTIATE_TEST_SUITE_P(BackendPairs, AllTypesTest,
                         testing::Values(Pair{"fast", "fast", 10}, Pair{"fast", "cyclone", 11},
                                         Pair{"cyclone", "fast", 12},
                                         Pair{"cyclone", "cyclone", 13}),
                         PairName);
#ifdef MIMIC_C_ECHO_EXE
INSTANTIATE_TEST_SUITE_P(CycloneIdlcWireCompat, AllTypesTest,
                         testing::Values(Pair{"fast", "idlc-c", 14}, Pair{"cyclone", "idlc-c", 15}),
                         PairName);
#endif

}  // namespace
}  // namespace mimic
