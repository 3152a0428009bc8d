// robot_adapter as a real process over real DDS, observed through a probe participant:
// commands in -> joint_state follows (both backends, every robot); e-stop latches and holds with
// no safety filter running (also for an adapter that starts after the e-stop); a command writer
// process killed with SIGKILL -> the adapter holds and reports its lost command source; speech
// becomes a WAV file; camera frames on robot/camera; bad commands and postures; bad config.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <thread>

#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "json_file.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_model/profile.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::robot_adapter {
namespace {

using std::chrono::milliseconds;
namespace fs = std::filesystem;

// Domain: test::domain_for(); every probe has its own topic namespace.
std::string unique_namespace() {
  static int n = 0;
  return "ra" + std::to_string(getpid()) + "_" + std::to_string(++n);
}

robot_model::RobotProfile load(const std::string& id) {
  auto p = robot_model::RobotProfile::load_by_id(id);
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

uint64_t counter(const msg::Health& h, const std::string& name) {
  return test::counter_or(h, name, 0);
}

struct Probe : test::HealthProbe {
  Probe() : HealthProbe(test::domain_for(), unique_namespace(), "fast", "probe") {
    if (!ok()) throw std::runtime_error("probe participant");
    states = participant->reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
    commands =
        participant->writer<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
    walk = participant->writer<msg::WalkCommand>("robot/walk_command", dds::Qos::sensor_stream());
    estop = participant->writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    posture =
        participant->writer<msg::PostureRequest>("robot/posture_request", dds::Qos::command());
    speech = participant->writer<msg::Speech>("robot/speech", dds::Qos::command());
  }
  std::vector<std::string> args(const std::string& vendor, std::vector<std::string> extra) const {
    return HealthProbe::args(ROBOT_ADAPTER_EXE, vendor, std::move(extra));
  }
  // The first health report of the robot adapter satisfying pred; tick runs between polls.
  std::optional<msg::Health> wait_health(const std::function<bool(const msg::Health&)>& pred,
                                         milliseconds timeout,
                                         const std::function<void()>& tick = {}) {
    return wait_any_health(
        [&](const msg::Health& h) { return h.node_name() == "robot_adapter" && pred(h); }, timeout,
        tick, milliseconds(10));
  }
  // The newest joint_state that satisfies pred, running tick (e.g. publishing) at ~100 Hz.
  std::optional<msg::JointState> wait_state(const std::function<bool(const msg::JointState&)>& pred,
                                            milliseconds timeout,
                                            const std::function<void()>& tick = {}) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (mono_now_ns() < deadline) {
      if (tick) tick();
      states->wait(milliseconds(10));
      auto s = states->take_latest();
      if (s && pred(*s)) return s;
    }
    return std::nullopt;
  }
  void send(const robot_model::RobotProfile& p, const std::vector<double>& q, int64_t stamp) {
    msg::JointCommand c;
    c.robot(p.id());
    c.names(p.joint_names());
    c.positions(q);
    c.header().source_stamp_ns(stamp);
    commands->write(c);
  }
  // The operator's enable (the adapter starts disabled): sent once the adapter's e-stop reader has
  // matched (an enable published before the adapter started is history to it), confirmed by its
  // health. tick keeps a command stream going meanwhile.
  bool enable(const std::function<void()>& tick = {}) {
    if (!estop->wait_for_readers(1, milliseconds(20000))) return false;
    send_estop(false, false, true);
    return wait_health([](const msg::Health& h) { return counter(h, "enabled") == 1; },
                       milliseconds(10000), tick)
        .has_value();
  }
  void send_estop(bool engage, bool reset, bool enable = false) {
    msg::EStop e;
    e.engage(engage);
    e.reset(reset);
    e.enable(enable);
    e.source("process_test");
    e.reason(engage ? "test engage" : reset ? "test reset" : "test enable");
    estop->write(e);
  }
  std::unique_ptr<dds::Reader<msg::JointState>> states;
  std::unique_ptr<dds::Writer<msg::JointCommand>> commands;
  std::unique_ptr<dds::Writer<msg::WalkCommand>> walk;
  std::unique_ptr<dds::Writer<msg::EStop>> estop;
  std::unique_ptr<dds::Writer<msg::PostureRequest>> posture;
  std::unique_ptr<dds::Writer<msg::Speech>> speech;
};

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return a.size() == b.size() ? m : std::numeric_limits<double>::infinity();
}

void expect_clean_sigterm(test::Process& sut) {
  sut.signal(SIGTERM);
  const auto code = sut.wait(milliseconds(3000));
  ASSERT_TRUE(code.has_value()) << "no exit within 3 s of SIGTERM";
  EXPECT_EQ(*code, 0) << sut.output();
}

// ---- commands in -> joint_state follows ----

class Follow : public testing::TestWithParam<std::tuple<const char*, const char*>> {};

