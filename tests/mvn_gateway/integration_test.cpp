// mvn_gateway and mimic_replay as real processes, observed only through their interfaces: UDP
// sockets, a DDS probe (operator/body_pose, operator/skeleton, mimic/health) and exit codes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <thread>

#include "eventually.hpp"
#include "malformed_cases.hpp"
#include "mimic/motion/body_model.hpp"
#include "mvn_test_support.hpp"

namespace mimic {
namespace {

using mvn_test::counter;
using mvn_test::counter_or;
using mvn_test::node_args;
using mvn_test::Probe;
using mvn_test::TestSocket;
using std::chrono::milliseconds;
using Bytes = std::vector<uint8_t>;

const char* kBvh = "/usr/share/assimp/models/BVH/01_01.bvh";
const std::string kPid = std::to_string(getpid());

// float32 on the wire: a unit quaternion component is off by at most half an ulp (~3e-8), which
// is ~1e-7 rad of rotation; positions of ~1 m by ~6e-8 m. The bounds leave a 10x margin.
constexpr double kOrientationTolRad = 1e-6;
constexpr double kPositionTolM = 1e-6;

dds::Qos deep_best_effort() {
  return dds::Qos{"probe_stream", dds::Qos::Reliability::best_effort,
                  dds::Qos::Durability::volatile_, 8192};
}

std::vector<std::string> gateway_args(int domain, const std::string& name,
                                      std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"--set", "bind_address=127.0.0.1", "--set", "port=0"};
  a.insert(a.end(), extra.begin(), extra.end());
  return node_args(MVN_GATEWAY_EXE, domain, name, a);
}

// Starts a gateway and returns the UDP port it reports once active (0 on failure).
uint16_t active_port(Probe& probe, const std::string& name) {
  auto h = probe.wait_health(
      name,
      [](const msg::Health& m) { return m.state() == msg::LIFECYCLE_ACTIVE && counter(m, "port"); },
      milliseconds(20000));
  return h ? static_cast<uint16_t>(counter_or(*h, "port", 0)) : 0;
}

template <class T>
void collect(dds::Reader<T>& r, std::vector<T>& out, milliseconds wait) {
  if (r.wait(wait)) {
    for (auto& m : r.take_all()) out.push_back(std::move(m));
  }
}

// A best-effort writer drops what it writes before it has matched a reader, and its side of the
// match can come after the reader's. Poses of `character` with sample counters from kPrimeCounter
// go to the gateway until the probe receives one: from then on its writer sends to the probe.
// Returns how many were sent (0: none arrived). The real streams start far below kPrimeCounter,
// which the gateway takes as a sender restart, not as a gap.
constexpr uint32_t kPrimeCounter = 1u << 30;
size_t prime_until_received(uint16_t port, dds::Reader<msg::BodyPose>& r, uint8_t character,
                            milliseconds timeout) {
  TestSocket tx;
  size_t sent = 0;
  bool arrived = false;
  const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
  while (!arrived && mono_now_ns() < deadline) {
    if (tx.send_to(
            port,
            mvn_test::quat_pose(kPrimeCounter + static_cast<uint32_t>(sent), character).bytes()))
      ++sent;
    if (r.wait(milliseconds(20))) {
      for (const auto& m : r.take_all()) arrived = arrived || m.sample_counter() >= kPrimeCounter;
    }
  }
  return arrived ? sent : 0;
}
// Drops the priming poses (they can still arrive after the priming stopped).
void drop_primes(std::vector<msg::BodyPose>& got) {
  got.erase(
      std::remove_if(got.begin(), got.end(),
                     [](const msg::BodyPose& m) { return m.sample_counter() >= kPrimeCounter; }),
      got.end());
}

// Collects samples until p exits (returns its exit code) or the timeout passes.
template <class T>
std::optional<int> collect_until_exit(test::Process& p, dds::Reader<T>& r, std::vector<T>& out,
                                      milliseconds timeout) {
  const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
  while (mono_now_ns() < deadline) {
    collect(r, out, milliseconds(20));
    if (auto code = p.wait(milliseconds(0))) {
      collect(r, out, milliseconds(0));
      return code;
    }
  }
  return std::nullopt;
}

TEST(MvnGatewayProcessTest, ReplayedBvhReproducesTheSegmentPosesInOrder) {
  const int domain = test::domain_for(0);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  auto body = probe.participant->reader<msg::BodyPose>("operator/body_pose", deep_best_effort());
  const std::string gw_name = "gw_orient_" + kPid;
  test::Process gw(gateway_args(domain, gw_name));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0) << "gateway not active";
  const size_t primes = prime_until_received(port, *body, 0, milliseconds(20000));
  ASSERT_GT(primes, 0u) << "no BodyPose reached the probe";

