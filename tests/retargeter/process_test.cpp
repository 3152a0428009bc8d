// The retargeter as a real process: CMU 01_01 replayed as an MVN UDP stream -> mvn_gateway ->
// retargeter (NAO profile), observed through DDS (robot/joint_target, operator/body_pose,
// mimic/health); gamepad mode switching and postures through operator/gamepad; config errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "mimic/robot_model/profile.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

dds::Qos deep_best_effort() {
  return dds::Qos{"probe_stream", dds::Qos::Reliability::best_effort,
                  dds::Qos::Durability::volatile_, 8192};
}

std::vector<std::string> args(const std::string& exe, const std::string& name,
                              std::vector<std::string> extra = {}) {
  return test::named_node_args(exe, name, test::domain_for(), std::move(extra));
}

robot_model::RobotProfile nao() {
  auto p = robot_model::RobotProfile::load_by_id("nao_v5");
  EXPECT_TRUE(p);
  return std::move(*p);
}

void check_within_limits(const robot_model::RobotProfile& p, const msg::JointTarget& t,
                         uint64_t& violations) {
  for (size_t k = 0; k < t.names().size(); ++k) {
    const auto idx = p.index(t.names()[k]);
    if (!idx || !std::isfinite(t.positions()[k]) || t.positions()[k] < p.joints()[*idx].lower_rad ||
        t.positions()[k] > p.joints()[*idx].upper_rad)
      ++violations;
  }
}

