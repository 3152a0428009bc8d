// headset_gateway as a real process, observed through a probe participant (operator/headset,
// mimic/health) and exit codes: the OpenHMD null headset, the UDP stream with valid and malformed
// datagrams, the sender tool end to end, configuration errors and SIGTERM.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <thread>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/headset_gateway/frames.hpp"
#include "mimic/headset_gateway/packet.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::headset_gateway {
namespace {

using std::chrono::milliseconds;
constexpr double kPi = 3.14159265358979323846;

// Domain: test::domain_for(); every test also gets its own topic namespace, so parallel runs never
// cross.
std::string unique_namespace() {
  static int n = 0;
  return "hs" + std::to_string(getpid()) + "_" + std::to_string(++n);
}

struct Probe : test::HealthProbe {
  explicit Probe(const std::string& vendor = "fast")
      : HealthProbe(test::domain_for(), unique_namespace(), vendor, "probe") {
    if (!ok()) throw std::runtime_error("probe participant");
    poses = participant->reader<msg::HeadsetPose>("operator/headset", dds::Qos::sensor_stream());
  }
  std::vector<std::string> gateway_args(const std::string& vendor,
                                        std::vector<std::string> extra) const {
    return args(HEADSET_GATEWAY_EXE, vendor, std::move(extra));
  }
  // The first health report (of any process) satisfying pred; tick runs between polls.
  std::optional<msg::Health> wait_health(const std::function<bool(const msg::Health&)>& pred,
                                         milliseconds timeout,
                                         const std::function<void()>& tick = {}) {
    return wait_any_health(pred, timeout, tick);
  }
  std::optional<msg::HeadsetPose> wait_pose(
      const std::function<bool(const msg::HeadsetPose&)>& pred, milliseconds timeout,
      const std::function<void()>& tick = {}) {
    return wait_sample(*poses, pred, timeout, tick);
  }
  std::unique_ptr<dds::Reader<msg::HeadsetPose>> poses;
};

using test::counter;
uint64_t counter_or0(const msg::Health& h, const std::string& name) {
  return test::counter_or(h, name, 0);
}

bool near(const msg::Quaternion& q, const Quat& e, double tol) {
  // q and -q are the same rotation
  const double d = std::fabs(q.w() * e.w + q.x() * e.x + q.y() * e.y + q.z() * e.z);
  return std::fabs(d - 1.0) < tol;
}

// Exits 0 within 1 s of SIGTERM.
void expect_clean_sigterm(test::Process& sut) {
  sut.signal(SIGTERM);
  const int64_t t0 = mono_now_ns();
  const auto code = sut.wait(milliseconds(1000));
  ASSERT_TRUE(code.has_value()) << "no exit within 1 s of SIGTERM";
  EXPECT_EQ(*code, 0) << sut.output();
  testing::Test::RecordProperty("sigterm_exit_ms",
                                std::to_string((mono_now_ns() - t0) / 1'000'000));
}

class UdpSender {
 public:
  explicit UdpSender(uint16_t port) {
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    inet_pton(AF_INET, "127.0.0.1", &to_.sin_addr);
  }
  ~UdpSender() { close(fd_); }
  void send(const std::vector<uint8_t>& b) const {
    sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
  }

 private:
  int fd_ = -1;
  sockaddr_in to_{};
};

// ---- OpenHMD ----

class OpenHmdProcessTest : public testing::TestWithParam<const char*> {};

TEST_P(OpenHmdProcessTest, NullHeadsetPublishesTheIdentityPoseInTheOperatorFrame) {
  Probe probe;  // the probe is on Fast DDS; the gateway on the parameter's vendor
  test::Process sut(probe.gateway_args(GetParam(), {"--set", "openhmd.device=HMD Null Device",
                                                    "--set", "rate_hz=50"}),
                    {}, true);
  std::vector<msg::HeadsetPose> got;
  probe.wait_pose(
      [&](const msg::HeadsetPose& m) {
        got.push_back(m);
        return got.size() >= 10;
      },
      milliseconds(20000));
  ASSERT_GE(got.size(), 10u) << sut.output();
  for (size_t i = 0; i < got.size(); ++i) {
    const auto& m = got[i];
    EXPECT_EQ(m.device(), "HMD Null Device");
    EXPECT_EQ(m.header().frame_id(), "operator");
    EXPECT_DOUBLE_EQ(m.orientation().w(), 1.0) << "x,y,z,w -> w,x,y,z";
    EXPECT_DOUBLE_EQ(m.orientation().x(), 0.0);
    EXPECT_DOUBLE_EQ(m.orientation().y(), 0.0);
    EXPECT_DOUBLE_EQ(m.orientation().z(), 0.0);
    EXPECT_FALSE(m.position_valid());
    EXPECT_LT(std::llabs(m.header().source_stamp_ns() - wall_now_ns()), 10'000'000'000LL);
    if (i > 0) {
      EXPECT_GT(m.header().seq(), got[i - 1].header().seq());
    }
  }
  const auto h = probe.wait_health(
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && counter_or0(x, "published") > 0;
      },
      milliseconds(5000));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->node_name(), "headset_gateway");
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  EXPECT_EQ(h->pid(), static_cast<uint32_t>(sut.pid()));
  expect_clean_sigterm(sut);
}

