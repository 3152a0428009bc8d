// The facade inside one process, on each backend.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "domain.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

class FacadeTest : public testing::TestWithParam<const char*> {
 protected:
  std::shared_ptr<dds::Participant> make(const std::string& ns = "") {
    dds::DdsConfig cfg;
    cfg.vendor = GetParam();
    cfg.domain_id = test::domain_for(GetParam()[0] == 'f' ? 0 : 1);
    cfg.topic_namespace = test::topic_namespace() + (ns.empty() ? "" : "/" + ns);
    auto p = dds::Participant::create(cfg, "facade_test");
    EXPECT_TRUE(p) << (p ? "" : p.error().message);
    return p ? *p : nullptr;
  }
};

TEST_P(FacadeTest, ReaderCountsGapsWhenSamplesAreSuperseded) {
  auto p = make();
  ASSERT_TRUE(p);
  // depth 1: samples the reader does not take in time are overwritten, i.e. dropped for it
  const dds::Qos keep_one{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_,
                          1};
  auto w = p->writer<msg::Speech>("test/gaps", keep_one);
  auto sut = p->reader<msg::Speech>("test/gaps", keep_one);
  ASSERT_TRUE(w->wait_for_readers(1, milliseconds(5000)));
  msg::Speech s;
  s.text("first");
  w->write(s);
  ASSERT_TRUE(sut->wait(milliseconds(5000)));
  ASSERT_TRUE(sut->take_latest().has_value());
  for (int i = 0; i < 100; ++i) w->write(s);  // seq 2..101
  uint64_t last = 0;
  const int64_t deadline = mono_now_ns() + 5'000'000'000LL;
  while (last != 101 && mono_now_ns() < deadline) {
    if (sut->wait(milliseconds(100))) {
      if (auto m = sut->take_latest()) last = m->header().seq();
    }
  }
  ASSERT_EQ(last, 101u);
  EXPECT_GT(sut->gaps(), 0u);
  EXPECT_EQ(sut->gaps() + sut->received(), 101u)
      << "every sample is either received or counted as a gap";
}

TEST_P(FacadeTest, WriterStampsSequenceAndPublishTimeButKeepsSourceStamp) {
  auto p = make();
  ASSERT_TRUE(p);
  auto w = p->writer<msg::WalkCommand>("test/stamps", dds::Qos::command());
  auto sut = p->reader<msg::WalkCommand>("test/stamps", dds::Qos::command());
  ASSERT_TRUE(w->wait_for_readers(1, milliseconds(5000)));
  msg::WalkCommand c;
  c.header().source_stamp_ns(12345);
  c.forward_mps(0.2);
  const int64_t before = wall_now_ns();
  w->write(c);
  w->write(c);
  std::vector<msg::WalkCommand> got;
  const int64_t deadline = mono_now_ns() + 5'000'000'000LL;
  while (got.size() < 2 && mono_now_ns() < deadline) {
    if (sut->wait(milliseconds(100))) {
      for (auto& m : sut->take_all()) got.push_back(m);
    }
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].header().seq(), 1u);
  EXPECT_EQ(got[1].header().seq(), 2u);
  EXPECT_EQ(got[1].header().source_stamp_ns(), 12345);
  EXPECT_GE(got[0].header().publish_stamp_ns(), before);
  EXPECT_EQ(sut->gaps(), 0u);
}

TEST_P(FacadeTest, NamespacesSeparateTopics) {
  auto a = make("robot_a");
  ASSERT_TRUE(a);
  auto w = a->writer<msg::Speech>("robot/speech", dds::Qos::command());
  EXPECT_EQ(w->topic(), test::topic_namespace() + "/robot_a/robot/speech");
  auto other = a->reader<msg::Speech>("robot/speech_b", dds::Qos::command());
  auto same = a->reader<msg::Speech>("robot/speech", dds::Qos::command());
  ASSERT_TRUE(w->wait_for_readers(1, milliseconds(5000)));
  EXPECT_EQ(w->matched_readers(), 1u);
  EXPECT_EQ(other->matched_writers(), 0u);
}