TEST_P(Follow, JointStateFollowsCommandsAndCarriesTheirSourceStamp) {
  const auto [backend, robot] = GetParam();
  const auto profile = load(robot);
  Probe probe;
  test::Process sut(probe.args("fast", {"--set", std::string("backend=") + backend, "--set",
                                        std::string("robot=") + robot, "--set", "camera_rate_hz=0",
                                        "--set", "speech.output=off"}),
                    {}, true);
  ASSERT_TRUE(probe.enable()) << sut.output();
  const auto q0 = *profile.posture();
  // before any command: the neutral posture, source stamp 0
  auto first = probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000));
  ASSERT_TRUE(first.has_value()) << sut.output();
  EXPECT_EQ(first->robot(), robot);
  EXPECT_EQ(first->header().frame_id(), robot);
  EXPECT_EQ(first->names(), profile.joint_names());
  EXPECT_EQ(first->header().source_stamp_ns(), 0);
  ASSERT_EQ(first->velocities().size(), q0.size());
  ASSERT_EQ(first->efforts().size(), q0.size());
  EXPECT_LT(max_abs_diff(first->positions(), q0), 0.02);

  std::vector<double> target = q0;
  for (size_t i = 0; i < target.size(); i += 2) {  // every other joint half way to mid-range
    const auto& j = profile.joints()[i];
    target[i] = q0[i] + 0.5 * (0.5 * (j.lower_rad + j.upper_rad) - q0[i]);
    if (std::abs(target[i] - q0[i]) <
        0.05) {  // starts near mid-range: a move toward the middle side
      target[i] = j.clamp(q0[i] + (target[i] < q0[i] ? -0.15 : 0.15) * j.range());
    }
  }
  const int64_t first_stamp = wall_now_ns();
  int64_t last_stamp = first_stamp;
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    last_stamp = wall_now_ns();
    probe.send(profile, target, last_stamp);
  };
  std::string worst;
  auto s = probe.wait_state(
      [&](const msg::JointState& m) {
        double e = 0;
        for (size_t i = 0; i < target.size() && i < m.positions().size(); ++i) {
          if (std::abs(m.positions()[i] - target[i]) > e) {
            e = std::abs(m.positions()[i] - target[i]);
            worst = m.names()[i] + ": " + std::to_string(m.positions()[i]) + " for " +
                    std::to_string(target[i]);
          }
        }
        return m.header().source_stamp_ns() != 0 && max_abs_diff(m.positions(), target) < 0.03;
      },
      milliseconds(10000), tick);
  ASSERT_TRUE(s.has_value()) << "joint_state never reached the commanded posture; worst " << worst
                             << "\n"
                             << sut.output();
  EXPECT_GE(s->header().source_stamp_ns(), first_stamp);
  EXPECT_LE(s->header().source_stamp_ns(), last_stamp);
  EXPECT_TRUE(profile.within_limits(s->positions(), 0.02));
  auto h =
      probe.wait_health([](const msg::Health& x) { return counter(x, "commands_applied") > 10; },
                        milliseconds(5000), tick);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  EXPECT_EQ(h->state(), msg::LIFECYCLE_ACTIVE);
  EXPECT_GT(counter(*h, "joint_states"), 0u);
  EXPECT_EQ(counter(*h, "rejected_robot") + counter(*h, "rejected_names"), 0u);
  expect_clean_sigterm(sut);
}

INSTANTIATE_TEST_SUITE_P(BackendsAndRobots, Follow,
                         testing::Values(std::make_tuple("kinematic", "nao_v5"),
                                         std::make_tuple("mujoco", "nao_v5"),
                                         std::make_tuple("kinematic", "head_2dof"),
                                         std::make_tuple("mujoco", "head_2dof"),
                                         std::make_tuple("kinematic", "bimanual"),
                                         std::make_tuple("mujoco", "bimanual")));

// ---- the last line of defence ----

// No safety filter: a writer publishes full-vector commands straight onto robot/joint_command,
// 100 Hz, stepping every upper-body joint between 10 % and 90 % of its range (HeadYaw: 1.66 rad
// steps) and reversing every 0.3 s, before the robot gets there; the legs stay in the neutral
// posture (the simulated NAO's base is fixed above the floor: moving legs would push the feet into
// it, and contact is not what this checks). `mimic monitor` is the oracle: finite differences of
// the positions in robot/joint_state over their publish stamps, against the profile's limits
// (velocity +1 %, acceleration +5 %, 0.5 ms stamp jitter, its defaults). Without the adapter's
// acceleration limiting HeadYaw reaches its velocity limit within one cycle: ~20x the
// acceleration limit. The kinematic robot (a first-order lag of the setpoint) stays within the
// limits themselves. The MuJoCo robot's joints are position servos with the setpoint velocity as
// a feed-forward (components/robot_adapter/README.md): that servo overshoots a change of the
// setpoint's acceleration, and one joint's acceleration pushes its neighbours through the arm's
// inertia, so its measured velocity may exceed the limit by ~10-17 % and its acceleration by up to
// ~2.5x here (seen: LElbowYaw, HeadPitch, LWristYaw; RShoulderPitch 1.17x in a CI run of
// 8a8fd5b): allowed for that backend (velocity +30 %, the bound docs/robot_adapter.md states for
// a moving servo; acceleration x3), still 7x tighter than without the limiting.
class LastLine : public testing::TestWithParam<const char*> {};