  auto bvh = motion::Bvh::load(kBvh);
  ASSERT_TRUE(bvh) << bvh.error().message;
  const size_t frames = bvh->frame_count();
  constexpr size_t kRealTimeFrames = 600;  // 5 s at 120 Hz
  const int64_t wall_start = wall_now_ns();
  std::vector<msg::BodyPose> got;
  got.reserve(frames);

  // 1: real time, one 760-byte datagram per sample, as MVN Studio sends it
  test::Process rt(
      node_args(MVN_REPLAY_EXE, domain, "replay_rt_" + kPid,
                {"--set", "destination_port=" + std::to_string(port), "--set",
                 "end_frame=" + std::to_string(kRealTimeFrames - 1), "--set", "speed=1"}));
  EXPECT_EQ(collect_until_exit(rt, *body, got, milliseconds(30000)), std::optional<int>(0));
  // 2: the rest of the file at 4x real time (480 Hz), each sample split over 3 datagrams
  test::Process fast(node_args(MVN_REPLAY_EXE, domain, "replay_fast_" + kPid,
                               {"--set", "destination_port=" + std::to_string(port), "--set",
                                "start_frame=" + std::to_string(kRealTimeFrames), "--set",
                                "speed=4", "--set", "max_datagram_bytes=300"}));
  EXPECT_EQ(collect_until_exit(fast, *body, got, milliseconds(30000)), std::optional<int>(0));

  // the gateway's own account (UDP on loopback, paced: every datagram)
  const size_t fast_frames = frames - kRealTimeFrames;
  auto h = probe.wait_health(
      gw_name,
      [&](const msg::Health& m) { return counter_or(m, "published", 0) >= primes + frames; },
      milliseconds(10000));
  ASSERT_TRUE(h) << "gateway did not publish every sample";
  EXPECT_EQ(counter_or(*h, "datagrams"), primes + kRealTimeFrames + 3 * fast_frames);
  EXPECT_EQ(counter_or(*h, "samples"), primes + frames);
  EXPECT_EQ(counter_or(*h, "published"), primes + frames);
  EXPECT_EQ(counter_or(*h, "split_samples"), fast_frames);
  EXPECT_EQ(counter_or(*h, "dropped"), 0u);
  EXPECT_EQ(counter_or(*h, "gaps"), 0u);
  EXPECT_EQ(counter_or(*h, "duplicates"), 0u);
  EXPECT_EQ(counter_or(*h, "out_of_order"), 0u);

  // what a reader of operator/body_pose sees: best effort, so not necessarily every frame, but
  // nearly all of them once matched, in order, each reproducing its BVH frame
  test::eventually(
      [&] {
        collect(*body, got, milliseconds(0));
        return static_cast<size_t>(
                   std::count_if(got.begin(), got.end(), [](const msg::BodyPose& m) {
                     return m.sample_counter() < kPrimeCounter;
                   })) >= frames;
      },
      milliseconds(3000));
  drop_primes(got);
  ASSERT_GE(got.size(), frames - frames / 100)
      << "more than 1 % of the BodyPose samples lost on loopback";
  ASSERT_FALSE(got.empty());
  double max_rot = 0, max_pos = 0;
  int64_t prev_stamp = 0;
  size_t rt_first = got.size(), rt_last = 0;  // indices in got of the first / last real-time frame
  for (size_t i = 0; i < got.size(); ++i) {
    const auto& m = got[i];
    const size_t frame = m.sample_counter();
    ASSERT_LT(frame, frames);
    if (i > 0) {
      ASSERT_GT(frame, got[i - 1].sample_counter()) << "in order, no duplicates";
    }
    if (frame < kRealTimeFrames) {
      rt_first = std::min(rt_first, i);
      rt_last = i;
    }
    ASSERT_EQ(m.segments().size(), 23u);
    EXPECT_EQ(m.character_id(), 0u);
    EXPECT_EQ(m.header().frame_id(), "mvn_world");
    EXPECT_EQ(m.time_code_ms(), static_cast<uint32_t>(std::llround(static_cast<double>(frame) *
                                                                   bvh->frame_time_s() * 1000)));
    EXPECT_GE(m.header().source_stamp_ns(), prev_stamp);
    EXPECT_GE(m.header().source_stamp_ns(), wall_start);
    EXPECT_LE(m.header().source_stamp_ns(), m.header().publish_stamp_ns());
    prev_stamp = m.header().source_stamp_ns();
    auto expected = motion::mvn_segments(*bvh, bvh->pose(frame));
    ASSERT_TRUE(expected);
    for (size_t s = 0; s < 23; ++s) {
      const auto& seg = m.segments()[s];
      ASSERT_EQ(seg.id(), motion::kMvnSegments[s].id);
      const Eigen::Quaterniond q(seg.orientation().w(), seg.orientation().x(),
                                 seg.orientation().y(), seg.orientation().z());
      const Eigen::Vector3d p(seg.position().x(), seg.position().y(), seg.position().z());
      max_rot = std::max(max_rot, q.angularDistance((*expected)[s].orientation));
      max_pos = std::max(max_pos, (p - (*expected)[s].position_m).norm());
    }
  }
  EXPECT_LT(max_rot, kOrientationTolRad);
  EXPECT_LT(max_pos, kPositionTolM);
  // the real-time part took real time: frame k cannot arrive before (k - j)/120 s after frame j
  ASSERT_LT(rt_first, rt_last) << "real-time frames received";
  ASSERT_LT(rt_last + 1, got.size()) << "4x frames received";
  const double rt_frames =
      static_cast<double>(got[rt_last].sample_counter() - got[rt_first].sample_counter());
  const double rt_span_s = static_cast<double>(got[rt_last].header().source_stamp_ns() -
                                               got[rt_first].header().source_stamp_ns()) /
                           1e9;
  EXPECT_GE(rt_span_s, 0.98 * rt_frames * bvh->frame_time_s());
  const double fast_frames_got =
      static_cast<double>(got.back().sample_counter() - got[rt_last + 1].sample_counter());
  const double fast_span_s = static_cast<double>(got.back().header().source_stamp_ns() -
                                                 got[rt_last + 1].header().source_stamp_ns()) /
                             1e9;
  std::printf(
      "%zu of %zu frames received; orientation error max %.3g rad, position error max %.3g m x 23 "
      "segments; "
      "real-time part %.3f s (%.1f Hz), 4x part %.3f s (%.1f Hz)\n",
      got.size(), frames, max_rot, max_pos, rt_span_s, rt_frames / rt_span_s, fast_span_s,
      fast_frames_got / fast_span_s);
  RecordProperty("max_orientation_error_rad", std::to_string(max_rot));
  RecordProperty("max_position_error_m", std::to_string(max_pos));