TEST_P(FacadeTest, LatchedStateReachesALateJoiner) {
  auto p = make();
  ASSERT_TRUE(p);
  auto w = p->writer<msg::SafetyStatus>("test/latched", dds::Qos::state_latched());
  msg::SafetyStatus st;
  st.code(msg::SAFETY_ESTOPPED);
  st.reason("button");
  w->write(st);
  auto sut = p->reader<msg::SafetyStatus>("test/latched", dds::Qos::state_latched());
  ASSERT_TRUE(sut->wait(milliseconds(5000)));
  auto m = sut->take_latest();
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->code(), msg::SAFETY_ESTOPPED);
}

TEST_P(FacadeTest, DataCallbackSignalsAndWaitTimesOutWithoutData) {
  auto p = make();
  ASSERT_TRUE(p);
  auto sut = p->reader<msg::EStop>("test/cb", dds::Qos::command());
  std::atomic<int> calls{0};
  sut->on_data([&] { ++calls; });
  EXPECT_FALSE(sut->wait(milliseconds(50)));
  auto w = p->writer<msg::EStop>("test/cb", dds::Qos::command());
  ASSERT_TRUE(w->wait_for_readers(1, milliseconds(5000)));
  msg::EStop e;
  e.engage(true);
  w->write(e);
  ASSERT_TRUE(sut->wait(milliseconds(5000)));
  EXPECT_TRUE(sut->take_latest()->engage());
  EXPECT_GE(calls.load(), 1);
}

TEST_P(FacadeTest, UsingATopicWithTwoTypesIsAStartError) {
  auto p = make();
  ASSERT_TRUE(p);
  auto w = p->writer<msg::EStop>("test/typed", dds::Qos::command());
  EXPECT_THROW(p->reader<msg::Speech>("test/typed", dds::Qos::command()), StartError);
}

TEST(FacadeConfigTest, UnknownInterfaceIsReported) {
  dds::DdsConfig cfg;
  cfg.vendor = "fast";
  cfg.interfaces = {"nosuchif0"};
  auto p = dds::Participant::create(cfg, "x");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("nosuchif0"), std::string::npos);
}

// Qos::lifespan_s: a sample not taken within its lifespan expires in the reader's cache, so a
// reader that stalled (the robot adapter's loop, a stopped process) never takes an old command.
// Control: the same wait without a lifespan, the sample is still there.
TEST_P(FacadeTest, ASampleNotTakenWithinItsLifespanExpires) {
  auto p = make();
  ASSERT_TRUE(p);
  const auto qos = dds::Qos::sensor_stream();
  for (const double lifespan : {0.3, 0.0}) {
    const std::string topic = "test/lifespan_" + std::to_string(lifespan > 0);
    auto w = p->writer<msg::Speech>(topic, qos.with_lifespan(lifespan));
    auto witness =
        p->reader<msg::Speech>(topic, qos.with_lifespan(lifespan));  // takes at once: it arrived
    auto sut = p->reader<msg::Speech>(topic, qos.with_lifespan(lifespan));  // takes only later
    ASSERT_TRUE(w->wait_for_readers(2, milliseconds(5000)));
    msg::Speech s;
    s.text("old");
    w->write(s);
    ASSERT_TRUE(witness->wait(milliseconds(5000)));
    ASSERT_TRUE(witness->take_latest().has_value());
    // the behaviour under test is time passing: well past the lifespan (not a synchronisation)
    std::this_thread::sleep_for(milliseconds(900));
    const auto late = sut->take_latest();
    if (lifespan > 0)
      EXPECT_FALSE(late.has_value()) << "taken 0.9 s after it was written, lifespan 0.3 s";
    else
      EXPECT_TRUE(late.has_value()) << "without a lifespan the sample stays";
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, FacadeTest, testing::Values("fast", "cyclone"));

}  // namespace
}  // namespace mimic