TEST_P(LastLine, RawStepCommandsMoveTheRobotWithinItsVelocityAndAccelerationLimits) {
  const std::string backend = GetParam();
  const bool servo = backend == "mujoco";
  const auto profile = load("nao_v5");
  Probe probe;
  const std::string summary = std::string(ROBOT_ADAPTER_TEST_DIR) + "/" +
                              probe.cfg.topic_namespace + "_last_line_" + backend + ".json";
  std::remove(summary.c_str());
  auto margs =
      test::node_args(MIMIC_CLI_EXE, "fast", probe.cfg.domain_id, probe.cfg.topic_namespace,
                      {"--set", "summary_json=" + summary, "--set", "robot=nao_v5", "--set",
                       std::string("velocity_tolerance=") + (servo ? "0.3" : "0.01"), "--set",
                       std::string("acceleration_tolerance=") + (servo ? "2.0" : "0.05")});
  margs.insert(margs.begin() + 1, "monitor");
  test::Process monitor(margs, {}, true);
  test::Process sut(probe.args("fast", {"--set", "backend=" + backend, "--set", "camera_rate_hz=0",
                                        "--set", "speech.output=off"}),
                    {}, true);
  ASSERT_TRUE(probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000)))
      << sut.output();
  ASSERT_TRUE(probe.enable()) << sut.output();

  const auto q0 = *profile.posture();
  std::vector<double> low = q0, high = q0;
  for (size_t i = 0; i < q0.size(); ++i) {
    const auto& j = profile.joints()[i];
    const bool leg = j.name.find("Hip") != std::string::npos ||
                     j.name.find("Knee") != std::string::npos ||
                     j.name.find("Ankle") != std::string::npos;
    if (leg) continue;
    low[i] = j.lower_rad + 0.1 * j.range();
    high[i] = j.upper_rad - 0.1 * j.range();
  }
  int64_t next_send = 0;
  uint64_t sent = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    probe.send(profile, (sent++ / 30) % 2 == 0 ? high : low, wall_now_ns());
  };
  // 3 s of steps the adapter applied (after its startup hold), seen in its own counters
  auto h =
      probe.wait_health([](const msg::Health& x) { return counter(x, "commands_applied") >= 300; },
                        milliseconds(60000), tick);
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_GT(counter(*h, "acceleration_clips"), 0u);
  EXPECT_GT(counter(*h, "velocity_clips"), 0u);
  expect_clean_sigterm(sut);
  monitor.signal(SIGTERM);
  ASSERT_TRUE(monitor.wait(milliseconds(20000)).has_value()) << monitor.output();
  const auto j = test::read_json(summary);
  ASSERT_TRUE(j.contains("violations")) << monitor.output();
  const auto& v = j["violations"];
  const auto& fd = j["finite_differences"];
  uint64_t states = 0;
  for (const auto& st : j["stages"])
    if (st["topic"] == "robot/joint_state") states = st["samples"].get<uint64_t>();
  EXPECT_GT(states, 250u) << j.dump();
  EXPECT_EQ(v["state_velocity"].get<uint64_t>(), 0u) << fd.dump();
  EXPECT_EQ(v["state_acceleration"].get<uint64_t>(), 0u) << fd.dump();
  EXPECT_EQ(v["robot_state"].get<uint64_t>(), 0u) << v.dump();
  EXPECT_GT(v["command_acceleration"].get<uint64_t>(), 0u)
      << "the commands themselves were raw steps";
  EXPECT_GT(j["robot_motion_rad"]["HeadYaw"].get<double>(), 1.0) << "the robot followed the steps";
  std::printf(
      "%s: worst state velocity %.3f (%s), acceleration %.3f (%s) of the limits; HeadYaw moved "
      "%.2f rad\n",
      backend.c_str(), fd["state_worst_velocity_ratio"].get<double>(),
      fd["state_worst_velocity_joint"].get<std::string>().c_str(),
      fd["state_worst_acceleration_ratio"].get<double>(),
      fd["state_worst_acceleration_joint"].get<std::string>().c_str(),
      j["robot_motion_rad"]["HeadYaw"].get<double>());
  if (!HasFailure()) std::remove(summary.c_str());  // kept as evidence when the test fails
}

INSTANTIATE_TEST_SUITE_P(Backends, LastLine, testing::Values("kinematic", "mujoco"));

// ---- e-stop ----