  gw.signal(SIGTERM);
  EXPECT_EQ(gw.wait(milliseconds(2000)), std::optional<int>(0));
}

TEST(MvnGatewayProcessTest, ReportsStaleWhenTheStreamStopsAndOkWhenItResumes) {
  const int domain = test::domain_for(1);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  const std::string gw_name = "gw_stale_" + kPid;
  test::Process gw(gateway_args(domain, gw_name, {"--set", "stale_timeout_s=0.3"}));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0);
  auto replay = [&](int first, int last) {
    return std::make_unique<test::Process>(node_args(
        MVN_REPLAY_EXE, domain, "replay_stale_" + kPid + "_" + std::to_string(first),
        {"--set", "destination_port=" + std::to_string(port), "--set",
         "start_frame=" + std::to_string(first), "--set", "end_frame=" + std::to_string(last)}));
  };
  auto a = replay(0, 179);  // 1.5 s
  auto ok = probe.wait_health(
      gw_name,
      [](const msg::Health& m) {
        return m.status() == msg::STATUS_OK && counter_or(m, "samples", 0) > 0;
      },
      milliseconds(15000));
  ASSERT_TRUE(ok) << "never OK while streaming";
  const uint64_t stale_before = counter_or(*ok, "stale");
  EXPECT_EQ(a->wait(milliseconds(15000)), std::optional<int>(0));
  auto stale = probe.wait_health(
      gw_name,
      [](const msg::Health& m) {
        return m.status() == msg::STATUS_STALE && counter_or(m, "samples", 0) == 180;
      },
      milliseconds(5000));
  ASSERT_TRUE(stale) << "no STATUS_STALE after the stream stopped";
  EXPECT_EQ(counter_or(*stale, "stale"), stale_before + 1);
  EXPECT_FALSE(stale->last_error().empty()) << "the stale status carries its reason";
  EXPECT_EQ(stale->state(), msg::LIFECYCLE_ACTIVE)
      << "stale is a status, the gateway keeps running";

  auto b = replay(180, 299);
  auto resumed = probe.wait_health(
      gw_name,
      [](const msg::Health& m) {
        return m.status() == msg::STATUS_OK && counter_or(m, "samples", 0) > 180;
      },
      milliseconds(15000));
  EXPECT_TRUE(resumed) << "not OK again when the stream resumed";
  EXPECT_EQ(b->wait(milliseconds(15000)), std::optional<int>(0));
  gw.signal(SIGTERM);
  EXPECT_EQ(gw.wait(milliseconds(2000)), std::optional<int>(0));
}

class MvnVendorTest : public testing::TestWithParam<const char*> {};

