// `mimic monitor` as a real process over DDS: its memory stays bounded however long it runs (the
// latency histogram and the decimated plot traces have a fixed size), the latency figures of its
// JSON summary still come from the stamps, and its velocity / acceleration violations come from
// finite differences of the positions it observes, not from the messages' velocity fields.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "eventually.hpp"
#include "json_file.hpp"
#include "mimic/core/clock.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr int kDomain = 232;  // this folder's DDS domains: 231, 232 (latency_test uses 231)

std::string out_file(const std::string& name) {
  return std::string(MONITOR_TEST_DIR) + "/" + test::topic_namespace() + "_" + name;
}

// VmRSS of a process in kB, -1 when unreadable.
long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

using test::read_json;

bool file_nonempty(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0 && st.st_size > 0;
}

// The monitor is fed JointCommand samples of the four plotted joints as fast as it takes them. The
// old monitor kept 8 bytes of latency and 4 x 16 bytes of plot points per sample (>= 21 MB for the
// 300 000 samples between the two RSS readings); the bounded one grows by far less than the margin.
// Progress is the monitor's own "commands" counter on mimic/health, so nothing depends on speed.
// Both vendors: the RSS is flat (about 27-30 MB over 340 k samples here). Fast DDS readers used to
// keep every cached sample at the type's maximum size (PREALLOCATED_WITH_REALLOC: ~28 KB for a
// JointCommand), so the monitor's 4096-deep queue grew in 40 MB steps with its backlog; the facade
// now sizes them to the data (DYNAMIC_REUSABLE, docs/dds.md).
class MonitorProcess : public ::testing::TestWithParam<std::string> {};