TEST(EStop, LatchesAndHoldsWithNoSafetyFilterUntilReset) {
  const auto profile = load("nao_v5");
  Probe probe;
  test::Process sut(probe.args("fast", {"--set", "backend=mujoco", "--set", "camera_rate_hz=0",
                                        "--set", "speech.output=off"}),
                    {}, true);
  ASSERT_TRUE(probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000)))
      << sut.output();
  ASSERT_TRUE(probe.enable()) << sut.output();
  const auto q0 = *profile.posture();
  const size_t yaw = *profile.index("HeadYaw");
  auto a = q0, b = q0;
  a[yaw] = 0.8;
  b[yaw] = -0.8;
  std::vector<double> target = a;
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    probe.send(profile, target, wall_now_ns());
  };
  ASSERT_TRUE(probe.wait_state(
      [&](const msg::JointState& m) { return std::abs(m.positions()[yaw] - 0.8) < 0.03; },
      milliseconds(10000), tick));
  ASSERT_TRUE(probe.estop->wait_for_readers(1, milliseconds(10000)));
  probe.send_estop(true, false);
  target = b;  // commands keep coming, toward the other side
  auto h = probe.wait_health([](const msg::Health& x) { return counter(x, "estop_latched") == 1; },
                             milliseconds(5000), tick);
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_EQ(h->status(), msg::STATUS_DEGRADED);
  EXPECT_NE(h->last_error().find("e-stop"), std::string::npos) << h->last_error();
  // The head was still moving when the e-stop came: the servo brakes from its speed (a few
  // hundredths of a rad), then holds. From then on 1 s of commands toward -0.8 changes nothing.
  auto engaged =
      probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(2000), tick);
  ASSERT_TRUE(engaged.has_value());
  const int64_t settle = mono_now_ns() + 300'000'000;
  while (mono_now_ns() < settle)
    probe.wait_state([](const msg::JointState&) { return false; }, milliseconds(20), tick);
  auto held =
      probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(2000), tick);
  ASSERT_TRUE(held.has_value());
  EXPECT_LT(max_abs_diff(held->positions(), engaged->positions()), 0.1) << "braking distance";
  double drift = 0;
  std::string drifted;
  const int64_t until = mono_now_ns() + 1'000'000'000;
  while (mono_now_ns() < until) {
    auto s = probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(200), tick);
    if (!s) continue;
    for (size_t i = 0; i < s->positions().size(); ++i) {
      const double d = std::abs(s->positions()[i] - held->positions()[i]);
      if (d > drift) {
        drift = d;
        drifted = s->names()[i];
      }
    }
  }
  EXPECT_LT(drift, 0.002) << "moved while e-stopped: " << drifted;
  EXPECT_GT(std::abs(held->positions()[yaw] - (-0.8)), 1.0);
  h = probe.wait_health([](const msg::Health& x) { return counter(x, "ignored_estop") > 50; },
                        milliseconds(3000), tick);
  ASSERT_TRUE(h.has_value()) << "commands during e-stop are counted as ignored";
  // reset: still held (a reset does not restart, ISO 13850) ...
  probe.send_estop(false, true);
  h = probe.wait_health([](const msg::Health& x) { return counter(x, "estop_latched") == 0; },
                        milliseconds(3000), tick);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(counter(*h, "enabled"), 0u);
  const uint64_t disabled_before = counter(*h, "ignored_disabled");
  h = probe.wait_health(
      [&](const msg::Health& x) { return counter(x, "ignored_disabled") > disabled_before + 30; },
      milliseconds(3000), tick);
  ASSERT_TRUE(h.has_value()) << "commands after a reset are ignored until an enable";
  auto still =
      probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(2000), tick);
  ASSERT_TRUE(still.has_value());
  EXPECT_LT(max_abs_diff(still->positions(), held->positions()), 0.002)
      << "moved after a reset without an enable";
  // ... and follows after an enable
  ASSERT_TRUE(probe.enable(tick));
  auto s = probe.wait_state(
      [&](const msg::JointState& m) { return std::abs(m.positions()[yaw] + 0.8) < 0.03; },
      milliseconds(10000), tick);
  ASSERT_TRUE(s.has_value()) << "did not follow after the reset and the enable";
  h = probe.wait_health([](const msg::Health& x) { return counter(x, "estop_latched") == 0; },
                        milliseconds(3000), tick);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  EXPECT_EQ(counter(*h, "estop_resets"), 1u);
  expect_clean_sigterm(sut);
}