TEST_P(MvnVendorTest, SigtermWhileStreamingExitsZeroWithinOneSecond) {
  const std::string vendor = GetParam();
  const int domain = test::domain_for(vendor == "fast" ? 0 : 1);
  Probe probe(domain, vendor);
  ASSERT_TRUE(probe.ok());
  const std::string gw_name = "gw_term_" + kPid;
  test::Process gw(gateway_args(domain, gw_name, {"--set", "dds.vendor=" + vendor}));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0);
  // 2 s of the file, looped: the replay converts every frame it plays before it starts (all 2752
  // took longer than the wait under ASan on a loaded machine); streaming is waited for once it runs
  const std::string replay_name = "replay_term_" + kPid;
  test::Process replay(
      node_args(MVN_REPLAY_EXE, domain, replay_name,
                {"--set", "destination_port=" + std::to_string(port), "--set", "loop=true", "--set",
                 "end_frame=239", "--set", "dds.vendor=" + vendor}));
  ASSERT_TRUE(probe.wait_health(
      replay_name, [](const msg::Health& m) { return m.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(60000)))
      << "replay not active";
  ASSERT_TRUE(probe.wait_health(
      gw_name, [](const msg::Health& m) { return counter_or(m, "samples", 0) > 60; },
      milliseconds(15000)));
  const int64_t t0 = mono_now_ns();
  gw.signal(SIGTERM);
  const auto code = gw.wait(milliseconds(1000));
  ASSERT_TRUE(code.has_value()) << "no exit within 1 s of SIGTERM";
  EXPECT_EQ(*code, 0);
  RecordProperty("sigterm_exit_ms", std::to_string((mono_now_ns() - t0) / 1'000'000));
  EXPECT_TRUE(probe.wait_health(
      gw_name, [](const msg::Health& m) { return m.state() == msg::LIFECYCLE_FINALIZED; },
      milliseconds(2000)))
      << "no final health";
  replay.signal(SIGTERM);
  EXPECT_EQ(replay.wait(milliseconds(1000)), std::optional<int>(0))
      << "the replay also stops cleanly";
}

INSTANTIATE_TEST_SUITE_P(Vendors, MvnVendorTest, testing::Values("fast", "cyclone"));

TEST(MvnGatewayProcessTest, MalformedDatagramsAreCountedByReasonAndTheGatewayKeepsWorking) {
  const int domain = test::domain_for(1);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  const std::string gw_name = "gw_bad_" + kPid;
  test::Process gw(gateway_args(domain, gw_name, {"--set", "stale_timeout_s=5"}));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0);
  TestSocket tx;
  ASSERT_TRUE(tx.bound());

  std::map<std::string, uint64_t> expected;
  uint64_t sent = 0;
  for (const auto& m : mvn_gateway::malformed_cases()) {
    ASSERT_TRUE(tx.send_to(port, m.bytes)) << m.name;
    ++expected[mvn_gateway::to_string(m.reason)];
    ++sent;
  }
  std::mt19937 rng(1234);
  for (int i = 0; i < 200; ++i) {  // garbage: never starts with 'M'
    Bytes b(rng() % 1500);
    for (auto& x : b) x = static_cast<uint8_t>(rng());
    if (!b.empty() && b[0] == 'M') b[0] = 'X';
    ASSERT_TRUE(tx.send_to(port, b));
    ++expected[b.size() < 24 ? "too_short" : "bad_magic"];
    ++sent;
  }
  constexpr uint32_t kValid = 50;
  for (uint32_t k = 0; k < kValid; ++k) {  // then a healthy stream
    ASSERT_TRUE(tx.send_to(port, mvn_test::quat_pose(1000 + k).bytes()));
    ++sent;
  }
  auto h = probe.wait_health(
      gw_name, [&](const msg::Health& m) { return counter_or(m, "datagrams", 0) >= sent; },
      milliseconds(10000));
  ASSERT_TRUE(h) << "the gateway did not account for every datagram";
  EXPECT_EQ(counter_or(*h, "datagrams"), sent);
  EXPECT_EQ(counter_or(*h, "samples"), kValid);
  EXPECT_EQ(counter_or(*h, "published"), kValid);
  uint64_t dropped = 0;
  for (size_t r = 0; r < mvn_gateway::kDropReasonCount; ++r) {
    const std::string name = mvn_gateway::to_string(static_cast<mvn_gateway::DropReason>(r));
    EXPECT_EQ(counter_or(*h, "dropped_" + name), expected[name]) << name;
    dropped += expected[name];
  }
  EXPECT_EQ(counter_or(*h, "dropped"), dropped);
  EXPECT_EQ(h->status(), msg::STATUS_DEGRADED) << "recent drops degrade the status";
  EXPECT_FALSE(gw.wait(milliseconds(0)).has_value()) << "the gateway is still running";
  gw.signal(SIGTERM);
  EXPECT_EQ(gw.wait(milliseconds(1000)), std::optional<int>(0));
}