TEST(RetargeterProcessTest, RecordedMotionThroughMvnGatewayStaysWithinUrdfLimitsAtTheInputRate) {
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  auto body = probe.participant->reader<msg::BodyPose>("operator/body_pose", deep_best_effort());
  auto targets =
      probe.participant->reader<msg::JointTarget>("robot/joint_target", deep_best_effort());
  auto walk = probe.participant->reader<msg::WalkCommand>("robot/walk_target", deep_best_effort());
  test::Process gateway(
      args(MVN_GATEWAY_EXE, "gw", {"--set", "bind_address=127.0.0.1", "--set", "port=0"}));
  test::Process retargeter(args(
      RETARGETER_EXE, "rt", {"--set", "gamepad.enabled=false", "--set", "headset.enabled=false"}));
  auto gw = probe.wait_health(
      "gw", [](const msg::Health& h) { return test::counter(h, "port").has_value(); },
      milliseconds(20000));
  ASSERT_TRUE(gw);
  ASSERT_TRUE(probe.wait_health(
      "rt", [](const msg::Health& h) { return h.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(20000)));
  const auto port = std::to_string(test::counter_or(*gw, "port", 0));
  // frames 0..1199 of CMU 01_01 (10 s at 120 Hz) played at 2x: 240 samples/s into the gateway
  test::Process replay(
      args(MIMIC_REPLAY_EXE, "replay",
           {"--set", "destination_port=" + port, "--set", "end_frame=1199", "--set", "speed=2"}));
  const auto profile = nao();
  uint64_t n_body = 0, n_target = 0, violations = 0, n_walk = 0;
  int64_t first = 0, last = 0;
  std::set<std::string> joints_seen;
  const int64_t deadline = mono_now_ns() + 30'000'000'000LL;
  bool replay_done = false;
  int64_t done_at = 0, arrival = 0;
  while (mono_now_ns() < deadline) {
    targets->wait(std::chrono::milliseconds(20));
    for (auto& b : body->take_all()) (void)b, ++n_body, arrival = mono_now_ns();
    for (auto& t : targets->take_all()) {
      ++n_target;
      arrival = mono_now_ns();
      if (first == 0) first = mono_now_ns();
      last = mono_now_ns();
      check_within_limits(profile, t, violations);
      EXPECT_EQ(t.robot(), "nao_v5");
      EXPECT_GT(t.header().source_stamp_ns(), 0);
      for (const auto& n : t.names()) joints_seen.insert(n);
    }
    n_walk += walk->take_all().size();
    if (!replay_done && replay.wait(milliseconds(0))) {
      replay_done = true;
      done_at = mono_now_ns();
    }
    // the replay has exited and nothing came for 500 ms: the pipeline has drained
    if (replay_done && mono_now_ns() - std::max(done_at, arrival) > 500'000'000) break;
  }
  ASSERT_TRUE(replay_done);
  EXPECT_EQ(violations, 0u);
  EXPECT_GE(n_body, 1140u);  // >= 95 % of the 1200 samples reached DDS
  // the retargeter's account once drained: one target per body sample it took (its reader keeps
  // the newest 4, so a starved retargeter takes fewer than the probe saw), and those reach the
  // probe
  const int64_t drained = wall_now_ns();
  auto h = probe.wait_health(
      "rt", [&](const msg::Health& m) { return m.header().publish_stamp_ns() > drained; },
      milliseconds(3000));
  ASSERT_TRUE(h);
  const uint64_t taken = test::counter_or(*h, "body_samples", 0),
                 published = test::counter_or(*h, "targets_published", 0);
  EXPECT_GE(taken, n_body * 80 / 100) << "body samples the retargeter took";
  EXPECT_GE(published, taken * 95 / 100) << "one target per body sample: the input rate";
  EXPECT_GE(n_target, published * 95 / 100) << "targets that reached the probe";
  EXPECT_GE(n_walk, test::counter_or(*h, "walk_published", 0) * 95 / 100);
  const double rate = static_cast<double>(n_target) / (static_cast<double>(last - first) * 1e-9);
  EXPECT_GT(rate, 200.0) << "targets/s";  // 240 Hz input
  EXPECT_GE(joints_seen.size(), 20u);
  EXPECT_EQ(test::counter_or(*h, "incomplete_inputs", 1), 0u);
}

msg::GamepadState pad(uint32_t buttons) {
  msg::GamepadState g;
  g.pad_id(1);
  g.connected(true);
  g.kind("joycon_pair");
  g.buttons(buttons);
  g.header().source_stamp_ns(wall_now_ns());
  return g;
}

TEST(RetargeterProcessTest, GamepadSelectsModesAndPosturesWithoutJumps) {
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  auto targets =
      probe.participant->reader<msg::JointTarget>("robot/joint_target", deep_best_effort());
  auto pads =
      probe.participant->writer<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
  test::Process rt(args(RETARGETER_EXE, "rt_pad",
                        {"--set", "initial_mode=idle", "--set", "blend_time_s=0.5", "--set",
                         "input=none", "--set", "rate_hz=100"}));
  ASSERT_TRUE(probe.wait_health(
      "rt_pad", [](const msg::Health& h) { return h.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(20000)));
  constexpr uint64_t kIdleMode = 0;  // health counter "mode": retargeter::Mode::idle
  ASSERT_TRUE(pads->wait_for_readers(1, milliseconds(20000)));
  const auto profile = nao();
  auto send = [&](uint32_t buttons, int times) {
    for (int i = 0; i < times; ++i) {
      auto g = pad(buttons);
      pads->write(g);
      std::this_thread::sleep_for(milliseconds(20));
    }
  };
  auto collect = [&](int ms) {
    std::vector<msg::JointTarget> out;
    const int64_t end = mono_now_ns() + ms * 1'000'000LL;
    while (mono_now_ns() < end) {
      targets->wait(milliseconds(10));
      for (auto& t : targets->take_all()) out.push_back(std::move(t));
    }
    return out;
  };
  auto value = [&](const msg::JointTarget& t, const std::string& j) {
    for (size_t k = 0; k < t.names().size(); ++k)
      if (t.names()[k] == j) return t.positions()[k];
    return std::nan("");
  };
  // targets until more than 50 arrived and the newest has the posture's knee (the blend is over)
  auto collect_until_at = [&](double knee) {
    std::vector<msg::JointTarget> out;
    test::eventually(
        [&] {
          targets->wait(milliseconds(10));
          for (auto& t : targets->take_all()) out.push_back(std::move(t));
          return out.size() > 50 && std::abs(value(out.back(), "LKneePitch") - knee) < 1e-9;
        },
        milliseconds(10000), milliseconds(0));
    return out;
  };
  const auto want_stand = *profile.posture("stand");
  const auto want_sit = *profile.posture("sit");
  const size_t knee = *profile.index("LKneePitch");
  send(0, 10);
  EXPECT_TRUE(collect(300).empty());  // idle: no targets
  send(1u << msg::BUTTON_X, 3);       // X without START: still idle
  send(0, 3);
  EXPECT_TRUE(collect(200).empty());
  send(1u << msg::BUTTON_START, 3);
  send(0, 3);
  send(1u << msg::BUTTON_X, 3);  // START, X: gamepad mode -> stand
  send(0, 3);
  auto stand = collect_until_at(want_stand[knee]);
  ASSERT_GT(stand.size(), 50u);
  auto sit_pressed = [&] {
    send(1u << msg::BUTTON_DPAD_DOWN, 3);
    send(0, 3);
  };
  sit_pressed();
  auto sit = collect_until_at(want_sit[knee]);
  ASSERT_GT(sit.size(), 50u);
  EXPECT_NEAR(value(stand.back(), "LKneePitch"), want_stand[knee], 1e-9);
  EXPECT_NEAR(value(sit.back(), "LKneePitch"), want_sit[knee], 1e-9);
  // no jump between consecutive targets: a 0.5 s min-jerk blend of at most ~1.9 rad moves at most
  // 1.875 * 1.9 / 0.5 rad/s, i.e. < 0.1 rad per 10 ms sample (allow for scheduling gaps). A target
  // the probe lost (best effort) or one published late spans more than one period: the step is
  // taken per 10 ms of publish time between the two
  std::vector<msg::JointTarget> all = stand;
  all.insert(all.end(), sit.begin(), sit.end());
  double max_step = 0;
  for (size_t i = 1; i < all.size(); ++i) {
    const double dt = static_cast<double>(all[i].header().publish_stamp_ns() -
                                          all[i - 1].header().publish_stamp_ns());
    const double periods = std::max(1.0, dt / 10e6);
    for (const auto& j : profile.joint_names()) {
      const double a = value(all[i - 1], j), b = value(all[i], j);
      if (std::isfinite(a) && std::isfinite(b))
        max_step = std::max(max_step, std::abs(b - a) / periods);
    }
  }
  EXPECT_LT(max_step, 0.25) << "rad per 10 ms";
  send(1u << msg::BUTTON_B, 3);  // B: back to idle, targets stop
  send(0, 3);
  // idle again after having published (older idle health samples may still be queued)
  const auto idle = probe.wait_health(
      "rt_pad",
      [](const msg::Health& h) {
        return test::counter_or(h, "mode") == kIdleMode &&
               test::counter_or(h, "targets_published", 0) > 0;
      },
      milliseconds(10000));
  ASSERT_TRUE(idle) << "back to idle";
  collect(200);  // what was in flight when it switched
  EXPECT_TRUE(collect(300).empty());
  const auto later = probe.wait_health(
      "rt_pad", [](const msg::Health&) { return true; }, milliseconds(3000));
  ASSERT_TRUE(later);
  EXPECT_EQ(test::counter_or(*later, "targets_published"),
            test::counter_or(*idle, "targets_published"))
      << "no target published once idle";
}

TEST(RetargeterProcessTest, BadMappingFileExitsTwoNamingTheKey) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("mimic_bad_map_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(path) << "robot: nao_v5\nbody_pose:\n  HeadYaw: {source: rotation, parent: T8, "
                         "child: Head, axis: q}\n";
  test::Process rt(args(RETARGETER_EXE, "rt_bad", {"--set", "mapping_file=" + path.string()}));
  const auto code = rt.wait(milliseconds(15000));
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2);
  EXPECT_NE(rt.output().find("body_pose.HeadYaw.axis"), std::string::npos) << rt.output();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mimic