// The e-stop topic loses no event: an engage from one writer and a reset from another within one
// control cycle (written back to back) are both seen and in order, so each pair ends reset; a
// reset followed at once by an engage ends latched. With a depth-1 reader the engage of a pair
// was overwritten by the reset before the adapter's cycle took it (never counted, never obeyed).
TEST(EStop, EngageAndResetFromTwoWritersWithinOneCycleAreBothSeenInOrder) {
  Probe probe;
  auto other = probe.participant->writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
  test::Process sut(
      probe.args("fast", {"--set", "backend=kinematic", "--set", "speech.output=off"}), {}, true);
  ASSERT_TRUE(probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000)))
      << sut.output();
  ASSERT_TRUE(probe.estop->wait_for_readers(1, milliseconds(10000)));
  ASSERT_TRUE(other->wait_for_readers(1, milliseconds(10000)));
  auto from_other = [&](bool engage) {
    msg::EStop e;
    e.engage(engage);
    e.reset(!engage);
    e.source("second_writer");
    e.reason(engage ? "engage from the second writer" : "reset from the second writer");
    other->write(e);
  };
  constexpr int kPairs = 5;
  for (int i = 0; i < kPairs; ++i) {
    probe.send_estop(true, false);  // engage ...
    from_other(false);              // ... and at once a reset from another writer
    auto h = probe.wait_health(
        [&](const msg::Health& x) {
          return counter(x, "estops") == static_cast<uint64_t>(i + 1) &&
                 counter(x, "estop_resets") == static_cast<uint64_t>(i + 1);
        },
        milliseconds(5000));
    ASSERT_TRUE(h.has_value()) << "pair " << i << ": the engage or the reset was lost\n"
                               << sut.output();
    EXPECT_EQ(counter(*h, "estop_latched"), 0u) << "pair " << i << ": seen out of order";
  }
  probe.send_estop(
      false,
      true);  // a reset (nothing to clear), and at once an engage from another writer: latched
  from_other(true);
  auto h = probe.wait_health(
      [&](const msg::Health& x) { return counter(x, "estops") == kPairs + 1; }, milliseconds(5000));
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_EQ(counter(*h, "estop_latched"), 1u);
  EXPECT_EQ(counter(*h, "estop_resets"), static_cast<uint64_t>(kPairs))
      << "only resets that cleared a latch count";
  EXPECT_TRUE(sut.wait_for_line("E-STOP engage from 'second_writer'", milliseconds(2000)))
      << "logged with its source";
  expect_clean_sigterm(sut);
}

TEST(EStop, AnAdapterStartedAfterTheEStopObeysTheLatchedMessage) {
  const auto profile = load("head_2dof");
  Probe probe;
  probe.send_estop(true, false);  // transient local: kept for late joiners
  test::Process sut(probe.args("fast", {"--set", "backend=kinematic", "--set", "robot=head_2dof",
                                        "--set", "speech.output=off"}),
                    {}, true);
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    probe.send(profile, {0.5, 0.2}, wall_now_ns());
  };
  auto h = probe.wait_health([](const msg::Health& x) { return counter(x, "ignored_estop") > 20; },
                             milliseconds(20000), tick);
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_EQ(counter(*h, "estop_latched"), 1u);
  auto s = probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(2000), tick);
  ASSERT_TRUE(s.has_value());
  EXPECT_LT(max_abs_diff(s->positions(), {0.0, 0.0}), 1e-9) << "never moved";
  expect_clean_sigterm(sut);
}

// ---- lost command source ----