// Senders outside allowed_sources (default: loopback) and mvn_host are dropped before decoding,
// counted apart; the configured MVN host is accepted.
TEST(MvnGatewayProcessTest, OnlyAllowedSendersAreDecoded) {
  const int domain = test::domain_for(1);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  const std::string gw_name = "gw_src_" + kPid;
  test::Process gw(gateway_args(domain, gw_name,
                                {"--set", "allowed_sources=[127.0.0.1]", "--set",
                                 "mvn_host=127.0.0.5", "--set", "stale_timeout_s=5"}));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0);
  TestSocket stranger(0, 0x7f000002);  // 127.0.0.2
  TestSocket mvn_pc(0, 0x7f000005);    // 127.0.0.5, the mvn_host
  ASSERT_TRUE(stranger.bound() && mvn_pc.bound());
  for (uint32_t k = 0; k < 30; ++k)
    ASSERT_TRUE(stranger.send_to(port, mvn_test::quat_pose(k).bytes()));
  for (uint32_t k = 0; k < 20; ++k)
    ASSERT_TRUE(mvn_pc.send_to(port, mvn_test::quat_pose(100 + k).bytes()));
  auto h = probe.wait_health(
      gw_name,
      [](const msg::Health& m) {
        return counter_or(m, "dropped_source", 0) >= 30 && counter_or(m, "published", 0) >= 20;
      },
      milliseconds(10000));
  ASSERT_TRUE(h) << "dropped_source "
                 << counter_or(probe.latest(gw_name).value_or(msg::Health{}), "dropped_source", 0);
  EXPECT_EQ(counter_or(*h, "dropped_source"), 30u);
  EXPECT_EQ(counter_or(*h, "published"), 20u) << "only the MVN host's poses";
  EXPECT_EQ(counter_or(*h, "datagrams"), 20u) << "the stranger's never reach the decoder";
  EXPECT_GE(counter_or(*h, "dropped"), 30u);
}

// A second sender (allowed, e.g. a replay left running on the operator PC, or a spoofer on an
// allowed address) sends one pose of the same suit with a sample counter ~999 ahead. With one
// decoder for all senders that blanked the next ~999 real samples as "old"; per sender, the real
// stream keeps publishing every sample and the other sender's pose is dropped while the real one
// streams the character.
TEST(MvnGatewayProcessTest, AnotherSenderCannotBlankTheStream) {
  const int domain = test::domain_for(1);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  const std::string gw_name = "gw_spoof_" + kPid;
  test::Process gw(gateway_args(domain, gw_name, {"--set", "stale_timeout_s=5"}));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0);
  TestSocket real;
  TestSocket spoofer(0, 0x7f000003);  // 127.0.0.3: inside the default 127.0.0.0/8
  ASSERT_TRUE(real.bound() && spoofer.bound());
  constexpr uint32_t kFirst = 5000, kBefore = 20, kAfter = 200;
  for (uint32_t k = 0; k < kBefore; ++k)
    ASSERT_TRUE(real.send_to(port, mvn_test::quat_pose(kFirst + k).bytes()));
  ASSERT_TRUE(probe.wait_health(
      gw_name, [&](const msg::Health& m) { return counter_or(m, "published", 0) >= kBefore; },
      milliseconds(10000)));
  ASSERT_TRUE(spoofer.send_to(port, mvn_test::quat_pose(kFirst + kBefore + 999).bytes()));
  ASSERT_TRUE(probe.wait_health(
      gw_name, [&](const msg::Health& m) { return counter_or(m, "dropped_other_source", 0) >= 1; },
      milliseconds(10000)));
  for (uint32_t k = kBefore; k < kBefore + kAfter; ++k)
    ASSERT_TRUE(real.send_to(port, mvn_test::quat_pose(kFirst + k).bytes()));
  auto h = probe.wait_health(
      gw_name,
      [&](const msg::Health& m) { return counter_or(m, "datagrams", 0) >= kBefore + kAfter + 1; },
      milliseconds(10000));
  ASSERT_TRUE(h);
  EXPECT_EQ(counter_or(*h, "published"), kBefore + kAfter) << "every real sample published";
  EXPECT_EQ(counter_or(*h, "dropped_other_source"), 1u);
  EXPECT_EQ(counter_or(*h, "out_of_order"), 0u) << "no real sample was taken for an old one";
  EXPECT_EQ(counter_or(*h, "sources"), 2u);
}

// Two suits stream into one gateway at once (same port, different character ids, one split).
// With character_id=-1 each is published with its own id and its own motion; with a filter, only
// the chosen one is, and the other is counted as filtered.
class MvnMultiCharacterTest : public testing::TestWithParam<int> {};