INSTANTIATE_TEST_SUITE_P(Vendors, OpenHmdProcessTest, testing::Values("fast", "cyclone"));

// ---- UDP ----

// Starts a UDP gateway on an ephemeral port and returns the port it reports in its health.
uint16_t start_udp_gateway(Probe& probe, std::optional<test::Process>& sut,
                           std::vector<std::string> extra) {
  std::vector<std::string> args{"--set", "source=udp", "--set", "udp.port=0"};
  args.insert(args.end(), extra.begin(), extra.end());
  sut.emplace(probe.gateway_args("fast", args), std::vector<std::string>{}, true);
  const auto h = probe.wait_health(
      [](const msg::Health& x) { return counter_or0(x, "udp_port") > 0; }, milliseconds(20000));
  if (!h) return 0;
  return static_cast<uint16_t>(counter_or0(*h, "udp_port"));
}

Packet valid_packet(uint32_t seq, SourceFrame frame, const Quat& q_op) {
  Packet p;
  p.sequence = seq;
  p.frame = frame;
  const Quat q = from_operator(q_op, frame);
  p.orientation_wxyz = {static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y),
                        static_cast<float>(q.z)};
  return p;
}

TEST(UdpProcessTest, ConvertsValidDatagramsCountsMalformedOnesAndReportsStaleness) {
  Probe probe;
  std::optional<test::Process> sut;
  const uint16_t port =
      start_udp_gateway(probe, sut, {"--set", "stale_timeout_s=0.3", "--set", "rate_hz=1000"});
  ASSERT_NE(port, 0) << sut->output();
  UdpSender tx(port);

  // Before any datagram: stale.
  auto h = probe.wait_health(
      [](const msg::Health& x) { return x.state() == msg::LIFECYCLE_ACTIVE; }, milliseconds(5000));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->status(), msg::STATUS_STALE);

  // A Unity-frame sample: yaw right 30 deg (Unity +30 about +y), 1.6 m up, 0.2 m forward.
  uint32_t seq = 100;
  Packet p;
  p.frame = SourceFrame::unity;
  p.orientation_wxyz = {static_cast<float>(std::cos(kPi / 12)), 0,
                        static_cast<float>(std::sin(kPi / 12)), 0};
  p.has_position = true;
  p.position_xyz = {0, 1.6f, 0.2f};
  const Quat expected = axis_angle(0, 0, 1, -kPi / 6);
  auto m = probe.wait_pose(
      [&](const msg::HeadsetPose& x) { return near(x.orientation(), expected, 1e-6); },
      milliseconds(10000),
      [&] {
        p.sequence = ++seq;
        tx.send(encode_packet(p));
      });
  ASSERT_TRUE(m.has_value()) << sut->output();
  EXPECT_TRUE(m->position_valid());
  EXPECT_NEAR(m->position().x(), 0.2, 1e-6);
  EXPECT_NEAR(m->position().y(), 0.0, 1e-6);
  EXPECT_NEAR(m->position().z(), 1.6, 1e-6);
  EXPECT_EQ(m->device(), "udp:127.0.0.1");
  EXPECT_EQ(m->header().frame_id(), "operator");
  const auto fresh = probe.wait_health(
      [](const msg::Health& x) { return x.status() == msg::STATUS_OK; }, milliseconds(5000),
      [&] {
        p.sequence = ++seq;
        tx.send(encode_packet(p));
      });
  ASSERT_TRUE(fresh.has_value());
  const uint64_t accepted_before = counter_or0(*fresh, "accepted");

  // One of each malformation (nothing may crash the gateway).
  const auto good = encode_packet(valid_packet(seq, SourceFrame::operator_, Quat{}));
  tx.send(std::vector<uint8_t>(good.begin(), good.begin() + 10));  // bad_size
  auto huge = good;
  huge.resize(3000, 0);
  tx.send(huge);                            // bad_size (larger than the receive buffer)
  tx.send(std::vector<uint8_t>(40, 0xAB));  // bad_magic
  auto b = good;
  b[1] = 'X';
  tx.send(b);  // bad_magic (2)
  b = good;
  b[4] = 7;
  tx.send(b);  // bad_version
  b = good;
  b[6] = 9;
  tx.send(b);  // bad_header
  Packet bad = valid_packet(seq + 1, SourceFrame::operator_, Quat{});
  bad.orientation_wxyz[1] = std::numeric_limits<float>::quiet_NaN();
  tx.send(encode_packet(bad));  // non_finite
  bad.orientation_wxyz = {2, 0, 0, 0};
  tx.send(encode_packet(bad));  // non_unit
  tx.send(good);                // seq_duplicate (== last accepted)
  tx.send(
      encode_packet(valid_packet(seq - 5, SourceFrame::operator_, Quat{})));  // seq_out_of_order
  seq += 4;                                                                   // 3 missing
  Packet almost = valid_packet(seq, SourceFrame::operator_, Quat{});
  almost.orientation_wxyz = {1.004f, 0, 0, 0};
  tx.send(encode_packet(almost));  // normalised, accepted

  auto keep_sending = [&] {
    tx.send(encode_packet(valid_packet(++seq, SourceFrame::operator_, Quat{})));
    std::this_thread::sleep_for(milliseconds(5));  // pacing of the sender, not an oracle
  };
  h = probe.wait_health(
      [](const msg::Health& x) {
        return counter_or0(x, "normalised") == 1 && x.status() == msg::STATUS_DEGRADED;
      },
      milliseconds(5000), keep_sending);
  ASSERT_TRUE(h.has_value()) << "counters and DEGRADED status after malformed datagrams";
  EXPECT_EQ(counter_or0(*h, "bad_size"), 2u);
  EXPECT_EQ(counter_or0(*h, "bad_magic"), 2u);
  EXPECT_EQ(counter_or0(*h, "bad_version"), 1u);
  EXPECT_EQ(counter_or0(*h, "bad_header"), 1u);
  EXPECT_EQ(counter_or0(*h, "non_finite"), 1u);
  EXPECT_EQ(counter_or0(*h, "non_unit"), 1u);
  EXPECT_EQ(counter_or0(*h, "seq_duplicate"), 1u);
  EXPECT_EQ(counter_or0(*h, "seq_out_of_order"), 1u);
  EXPECT_EQ(counter_or0(*h, "seq_missing"), 3u);
  EXPECT_EQ(counter_or0(*h, "dropped"), 10u);
  EXPECT_GT(counter_or0(*h, "accepted"), accepted_before);

  // Valid samples keep flowing: back to OK once no datagram was rejected for a second.
  h = probe.wait_health([](const msg::Health& x) { return x.status() == msg::STATUS_OK; },
                        milliseconds(5000), keep_sending);
  ASSERT_TRUE(h.has_value());
  // The sender stops: STALE.
  h = probe.wait_health([](const msg::Health& x) { return x.status() == msg::STATUS_STALE; },
                        milliseconds(5000));
  ASSERT_TRUE(h.has_value());
  EXPECT_GE(counter_or0(*h, "stale_events"), 1u);
  EXPECT_NE(h->last_error().find("no valid headset datagram"), std::string::npos)
      << h->last_error();
  expect_clean_sigterm(*sut);
}