TEST(LostSource, KilledCommandWriterProcessMakesTheAdapterHoldAndReportIt) {
  const auto profile = load("nao_v5");
  Probe probe;
  test::Process sut(
      probe.args("fast", {"--set", "backend=mujoco", "--set", "camera_rate_hz=0", "--set",
                          "speech.output=off", "--set", "command_timeout_s=0.2"}),
      {}, true);
  ASSERT_TRUE(probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000)))
      << sut.output();
  ASSERT_TRUE(probe.enable()) << sut.output();
  // the writer is its own process (on the other DDS vendor), like a safety filter would be
  test::Process writer({COMMAND_WRITER_EXE, "cyclone", std::to_string(probe.cfg.domain_id),
                        probe.cfg.topic_namespace, "nao_v5", "HeadYaw", "1.0", "100"},
                       {}, true);
  ASSERT_TRUE(writer.wait_for_line("writer ready", milliseconds(20000))) << writer.output();
  const size_t yaw = *profile.index("HeadYaw");
  ASSERT_TRUE(
      probe.wait_state([&](const msg::JointState& m) { return std::abs(m.positions()[yaw]) > 0.3; },
                       milliseconds(10000)))
      << "the adapter did not follow the writer\n"
      << sut.output();
  auto ok = probe.wait_health(
      [](const msg::Health& x) { return counter(x, "commands_applied") > 10; }, milliseconds(5000));
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(ok->status(), msg::STATUS_OK) << ok->last_error();

  writer.signal(SIGKILL);
  ASSERT_TRUE(writer.wait(milliseconds(5000)).has_value());
  const int64_t killed = mono_now_ns();
  auto h = probe.wait_health([](const msg::Health& x) { return x.status() == msg::STATUS_STALE; },
                             milliseconds(2000));
  ASSERT_TRUE(h.has_value()) << "no STALE status within 2 s of killing the command source\n"
                             << sut.output();
  RecordProperty("stale_after_kill_ms", std::to_string((mono_now_ns() - killed) / 1'000'000));
  EXPECT_NE(h->last_error().find("command source lost"), std::string::npos) << h->last_error();
  EXPECT_EQ(counter(*h, "source_lost"), 1u);
  // holding: the head stays where it was (the writer's sine would have moved it); it settles onto
  // the hold within a few mrad after the report (its state's velocity change is limited by the
  // acceleration limit: kinematic_backend.hpp), where the sine would have moved it by tenths
  constexpr double kHoldTolerance = 0.005;
  auto s0 = probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(2000));
  ASSERT_TRUE(s0.has_value());
  double lo = s0->positions()[yaw], hi = lo;
  const int64_t until = mono_now_ns() + 1'000'000'000;
  while (mono_now_ns() < until) {
    auto s = probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(200));
    if (s) {
      lo = std::min(lo, s->positions()[yaw]);
      hi = std::max(hi, s->positions()[yaw]);
      EXPECT_LT(max_abs_diff(s->positions(), s0->positions()), kHoldTolerance);
    }
  }
  EXPECT_LT(hi - lo, kHoldTolerance);
  // a new source: recovery without a jump, status OK again
  std::vector<double> target = *profile.posture();
  target[yaw] = 0.0;
  const double vmax = profile.joints()[yaw].velocity_radps;
  double prev = s0->positions()[yaw];
  int64_t prev_ns = mono_now_ns();
  int64_t next_send = 0;
  double worst_speed = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    probe.send(profile, target, wall_now_ns());
  };
  auto back = probe.wait_state(
      [&](const msg::JointState& m) {
        const int64_t now = mono_now_ns();
        // samples are 10 ms apart at the source; measured here with the probe's jitter
        worst_speed =
            std::max(worst_speed, std::abs(m.positions()[yaw] - prev) /
                                      std::max(0.01, static_cast<double>(now - prev_ns) / 1e9));
        prev = m.positions()[yaw];
        prev_ns = now;
        return std::abs(m.positions()[yaw]) < 0.02;
      },
      milliseconds(10000), tick);
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(worst_speed, 1.5 * vmax) << "jumped on recovery";
  h = probe.wait_health([](const msg::Health& x) { return x.status() == msg::STATUS_OK; },
                        milliseconds(3000), tick);
  ASSERT_TRUE(h.has_value());
  expect_clean_sigterm(sut);
}

// ---- speech ----

TEST(Speech, SpeechBecomesAWavFileWhenThereIsNoAudioDevice) {
  Probe probe;
  const fs::path dir = fs::temp_directory_path() / ("mimic_ra_speech_" + std::to_string(getpid()));
  fs::remove_all(dir);
  test::Process sut(probe.args("fast", {"--set", "backend=kinematic", "--set", "speech.output=wav",
                                        "--set", "speech_dir=" + dir.string()}),
                    {}, true);
  ASSERT_TRUE(probe.speech->wait_for_readers(1, milliseconds(20000))) << sut.output();
  msg::Speech m;
  m.text("Hello operator. Teleoperation is ready.");
  m.language("en");
  // the writer's side of the match can come before the adapter's: sent again each second until
  // the adapter counts a request (reliable delivery is in order, so none comes after that one)
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 1'000'000'000;
    probe.speech->write(m);
  };
  auto h =
      probe.wait_health([](const msg::Health& x) { return counter(x, "speech_requests") >= 1; },
                        milliseconds(20000), tick);
  ASSERT_TRUE(h.has_value()) << sut.output();
  const uint64_t requests = counter(*h, "speech_requests");
  h = probe.wait_health(
      [&](const msg::Health& x) {
        return counter(x, "speech_files") >= 1 &&
               counter(x, "speech_files") + counter(x, "speech_dropped") >= requests;
      },
      milliseconds(30000));
  ASSERT_TRUE(h.has_value()) << "a wav file per request\n" << sut.output();
  EXPECT_EQ(counter(*h, "speech_errors"), 0u);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("speech_", 0) != 0 || e.path().extension() != ".wav") continue;
    ++files;
    EXPECT_GT(fs::file_size(e.path()), 10000u) << name;
  }
  EXPECT_EQ(files, counter(*h, "speech_files"));
  expect_clean_sigterm(sut);
  fs::remove_all(dir);
}

// ---- camera ----