TEST_P(MvnMultiCharacterTest, TwoSuitsNeverOverwriteEachOther) {
  const int filter = GetParam();
  const int domain = test::domain_for(filter < 0 ? 0 : 1);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  auto body = probe.participant->reader<msg::BodyPose>("operator/body_pose", deep_best_effort());
  const std::string gw_name = "gw_multi_" + kPid;
  test::Process gw(
      gateway_args(domain, gw_name, {"--set", "character_id=" + std::to_string(filter)}));
  const uint16_t port = active_port(probe, gw_name);
  ASSERT_NE(port, 0);
  const size_t primes = prime_until_received(
      port, *body, filter < 0 ? 0 : static_cast<uint8_t>(filter), milliseconds(20000));
  ASSERT_GT(primes, 0u) << "no BodyPose reached the probe";
  constexpr int kFrames = 240;
  // suit 0 plays frames 0..239, suit 3 frames 1000..1239 split in 3 datagrams, both at 2x
  auto suit = [&](int character, int first, const char* max_bytes) {
    return std::make_unique<test::Process>(
        node_args(MVN_REPLAY_EXE, domain, "suit" + std::to_string(character) + "_" + kPid,
                  {"--set", "destination_port=" + std::to_string(port), "--set",
                   "character_id=" + std::to_string(character), "--set",
                   "start_frame=" + std::to_string(first), "--set",
                   "end_frame=" + std::to_string(first + kFrames - 1), "--set", "speed=2", "--set",
                   std::string("max_datagram_bytes=") + max_bytes}));
  };
  auto a = suit(0, 0, "1472");
  auto b = suit(3, 1000, "300");
  std::vector<msg::BodyPose> got;
  EXPECT_EQ(collect_until_exit(*a, *body, got, milliseconds(30000)), std::optional<int>(0));
  EXPECT_EQ(collect_until_exit(*b, *body, got, milliseconds(30000)), std::optional<int>(0));
  const size_t want = filter < 0 ? 2 * kFrames : kFrames;

  auto h = probe.wait_health(
      gw_name,
      [&](const msg::Health& m) { return counter_or(m, "samples", 0) >= primes + 2u * kFrames; },
      milliseconds(10000));
  ASSERT_TRUE(h);
  EXPECT_EQ(counter_or(*h, "published"), primes + want);
  EXPECT_EQ(counter_or(*h, "filtered"), 2 * kFrames - want);
  EXPECT_EQ(counter_or(*h, "dropped"), 0u);
  EXPECT_EQ(counter_or(*h, "gaps"), 0u) << "each suit's counter is tracked on its own";
  // best effort: nearly every published pose, each in its suit's order
  test::eventually(
      [&] {
        collect(*body, got, milliseconds(0));
        return static_cast<size_t>(
                   std::count_if(got.begin(), got.end(), [](const msg::BodyPose& m) {
                     return m.sample_counter() < kPrimeCounter;
                   })) >= want;
      },
      milliseconds(3000));
  drop_primes(got);
  ASSERT_GE(got.size(), want - want / 50)
      << "more than 2 % of the BodyPose samples lost on loopback";

  auto bvh = motion::Bvh::load(kBvh);
  ASSERT_TRUE(bvh);
  std::map<uint32_t, uint32_t> next{{0, 0}, {3, 1000}};  // lowest counter still allowed per suit
  for (const auto& m : got) {
    ASSERT_TRUE(m.character_id() == 0 || m.character_id() == 3) << m.character_id();
    if (filter >= 0) {
      ASSERT_EQ(m.character_id(), static_cast<uint32_t>(filter));
    }
    EXPECT_GE(m.sample_counter(), next[m.character_id()])
        << "character " << m.character_id() << ": in order";
    EXPECT_LT(m.sample_counter(), (m.character_id() == 0 ? 0u : 1000u) + kFrames);
    next[m.character_id()] = m.sample_counter() + 1;
    auto expected = motion::mvn_segments(*bvh, bvh->pose(m.sample_counter()));
    ASSERT_TRUE(expected);
    ASSERT_EQ(m.segments().size(), 23u);
    for (size_t s = 0; s < 23; ++s) {
      const auto& o = m.segments()[s].orientation();
      const Eigen::Quaterniond q(o.w(), o.x(), o.y(), o.z());
      ASSERT_LT(q.angularDistance((*expected)[s].orientation), kOrientationTolRad)
          << "character " << m.character_id() << " carries another suit's pose";
    }
  }
  gw.signal(SIGTERM);
  EXPECT_EQ(gw.wait(milliseconds(2000)), std::optional<int>(0));
}

INSTANTIATE_TEST_SUITE_P(Filters, MvnMultiCharacterTest, testing::Values(-1, 3),
                         [](const testing::TestParamInfo<int>& i) {
                           return i.param < 0 ? std::string("All")
                                              : "Only" + std::to_string(i.param);
                         });