TEST(UdpProcessTest, DatagramsFromSendersNotAllowedAreDropped) {
  Probe probe;
  std::optional<test::Process> sut;
  const uint16_t port = start_udp_gateway(probe, sut, {"--set", "udp.allowed_sources=[127.0.0.3]"});
  ASSERT_NE(port, 0) << sut->output();
  UdpSender tx(port);
  uint32_t seq = 0;
  const auto h = probe.wait_health(
      [](const msg::Health& x) { return counter_or0(x, "bad_source") >= 5; }, milliseconds(10000),
      [&] { tx.send(encode_packet(valid_packet(++seq, SourceFrame::operator_, Quat{}))); });
  ASSERT_TRUE(h.has_value()) << sut->output();
  EXPECT_EQ(counter_or0(*h, "accepted"), 0u);
  EXPECT_EQ(counter_or0(*h, "published"), 0u);
  EXPECT_EQ(h->status(), msg::STATUS_STALE);
  EXPECT_FALSE(probe.poses->take_latest().has_value());
  expect_clean_sigterm(*sut);
}

TEST(UdpProcessTest, TheSenderToolDrivesTheGatewayInEveryFrame) {
  struct Case {
    const char* frame;
    std::vector<std::string> pose;
    Quat expected;
  };
  const std::vector<Case> cases{
      {"openxr", {"--yaw-deg", "90"}, axis_angle(0, 0, 1, kPi / 2)},
      {"unity", {"--pitch-deg", "30"}, axis_angle(0, 1, 0, -kPi / 6)},
      {"operator", {"--roll-deg", "20"}, axis_angle(1, 0, 0, kPi / 9)},
  };
  Probe probe;
  std::optional<test::Process> sut;
  const uint16_t port = start_udp_gateway(probe, sut, {});
  ASSERT_NE(port, 0) << sut->output();
  for (const auto& c : cases) {
    SCOPED_TRACE(c.frame);
    std::vector<std::string> argv{HEADSET_UDP_SEND_EXE,
                                  "--port",
                                  std::to_string(port),
                                  "--frame",
                                  c.frame,
                                  "--rate-hz",
                                  "200",
                                  "--count",
                                  "2000",
                                  "--position",
                                  "0.1,0.2,1.5"};
    argv.insert(argv.end(), c.pose.begin(), c.pose.end());
    test::Process sender(argv, {}, true);
    const auto m = probe.wait_pose(
        [&](const msg::HeadsetPose& x) { return near(x.orientation(), c.expected, 1e-6); },
        milliseconds(10000));
    ASSERT_TRUE(m.has_value()) << sender.output();
    EXPECT_TRUE(m->position_valid());
    EXPECT_NEAR(m->position().x(), 0.1, 1e-6);
    EXPECT_NEAR(m->position().y(), 0.2, 1e-6);
    EXPECT_NEAR(m->position().z(), 1.5, 1e-6);
    sender.signal(SIGTERM);
    sender.wait(milliseconds(2000));
  }
  expect_clean_sigterm(*sut);
}