TEST(Camera, HeadCameraFramesArePublishedOnRobotCamera) {
  Probe probe;
  auto images = probe.participant->reader<msg::ColorImage>("robot/camera", dds::Qos::video());
  test::Process sut(probe.args("fast", {"--set", "backend=mujoco", "--set", "robot=head_2dof",
                                        "--set", "camera_rate_hz=10", "--set", "camera.width=160",
                                        "--set", "camera.height=120", "--set",
                                        "camera.encoding=bgr8", "--set", "speech.output=off"}),
                    {}, true);
  auto h = probe.wait_health(
      [](const msg::Health& x) { return x.state() == msg::LIFECYCLE_ACTIVE; }, milliseconds(20000));
  ASSERT_TRUE(h.has_value()) << sut.output();
  if (h->last_error().find("no camera") != std::string::npos) {
    GTEST_SKIP() << "the adapter runs without a camera here: " << h->last_error();
  }
  std::optional<msg::ColorImage> img;
  const int64_t deadline = mono_now_ns() + 10'000'000'000LL;
  while (!img && mono_now_ns() < deadline) {
    if (images->wait(milliseconds(50))) img = images->take_latest();
  }
  ASSERT_TRUE(img.has_value()) << sut.output();
  EXPECT_EQ(img->width(), 160u);
  EXPECT_EQ(img->height(), 120u);
  EXPECT_EQ(img->step(), 480u);
  EXPECT_EQ(img->encoding(), "bgr8");
  EXPECT_EQ(img->data().size(), 160u * 120u * 3u);
  EXPECT_EQ(img->header().frame_id(), "camera");
  EXPECT_LT(std::llabs(wall_now_ns() - img->header().source_stamp_ns()), 5'000'000'000LL);
  EXPECT_EQ(img->intrinsics().width(), 160u);
  EXPECT_NEAR(img->intrinsics().fx(), 80.0 / std::tan(35.0 * M_PI / 180.0), 0.5);
  EXPECT_DOUBLE_EQ(img->intrinsics().cx(), 80.0);
  h = probe.wait_health([](const msg::Health& x) { return counter(x, "camera_frames") >= 5; },
                        milliseconds(5000));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(counter(*h, "camera_running"), 1u);
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  expect_clean_sigterm(sut);
}

TEST(Camera, NoGlContextMeansAWarningAndStatusDegradedNeverACrash) {
  // A library path where "libOSMesa" is not a library: the context cannot be made.
  const fs::path fake = fs::temp_directory_path() / ("mimic_ra_nogl_" + std::to_string(getpid()));
  fs::create_directories(fake);
  for (const char* n : {"libOSMesa.so.8", "libOSMesa.so"})
    std::ofstream(fake / n) << "not a library";
  Probe probe;
  auto images = probe.participant->reader<msg::ColorImage>("robot/camera", dds::Qos::video());
  test::Process sut(probe.args("fast", {"--set", "backend=mujoco", "--set", "robot=head_2dof",
                                        "--set", "camera.gl=osmesa", "--set", "speech.output=off"}),
                    {"LD_LIBRARY_PATH=" + fake.string()}, true);
  auto h = probe.wait_health(
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && x.status() == msg::STATUS_DEGRADED;
      },
      milliseconds(20000));
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_NE(h->last_error().find("no camera"), std::string::npos) << h->last_error();
  EXPECT_NE(h->last_error().find("OSMesa"), std::string::npos) << h->last_error();
  EXPECT_TRUE(sut.wait_for_line("WITHOUT the head camera", milliseconds(5000))) << sut.output();
  // the robot still works
  ASSERT_TRUE(probe.enable()) << sut.output();
  const auto profile = load("head_2dof");
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    probe.send(profile, {0.3, 0.1}, wall_now_ns());
  };
  ASSERT_TRUE(probe.wait_state(
      [](const msg::JointState& m) { return std::abs(m.positions()[0] - 0.3) < 0.02; },
      milliseconds(10000), tick));
  EXPECT_FALSE(images->take_latest().has_value());
  expect_clean_sigterm(sut);
  fs::remove_all(fake);
}

// ---- bad input ----

TEST(BadInput, WrongRobotNaNWrongNamesAndLateCommandsAreRejectedAndTheRobotHolds) {
  const auto profile = load("nao_v5");
  Probe probe;
  test::Process sut(
      probe.args("fast", {"--set", "backend=kinematic", "--set", "speech.output=off"}), {}, true);
  ASSERT_TRUE(probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000)))
      << sut.output();
  ASSERT_TRUE(probe.enable()) << sut.output();
  const auto q0 = *profile.posture();
  int64_t next_send = 0;
  int k = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    msg::JointCommand c;
    c.robot(profile.id());
    c.names(profile.joint_names());
    auto q = q0;
    q[0] = 1.0;
    const int kind = k++ % 6;
    switch (kind) {
      case 0: c.robot("bimanual"); break;
      case 1: q[3] = std::numeric_limits<double>::quiet_NaN(); break;
      case 2: c.names()[2] = "Tail"; break;
      case 3: q.pop_back(); break;
      default: break;  // valid, but published 1 s ago (4) or without a publish stamp (5)
    }
    c.positions(q);
    if (kind < 4) {
      probe.commands->write(c);
    } else {
      c.header().publish_stamp_ns(kind == 4 ? wall_now_ns() - 1'000'000'000 : 0);
      c.header().seq(static_cast<uint64_t>(k));
      probe.commands->write_verbatim(c);
    }
  };
  auto h = probe.wait_health(
      [](const msg::Health& x) {
        return counter(x, "rejected_robot") > 5 && counter(x, "rejected_nonfinite") > 5 &&
               counter(x, "rejected_names") > 5 && counter(x, "rejected_size") > 5 &&
               counter(x, "rejected_late") > 10;
      },
      milliseconds(10000), tick);
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_EQ(counter(*h, "commands_applied"), 0u);
  auto s = probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(2000));
  ASSERT_TRUE(s.has_value());
  EXPECT_LT(max_abs_diff(s->positions(), q0), 1e-9) << "moved on rejected commands";
  for (double v : s->positions()) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(sut.wait_for_line("joint_command ignored", milliseconds(2000)))
      << "a (rate-limited) log line says why";
  expect_clean_sigterm(sut);
}