// Reads a capture file straight from its documented format
// (tools/replay/include/mimic/replay/capture.hpp).
struct CaptureFile {
  bool ok = false;
  uint16_t version = 0, header_size = 0;
  uint32_t content = 0;
  int64_t start_wall_ns = 0;
  std::vector<std::pair<uint64_t, Bytes>> records;
};
uint64_t le(const uint8_t* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
CaptureFile read_capture(const std::string& path) {
  CaptureFile c;
  std::ifstream f(path, std::ios::binary);
  const Bytes all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (all.size() < 32 || std::string(all.begin(), all.begin() + 8) != "MIMICCAP") return c;
  c.version = static_cast<uint16_t>(le(&all[8], 2));
  c.header_size = static_cast<uint16_t>(le(&all[10], 2));
  c.content = static_cast<uint32_t>(le(&all[12], 4));
  c.start_wall_ns = static_cast<int64_t>(le(&all[16], 8));
  size_t pos = c.header_size;
  while (pos + 16 <= all.size()) {
    const uint64_t t = le(&all[pos], 8);
    const auto n = static_cast<size_t>(le(&all[pos + 8], 4));
    if (pos + 16 + n > all.size()) return c;
    c.records.emplace_back(t, Bytes(all.begin() + static_cast<long>(pos + 16),
                                    all.begin() + static_cast<long>(pos + 16 + n)));
    pos += 16 + n;
  }
  c.ok = pos == all.size();
  return c;
}

TEST(MvnReplayProcessTest, RecordedCaptureReplaysBitExactWithItsTiming) {
  const int domain = test::domain_for(0);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  const std::string path = testing::TempDir() + "/mvn_capture_" + kPid + ".mvncap";
  constexpr size_t kCount = 240;
  const std::string rec_name = "rec_" + kPid;
  test::Process rec(
      node_args(MVN_REPLAY_EXE, domain, rec_name,
                {"--set", "mode=record", "--set", "record_port=0", "--set", "capture_file=" + path,
                 "--set", "record_count=" + std::to_string(kCount)}));
  const uint16_t port = active_port(probe, rec_name);
  ASSERT_NE(port, 0) << "recorder not active";

  // what a session looks like: valid MVN samples, then anything at all (sizes 0..60000)
  std::mt19937 rng(99);
  std::vector<Bytes> sent;
  for (size_t i = 0; i < kCount; ++i) {
    Bytes b;
    switch (i % 4) {
      case 0: b = mvn_test::quat_pose(static_cast<uint32_t>(i)).bytes(); break;
      case 1: b.resize(rng() % 1400); break;
      case 2: b.resize(rng() % 64); break;
      default: b.resize(rng() % 9000); break;
    }
    if (i == 5) b.clear();        // an empty datagram is a datagram too
    if (i == 7) b.resize(60000);  // and so is a huge one
    for (size_t k = (i % 4 == 0 ? b.size() : 0); k < b.size(); ++k)
      b[k] = static_cast<uint8_t>(rng());
    sent.push_back(std::move(b));
  }
  TestSocket tx;
  const int64_t send_t0 = mono_now_ns();
  for (size_t i = 0; i < kCount; ++i) {
    ASSERT_TRUE(tx.send_to(port, sent[i])) << i;
    std::this_thread::sleep_for(
        std::chrono::microseconds(rng() % 8000));  // irregular pacing to reproduce
  }
  const double send_span_s = static_cast<double>(mono_now_ns() - send_t0) / 1e9;
  ASSERT_EQ(rec.wait(milliseconds(10000)), std::optional<int>(0))
      << "the recorder stops after record_count";

  const CaptureFile cap = read_capture(path);
  ASSERT_TRUE(cap.ok) << "capture file does not follow its format";
  EXPECT_EQ(cap.version, 1);
  EXPECT_EQ(cap.header_size, 32);
  EXPECT_EQ(cap.content, 1u);
  EXPECT_NEAR(static_cast<double>(cap.start_wall_ns), static_cast<double>(wall_now_ns()), 120e9);
  ASSERT_EQ(cap.records.size(), kCount);
  for (size_t i = 0; i < kCount; ++i) {
    EXPECT_EQ(cap.records[i].second, sent[i]) << "record " << i;
    if (i > 0) {
      EXPECT_GE(cap.records[i].first, cap.records[i - 1].first);
    }
  }
  const double rec_span_s =
      static_cast<double>(cap.records.back().first - cap.records.front().first) / 1e9;
  EXPECT_NEAR(rec_span_s, send_span_s, 0.25 * send_span_s)
      << "recorded timing follows the arrivals";

  // replay at 2x into a socket of ours: every datagram, in order, bit-exact
  TestSocket rx;
  ASSERT_TRUE(rx.bound());
  test::Process play(
      node_args(MVN_REPLAY_EXE, domain, "play_" + kPid,
                {"--set", "capture_file=" + path, "--set",
                 "destination_port=" + std::to_string(rx.port()), "--set", "speed=2"}));
  int64_t first_ns = 0, last_ns = 0;
  for (size_t i = 0; i < kCount; ++i) {
    auto got = rx.receive(milliseconds(10000));
    ASSERT_TRUE(got.has_value()) << "datagram " << i << " not replayed";
    if (i == 0) first_ns = mono_now_ns();
    last_ns = mono_now_ns();
    ASSERT_EQ(*got, sent[i]) << "datagram " << i << " differs";
  }
  EXPECT_EQ(play.wait(milliseconds(10000)), std::optional<int>(0));
  const double play_span_s = static_cast<double>(last_ns - first_ns) / 1e9;
  EXPECT_GE(play_span_s, 0.95 * rec_span_s / 2)
      << "speed 2 replays no faster than half the recorded time";
  std::printf(
      "capture: %zu datagrams, sent over %.3f s, recorded span %.3f s, replayed at 2x in %.3f s\n",
      kCount, send_span_s, rec_span_s, play_span_s);
  std::remove(path.c_str());
}

TEST(MvnReplayProcessTest, SkeletonSourcePublishesTheMvn23JointsOfEachFrame) {
  const int domain = test::domain_for(1);
  Probe probe(domain);
  ASSERT_TRUE(probe.ok());
  auto skel = probe.participant->reader<msg::Skeleton>("operator/skeleton", deep_best_effort());
  constexpr size_t kFrames = 240;
  test::Process play(
      node_args(MVN_REPLAY_EXE, domain, "skel_" + kPid,
                {"--set", "sources=[skeleton]", "--set", "end_frame=" + std::to_string(kFrames - 1),
                 "--set", "speed=4", "--set", "wait_for_readers_s=10"}));
  std::vector<msg::Skeleton> got;
  EXPECT_EQ(collect_until_exit(play, *skel, got, milliseconds(30000)), std::optional<int>(0));
  const int64_t deadline = mono_now_ns() + 2'000'000'000LL;
  while (got.size() < kFrames && mono_now_ns() < deadline) collect(*skel, got, milliseconds(20));
  // best effort: the very first samples may precede the reader's side of the match
  ASSERT_GE(got.size(), kFrames - 10);
  auto bvh = motion::Bvh::load(kBvh);
  ASSERT_TRUE(bvh);
  for (const auto& m : got) {
    EXPECT_EQ(m.joint_set(), "MVN_23");
    EXPECT_EQ(m.header().frame_id(), "mvn_world");
    EXPECT_EQ(m.persons_in_view(), 1u);
    ASSERT_EQ(m.joints().size(), 23u);
    const size_t frame = m.header().seq() - 1;  // one skeleton per frame, from frame 0
    ASSERT_LT(frame, kFrames);
    auto expected = motion::mvn_segments(*bvh, bvh->pose(frame));
    ASSERT_TRUE(expected);
    for (size_t j = 0; j < 23; ++j) {
      const auto& joint = m.joints()[j];
      EXPECT_EQ(joint.id(), j);
      EXPECT_TRUE(joint.present());
      const Eigen::Vector3d p(joint.position().x(), joint.position().y(), joint.position().z());
      EXPECT_LT((p - (*expected)[j].position_m).norm(), 1e-12);
    }
  }
}

// ---- configuration and start-up -----------------------------------------------------------------

// The shipped config files are checked against --print-config by
// tests/integration/shipped_config_test.

TEST(MvnConfigTest, BadValuesExitWithTheBadConfigCodeAndNameTheKey) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{MVN_GATEWAY_EXE, "--set", "port=70000"}, "port"},
      {{MVN_GATEWAY_EXE, "--set", "position_unit=inch"}, "position_unit"},
      {{MVN_GATEWAY_EXE, "--set", "allowed_sources=[10.0.0.0/33]"}, "allowed_sources"},
      {{MVN_GATEWAY_EXE, "--set", "allowed_sources=[10.0.0.1/8]"}, "allowed_sources"},
      {{MVN_GATEWAY_EXE, "--set", "mvn_host=mvn-pc"}, "mvn_host"},
      {{MVN_GATEWAY_EXE, "--set", "bind_address=localhost", "--set",
        "dds.domain_id=" + std::to_string(test::domain_for(0))},
       "bind_address"},
      {{MVN_REPLAY_EXE, "--set", "sources=[rgbd_camera]", "--set",
        "dds.domain_id=" + std::to_string(test::domain_for(0))},
       "pose_estimator"},
      {{MVN_REPLAY_EXE, "--set", "end_frame=99999", "--set",
        "dds.domain_id=" + std::to_string(test::domain_for(0))},
       "end_frame"},
  };
  for (const auto& [argv, key] : cases) {
    test::Process p(argv, {}, true);
    EXPECT_EQ(p.wait(milliseconds(15000)), std::optional<int>(2)) << argv.back();
    EXPECT_NE(p.output().find(key), std::string::npos) << p.output();
  }
}

TEST(MvnConfigTest, PortAlreadyInUseIsAStartFailure) {
  TestSocket busy;
  ASSERT_TRUE(busy.bound());
  test::Process p({MVN_GATEWAY_EXE, "--set", "bind_address=127.0.0.1", "--set",
                   "port=" + std::to_string(busy.port()), "--set",
                   "dds.domain_id=" + std::to_string(test::domain_for(1))},
                  {}, true);
  EXPECT_EQ(p.wait(milliseconds(15000)), std::optional<int>(3));
}

}  // namespace
}  // namespace mimic