TEST(UdpProcessTest, APortAlreadyInUseIsAStartFailure) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.1", &sa.sin_addr);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  socklen_t len = sizeof sa;
  getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  Probe probe;
  test::Process sut(probe.gateway_args("fast", {"--set", "source=udp", "--set",
                                                "udp.port=" + std::to_string(ntohs(sa.sin_port))}),
                    {}, true);
  EXPECT_EQ(sut.wait(milliseconds(15000)), std::optional<int>(3)) << sut.output();
  EXPECT_NE(sut.output().find("cannot bind"), std::string::npos) << sut.output();
  close(fd);
}

// ---- configuration ----

struct BadConfig {
  std::vector<std::string> args;
  int code;
  std::string names;
};

TEST(HeadsetConfigTest, BadConfigurationExitsWithCode2NamingTheKey) {
  const std::vector<BadConfig> cases{
      {{"--set", "udp.prot=9"}, 2, "udp.prot"},
      {{"--set", "source=bluetooth"}, 2, "source"},
      {{"--set", "rate_hz=0"}, 2, "rate_hz"},
      {{"--set", "udp.stamp=gps"}, 2, "udp.stamp"},
      {{"--set", "source=udp", "--set", "udp.bind_address=localhost:1"}, 2, "udp.bind_address"},
      {{"--set", "udp.allowed_sources=[10.0.0.300]"},
       2,
       "udp.allowed_sources"},  // checked in any mode
      {{"--set", "openhmd.device=No Such Headset"},
       3,
       "HMD Null Device"},  // start-up failure lists devices
  };
  Probe probe;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.names);
    test::Process sut(probe.gateway_args("fast", c.args), {}, true);
    EXPECT_EQ(sut.wait(milliseconds(15000)), std::optional<int>(c.code)) << sut.output();
    EXPECT_NE(sut.output().find(c.names), std::string::npos) << sut.output();
  }
}

// The shipped config file is checked against --print-config by
// tests/integration/shipped_config_test.

}  // namespace
}  // namespace mimic::headset_gateway