TEST(Posture, HonouredWhenIdleRefusedWhileCommandsFlow) {
  const auto profile = load("nao_v5");
  Probe probe;
  test::Process sut(
      probe.args("fast", {"--set", "backend=kinematic", "--set", "speech.output=off"}), {}, true);
  ASSERT_TRUE(probe.posture->wait_for_readers(1, milliseconds(20000))) << sut.output();
  ASSERT_TRUE(probe.enable()) << sut.output();
  msg::PostureRequest p;
  p.robot("nao_v5");
  p.posture("crouch");
  p.blend_time_s(0.5);
  // sent again each second until the adapter counts it (the writer's side of the match can come
  // before the adapter's; reliable delivery is in order, so no copy comes after the counted one)
  int64_t next_request = 0;
  auto request = [&] {
    if (mono_now_ns() < next_request) return;
    next_request = mono_now_ns() + 1'000'000'000;
    probe.posture->write(p);
  };
  auto honoured =
      probe.wait_health([](const msg::Health& x) { return counter(x, "postures") >= 1; },
                        milliseconds(20000), request);
  ASSERT_TRUE(honoured.has_value()) << sut.output();
  const auto crouch = *profile.posture("crouch");
  ASSERT_TRUE(probe.wait_state(
      [&](const msg::JointState& m) { return max_abs_diff(m.positions(), crouch) < 1e-3; },
      milliseconds(10000)))
      << sut.output();
  auto idle = probe.wait_health([](const msg::Health&) { return true; }, milliseconds(3000));
  ASSERT_TRUE(idle.has_value());
  const uint64_t postures = counter(*idle, "postures");
  EXPECT_EQ(counter(*idle, "postures_refused"), 0u) << "honoured when idle";
  // commands flowing: a posture request is refused
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    probe.send(profile, crouch, wall_now_ns());
  };
  ASSERT_TRUE(
      probe.wait_health([](const msg::Health& x) { return counter(x, "commands_applied") > 5; },
                        milliseconds(5000), tick));
  p.posture("sit");
  probe.posture->write(p);
  auto h =
      probe.wait_health([](const msg::Health& x) { return counter(x, "postures_refused") == 1; },
                        milliseconds(5000), tick);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(counter(*h, "postures"), postures);
  expect_clean_sigterm(sut);
}

TEST(Walk, WalkCommandMovesTheBaseAndStopsWhenCommandsStop) {
  Probe probe;
  test::Process sut(
      probe.args("fast", {"--set", "backend=kinematic", "--set", "speech.output=off"}), {}, true);
  ASSERT_TRUE(probe.wait_state([](const msg::JointState&) { return true; }, milliseconds(20000)))
      << sut.output();
  ASSERT_TRUE(probe.enable()) << sut.output();
  int64_t next_send = 0;
  auto tick = [&] {
    if (mono_now_ns() < next_send) return;
    next_send = mono_now_ns() + 10'000'000;
    msg::WalkCommand w;
    w.robot("nao_v5");
    w.forward_mps(0.2);
    probe.walk->write(w);
  };
  auto h =
      probe.wait_health([](const msg::Health& x) { return counter(x, "base_distance_mm") >= 100; },
                        milliseconds(10000), tick);
  ASSERT_TRUE(h.has_value()) << sut.output();
  h = probe.wait_health([](const msg::Health& x) { return counter(x, "walk_timeouts") == 1; },
                        milliseconds(3000));
  ASSERT_TRUE(h.has_value()) << "the base stops when walk commands stop";
  const uint64_t stopped_at = counter(*h, "base_distance_mm");
  std::this_thread::sleep_for(milliseconds(500));
  h = probe.wait_health([](const msg::Health&) { return true; }, milliseconds(2000));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(counter(*h, "base_distance_mm"), stopped_at);
  expect_clean_sigterm(sut);
}

// ---- configuration ----

TEST(Config, BadValuesExitWithCode2) {
  for (const char* bad :
       {"robot=atlas", "backend=gazebo", "rate_hz=0", "camera.gl=vulkan", "command_timeout_s=-1"}) {
    test::Process p({ROBOT_ADAPTER_EXE, "--set", bad}, {}, true);
    const auto code = p.wait(milliseconds(10000));
    ASSERT_TRUE(code.has_value()) << bad;
    EXPECT_EQ(*code, 2) << bad << "\n" << p.output();
  }
}

}  // namespace
}  // namespace mimic::robot_adapter