TEST_P(MonitorProcess, MemoryStaysBoundedAndLatencyComesFromTheStamps) {
  const std::string vendor = GetParam();
  const std::string summary = out_file("monitor_" + vendor + ".json"),
                    png = out_file("monitor_" + vendor + ".png");
  std::remove(summary.c_str());
  std::remove(png.c_str());
  auto args = test::node_args(MIMIC_CLI_EXE, vendor, kDomain, test::topic_namespace(),
                              {"--set", "summary_json=" + summary, "--set", "plot_png=" + png});
  args.insert(args.begin() + 1, "monitor");  // `mimic monitor --set ...`
  test::Process sut(args, {}, true);
  ASSERT_TRUE(sut.started());
  dds::DdsConfig cfg;
  cfg.vendor = vendor;
  cfg.domain_id = kDomain;
  cfg.topic_namespace = test::topic_namespace();
  auto p = dds::Participant::create(cfg, "monitor_test");
  ASSERT_TRUE(p) << p.error().message;
  auto command = (*p)->writer<msg::JointCommand>(
      "robot/joint_command",
      dds::Qos{"load", dds::Qos::Reliability::best_effort, dds::Qos::Durability::volatile_, 64});
  auto health = (*p)->reader<msg::Health>("mimic/health", dds::Qos::state_latched());
  ASSERT_TRUE(command->wait_for_readers(1, milliseconds(15000))) << sut.output();

  msg::JointCommand c;
  c.robot("nao_v5");
  c.names({"LShoulderPitch", "RShoulderPitch", "LElbowRoll", "HeadYaw"});
  c.positions(std::vector<double>(4, 0.0));
  c.velocities(std::vector<double>(4, 0.0));
  const int64_t base = wall_now_ns() - 60'000'000'000LL;
  uint64_t sent = 0, taken = 0;
  // latency of sample i: 1000 + i % 1000 us, stamps set here (write_verbatim keeps the header)
  auto publish_some = [&] {
    for (int k = 0; k < 200; ++k, ++sent) {
      const int64_t src = base + static_cast<int64_t>(sent) * 1000;
      c.header().source_stamp_ns(src);
      c.header().publish_stamp_ns(src + (1000 + static_cast<int64_t>(sent % 1000)) * 1000);
      c.header().seq(sent + 1);  // after the warm-up's
      const double q = 0.5 * std::sin(static_cast<double>(sent) * 1e-3);
      for (auto& x : c.positions()) x = q;
      command->write_verbatim(c);
    }
    std::this_thread::sleep_for(milliseconds(1));
    for (auto& h : health->take_all())
      for (const auto& k : h.counters())
        if (k.name() == "commands") taken = std::max<uint64_t>(taken, k.value());
  };
  auto feed_until = [&](uint64_t n) {
    const int64_t deadline = mono_now_ns() + 120'000'000'000LL;
    while (taken < n && mono_now_ns() < deadline) publish_some();
    return taken >= n;
  };
  ASSERT_TRUE(feed_until(40'000)) << "monitor took only " << taken << " of " << sent << "\n"
                                  << sut.output();
  const long warm = rss_kb(sut.pid());
  ASSERT_TRUE(feed_until(340'000)) << "monitor took only " << taken << " of " << sent << "\n"
                                   << sut.output();
  const long late = rss_kb(sut.pid());
  ASSERT_GT(warm, 0);
  ASSERT_GT(late, 0);
  std::printf("monitor VmRSS: %ld kB after %d samples, %ld kB after %llu (+%ld kB)\n", warm, 40'000,
              late, static_cast<unsigned long long>(taken), late - warm);
#if defined(__SANITIZE_ADDRESS__)
  // ASan keeps freed memory in its quarantine (up to 256 MB), so RSS grows with any allocation
  // churn: the comparison means something only in a normal build (the release run of this test).
  std::printf("AddressSanitizer build: RSS not compared\n");
#else
  EXPECT_LT(late - warm, 8 * 1024) << "monitor memory grows with the run length";
#endif

  sut.signal(SIGTERM);
  const auto code = sut.wait(milliseconds(20000));
  ASSERT_TRUE(code) << sut.output();
  EXPECT_EQ(*code, 0) << sut.output();
  const json j = read_json(summary);
  ASSERT_TRUE(j.contains("stages")) << sut.output();
  const json* st = nullptr;
  for (const auto& s : j["stages"])
    if (s["topic"] == "robot/joint_command") st = &s;
  ASSERT_NE(st, nullptr);
  EXPECT_GE((*st)["samples"].get<uint64_t>(), 340'000u);
  // the latencies cycle through 1000..1999 us: nearest-rank p50 ~1500, p99 ~1990, max 1999 exactly,
  // the first two within the histogram's error (0.4 %) plus a few samples lost on the way
  EXPECT_NEAR((*st)["latency_p50_us"].get<double>(), 1500.0, 15.0) << st->dump();
  EXPECT_NEAR((*st)["latency_p99_us"].get<double>(), 1990.0, 15.0) << st->dump();
  EXPECT_DOUBLE_EQ((*st)["latency_max_us"].get<double>(), 1999.0) << st->dump();
  EXPECT_TRUE(file_nonempty(png)) << sut.output();
}

// A 100 Hz stream published straight onto robot/joint_command and robot/joint_state (no safety
// filter), stamps set here: sample i is published at base + i * 10 ms, velocity fields all 0.
// Monitor settings as in the test (stamp_jitter_s J = 2 ms, acceleration_window_s 8 ms, velocity
// tolerance 1 %, acceleration tolerance 5 %); NAO V5: v_max 8.268 rad/s (HeadYaw, LShoulderPitch),
// 7.194 (HeadPitch), a_max 40 rad/s^2. Every sample is an anchor (10 ms >= 8 ms), so:
//   HeadYaw: 0 rad, from sample 20 on 0.3 rad (one position step, inside the limits). Velocity:
//     0.3 > 8.268 * 1.01 * (0.010 + J) = 0.100 rad: 1 violation (pair 19-20). Acceleration: the
//     velocity goes 0 -> [25, 37.5] rad/s (0.3 / (10 ms -+ J)) at sample 20 and back to 0 at 21,
//     both changes > 40 * 1.05 * (0.010 + J) = 0.504 rad/s: 2 violations.
//   LShoulderPitch: -1.5 + 0.01 i (1 rad/s) up to sample 50, then 3 rad/s (within v_max): at sample
//   51
//     [0.83, 1.25] -> [2.5, 3.75] rad/s, 1.25 rad/s apart > 0.504: 1 acceleration violation.
//   HeadPitch: -0.08 + 0.2 sin(12 t): up to 2.4 rad/s and 28.8 rad/s^2, within both: none.
// Expected per stream: velocity 1, acceleration 3. Sample 10 is sent twice (same stamp): counted as
// a stamp not after the previous one, the differences restart there and nothing else changes.
// A monitor that read the velocity fields (all 0) would report 0 velocity violations.
TEST_P(MonitorProcess, VelocityAndAccelerationViolationsComeFromFiniteDifferences) {
  const std::string vendor = GetParam();
  const std::string summary = out_file("monitor_fd_" + vendor + ".json");
  std::remove(summary.c_str());
  auto args = test::node_args(MIMIC_CLI_EXE, vendor, kDomain, test::topic_namespace(),
                              {"--set", "summary_json=" + summary, "--set", "stamp_jitter_s=0.002",
                               "--set", "acceleration_window_s=0.008", "--set",
                               "velocity_tolerance=0.01", "--set", "acceleration_tolerance=0.05"});
  args.insert(args.begin() + 1, "monitor");
  test::Process sut(args, {}, true);
  ASSERT_TRUE(sut.started());
  dds::DdsConfig cfg;
  cfg.vendor = vendor;
  cfg.domain_id = kDomain;
  cfg.topic_namespace = test::topic_namespace();
  auto p = dds::Participant::create(cfg, "monitor_fd_test");
  ASSERT_TRUE(p) << p.error().message;
  const dds::Qos qos{"fd", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 256};
  auto command = (*p)->writer<msg::JointCommand>("robot/joint_command", qos);
  auto state = (*p)->writer<msg::JointState>("robot/joint_state", qos);
  auto health = (*p)->reader<msg::Health>("mimic/health", dds::Qos::state_latched());
  ASSERT_TRUE(command->wait_for_readers(1, milliseconds(15000))) << sut.output();
  ASSERT_TRUE(state->wait_for_readers(1, milliseconds(15000))) << sut.output();

  const std::vector<std::string> names{"HeadYaw", "LShoulderPitch", "HeadPitch"};
  auto positions = [](int i) {
    const double t = i * 0.01;
    const double shoulder = i <= 50 ? -1.5 + 0.01 * i : -1.0 + 0.03 * (i - 50);
    return std::vector<double>{i < 20 ? 0.0 : 0.3, shoulder, -0.08 + 0.2 * std::sin(12.0 * t)};
  };
  msg::JointCommand c;
  c.robot("nao_v5");
  c.names(names);
  c.velocities(std::vector<double>(names.size(), 0.0));
  msg::JointState s;
  s.robot("nao_v5");
  s.names(names);
  s.velocities(std::vector<double>(names.size(), 0.0));
  s.efforts(std::vector<double>(names.size(), 0.0));
  uint64_t sent = 0, commands = 0, states = 0;
  int64_t health_stamp = 0;  // publish stamp of the newest health message read
  auto read_health = [&] {
    for (auto& h : health->take_all()) {
      health_stamp = std::max(health_stamp, h.header().publish_stamp_ns());
      for (const auto& k : h.counters()) {
        if (k.name() == "commands") commands = std::max<uint64_t>(commands, k.value());
        if (k.name() == "states") states = std::max<uint64_t>(states, k.value());
      }
    }
  };
  // A matched writer can still lose its first samples to a reader that has not matched it yet
  // (Fast DDS: ~60 ms here). Warm-up: a still RHand (not a checked joint) until the monitor has one
  // of each; its count is the monitor's own, read from a health message stamped 0.5 s after the
  // last warm-up sample (delivery on loopback takes far less).
  msg::JointCommand warm;
  warm.robot("nao_v5");
  warm.names({"RHand"});
  warm.positions({0.25});
  warm.velocities({0.0});
  msg::JointState warm_state;
  warm_state.robot("nao_v5");
  warm_state.names({"RHand"});
  warm_state.positions({0.25});
  warm_state.velocities({0.0});
  warm_state.efforts({0.0});
  int64_t last_warm = 0;
  const bool matched = test::eventually(
      [&] {
        last_warm = wall_now_ns();
        warm.header().publish_stamp_ns(last_warm);
        warm.header().seq(++sent);
        warm_state.header() = warm.header();
        command->write_verbatim(warm);
        state->write_verbatim(warm_state);
        read_health();
        return commands >= 1 && states >= 1;
      },
      milliseconds(15000), milliseconds(20));
  ASSERT_TRUE(matched) << sut.output();
  ASSERT_TRUE(test::eventually(
      [&] {
        read_health();
        return health_stamp > last_warm + 500'000'000;
      },
      milliseconds(15000)))
      << sut.output();
  const uint64_t warm_commands = commands, warm_states = states;

  const int64_t base = wall_now_ns();
  constexpr int kSamples = 80;
  for (int i = 0; i < kSamples; ++i) {
    for (int copy = 0; copy < (i == 10 ? 2 : 1); ++copy, ++sent) {
      const int64_t stamp = base + static_cast<int64_t>(i) * 10'000'000;
      c.header().source_stamp_ns(stamp);
      c.header().publish_stamp_ns(stamp);
      c.header().seq(sent + 1);  // after the warm-up's
      c.positions(positions(i));
      s.header() = c.header();
      s.positions(positions(i));
      ASSERT_TRUE(command->write_verbatim(c));
      ASSERT_TRUE(state->write_verbatim(s));
    }
    std::this_thread::sleep_for(milliseconds(2));  // pacing only: the stamps carry the time
  }
  const uint64_t main_sent = sent - (warm.header().seq());
  ASSERT_TRUE(test::eventually(
      [&] {
        read_health();
        return commands >= warm_commands + main_sent && states >= warm_states + main_sent;
      },
      milliseconds(30000)))
      << "monitor took " << commands - warm_commands << " commands, " << states - warm_states
      << " states of " << main_sent << "\n"
      << sut.output();

  sut.signal(SIGTERM);
  const auto code = sut.wait(milliseconds(20000));
  ASSERT_TRUE(code) << sut.output();
  EXPECT_EQ(*code, 0) << sut.output();
  const json j = read_json(summary);
  ASSERT_TRUE(j.contains("violations")) << sut.output();
  for (const auto& st : j["stages"]) {
    if (st["topic"] == "robot/joint_command" || st["topic"] == "robot/joint_state") {
      const uint64_t warm_taken =
          st["topic"] == "robot/joint_command" ? warm_commands : warm_states;
      ASSERT_EQ(st["samples"].get<uint64_t>(), warm_taken + main_sent) << st.dump();
    }
  }
  const json& v = j["violations"];
  EXPECT_EQ(v["command_velocity"], 1) << j.dump(2);
  EXPECT_EQ(v["command_acceleration"], 3) << j.dump(2);
  EXPECT_EQ(v["state_velocity"], 1) << j.dump(2);
  EXPECT_EQ(v["state_acceleration"], 3) << j.dump(2);
  EXPECT_EQ(v["command_position"], 0) << j.dump(2);
  EXPECT_EQ(v["nan_commands"], 0) << j.dump(2);
  EXPECT_EQ(v["robot_state"], 0) << j.dump(2);
  const json& fd = j["finite_differences"];
  EXPECT_EQ(fd["command_stamps_not_increasing"], 1) << fd.dump();
  EXPECT_EQ(fd["state_stamps_not_increasing"], 1) << fd.dump();
  // the worst samples are the injected ones: the step (3.0 x allowed) and the step's velocity jump
  EXPECT_EQ(fd["command_worst_velocity_joint"], "HeadYaw") << fd.dump();
  EXPECT_NEAR(fd["command_worst_velocity_ratio"].get<double>(), 0.3 / (8.26797 * 1.01 * 0.012),
              1e-3)
      << fd.dump();
  EXPECT_EQ(fd["command_worst_acceleration_joint"], "HeadYaw") << fd.dump();
  EXPECT_NE(sut.output().find("command velocity 1, command acceleration 3"), std::string::npos)
      << sut.output();
  EXPECT_NE(sut.output().find("state velocity 1, state acceleration 3"), std::string::npos)
      << sut.output();
}

#if defined(__SANITIZE_ADDRESS__)
// Fast DDS 2.9 fails AddressSanitizer's new-delete-type-mismatch check inside ~RTPSReader when the
// monitor's readers are deleted after this load (64-byte object freed as 56; with either history
// memory policy): a library defect, not mimic's; the Fast DDS variant runs in normal builds.
INSTANTIATE_TEST_SUITE_P(Vendors, MonitorProcess, ::testing::Values("cyclone"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
#else
INSTANTIATE_TEST_SUITE_P(Vendors, MonitorProcess, ::testing::Values("cyclone", "fast"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
#endif

}  // namespace
}  // namespace mimic
