// safety_filter as a real process over DDS. The test plays the other processes through a probe
// participant: a fake robot (robot/joint_state at 100 Hz, executing every robot/joint_command it
// receives), the retargeter (robot/joint_target, robot/walk_target), the operator (safety/estop,
// operator/gamepad); it observes robot/joint_command, robot/walk_command, safety/status,
// mimic/health.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>

#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/robot_model/profile.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::safety_filter {
namespace {

using std::chrono::milliseconds;
constexpr int64_t kMs = 1'000'000;

// Domain: test::domain_for(); every test also has its own topic namespace.
std::string unique_namespace() {
  static int n = 0;
  return "sf" + std::to_string(getpid()) + "_" + std::to_string(++n);
}

robot_model::RobotProfile nao() {
  auto p = robot_model::RobotProfile::load_by_id("nao_v5");
  if (!p) throw std::runtime_error(p.error().message);
  return std::move(*p);
}

struct Received {
  msg::JointCommand cmd;
  int64_t at_mono;
};

class Rig : public test::HealthProbe {
 public:
  Rig() : HealthProbe(test::domain_for(), unique_namespace(), "fast", "rig"), profile(nao()) {
    if (!ok()) throw std::runtime_error("rig participant");
    state_out =
        participant->writer<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
    target_out =
        participant->writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
    walk_out =
        participant->writer<msg::WalkCommand>("robot/walk_target", dds::Qos::sensor_stream());
    estop_out = participant->writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    pad_out = participant->writer<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
    command_in =
        participant->reader<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
    walk_in =
        participant->reader<msg::WalkCommand>("robot/walk_command", dds::Qos::sensor_stream());
    status_in = participant->reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
    names = profile.joint_names();
    q = profile.posture("").value();
  }
  ~Rig() { stop_robot(); }

  std::vector<std::string> args(std::vector<std::string> extra,
                                const std::string& vendor = "fast") const {
    return HealthProbe::args(SAFETY_FILTER_EXE, vendor, std::move(extra));
  }

  // The fake robot: every 10 ms it executes the newest command and reports its state.
  void start_robot() {
    running = true;
    robot = std::thread([this] {
      msg::JointState s;
      s.robot("nao_v5");
      s.names(names);
      int64_t next = mono_now_ns();
      while (running) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          for (auto& c : command_in->take_all()) {
            if (follow && c.positions().size() == q.size()) q = c.positions();
            received.push_back({std::move(c), mono_now_ns()});
          }
          s.positions(q);
          s.velocities(std::vector<double>(q.size(), 0.0));
        }
        s.header().source_stamp_ns(wall_now_ns());
        state_out->write(s);
        next += 10 * kMs;
        const int64_t wait = next - mono_now_ns();
        if (wait > 0)
          std::this_thread::sleep_for(std::chrono::nanoseconds(wait));  // the robot's own cycle
      }
    });
  }
  void stop_robot() {
    running = false;
    if (robot.joinable()) robot.join();
  }
  std::vector<Received> commands_since(size_t from) {
    std::lock_guard<std::mutex> lock(mutex);
    return std::vector<Received>(
        received.begin() + static_cast<long>(std::min(from, received.size())), received.end());
  }
  size_t command_count() {
    std::lock_guard<std::mutex> lock(mutex);
    return received.size();
  }
  std::vector<double> robot_q() {
    std::lock_guard<std::mutex> lock(mutex);
    return q;
  }
  // Commands drained by the test itself (when the robot thread is not running).
  std::vector<msg::JointCommand> take_commands() { return command_in->take_all(); }

  void send_target(const std::vector<std::string>& tn, const std::vector<double>& tq,
                   float conf = 1.0f, uint32_t persons = 1, const std::string& robot_id = "nao_v5",
                   int64_t stamp = 0) {
    msg::JointTarget t;
    t.header().source_stamp_ns(stamp == 0 ? wall_now_ns() : stamp);
    t.robot(robot_id);
    t.names(tn);
    t.positions(tq);
    t.tracking_confidence(conf);
    t.persons_in_view(persons);
    target_out->write(t);
  }
  void send_estop(bool engage, bool reset, bool enable = false) {
    msg::EStop e;
    e.header().source_stamp_ns(wall_now_ns());
    e.engage(engage);
    e.reset(reset);
    e.enable(enable);
    e.source("process_test");
    e.reason(engage ? "test engage" : "test");
    estop_out->write(e);
  }
  void send_pad(uint32_t buttons) {
    msg::GamepadState g;
    g.header().source_stamp_ns(wall_now_ns());
    g.pad_id(3);
    g.connected(true);
    g.buttons(buttons);
    pad_out->write(g);
  }

  // Waits for a status satisfying pred; between polls runs tick (e.g. keep streaming targets).
  std::optional<msg::SafetyStatus> wait_status(
      const std::function<bool(const msg::SafetyStatus&)>& pred, milliseconds timeout,
      const std::function<void()>& tick = {}) {
    const int64_t deadline = mono_now_ns() + timeout.count() * kMs;
    while (mono_now_ns() < deadline) {
      if (tick) tick();
      if (status_in->wait(milliseconds(tick ? 5 : 20))) {
        for (auto& s : status_in->take_all()) {
          last_status = s;
          if (pred(s)) return s;
        }
      }
    }
    return std::nullopt;
  }
  // The operator's enable (the filter starts disabled): sent once the filter's e-stop reader has
  // matched (an enable published before the filter started is history to it), confirmed on
  // safety/status; tick runs meanwhile.
  bool enable(const std::function<void()>& tick = {}) {
    if (!estop_out->wait_for_readers(1, milliseconds(20000))) return false;
    send_estop(false, false, true);
    return wait_status([](const msg::SafetyStatus& s) { return s.enabled(); }, milliseconds(10000),
                       tick)
        .has_value();
  }
  // The first health report of the safety filter satisfying pred.
  std::optional<msg::Health> wait_health(const std::function<bool(const msg::Health&)>& pred,
                                         milliseconds timeout) {
    return wait_any_health(
        [&](const msg::Health& h) { return h.node_name() == "safety_filter" && pred(h); }, timeout);
  }

  robot_model::RobotProfile profile;
  std::unique_ptr<dds::Writer<msg::JointState>> state_out;
  std::unique_ptr<dds::Writer<msg::JointTarget>> target_out;
  std::unique_ptr<dds::Writer<msg::WalkCommand>> walk_out;
  std::unique_ptr<dds::Writer<msg::EStop>> estop_out;
  std::unique_ptr<dds::Writer<msg::GamepadState>> pad_out;
  std::unique_ptr<dds::Reader<msg::JointCommand>> command_in;
  std::unique_ptr<dds::Reader<msg::WalkCommand>> walk_in;
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> status_in;
  std::vector<std::string> names;
  std::vector<double> q;  // the robot's position
  bool follow = true;
  msg::SafetyStatus last_status;

 private:
  std::mutex mutex;
  std::vector<Received> received;
  std::atomic<bool> running{false};
  std::thread robot;
};

uint64_t counter(const msg::SafetyStatus& s, const std::string& name) {
  for (const auto& c : s.counters()) {
    if (c.name() == name) return c.value();
  }
  return 0;
}
uint64_t counter(const msg::Health& h, const std::string& name) {
  return test::counter_or(h, name, 0);
}

void expect_clean_sigterm(test::Process& sut) {
  sut.signal(SIGTERM);
  const auto code = sut.wait(milliseconds(3000));
  ASSERT_TRUE(code.has_value()) << "no exit within 3 s of SIGTERM";
  EXPECT_EQ(*code, 0) << sut.output();
}

// Streams a slow head nod (0.5 rad amplitude, 0.5 Hz) at 60 Hz; returns the target sent.
struct Streamer {
  Rig& rig;
  size_t hy;
  int64_t t0 = mono_now_ns();
  int64_t last = 0;
  double value = 0;
  void operator()() {
    const int64_t now = mono_now_ns();
    if (now - last < 16 * kMs) return;
    last = now;
    value = 0.5 * std::sin(2 * M_PI * 0.5 * static_cast<double>(now - t0) * 1e-9);
    auto q = rig.profile.posture("").value();
    q[hy] = value;
    rig.send_target(rig.names, q);
  }
};

TEST(SafetyFilterProcessTest, WaitsForTheRobotAndNeverCommandsBlind) {
  Rig rig;
  test::Process sut(rig.args({}), {}, true);
  // targets, but no robot: no command, status "waiting for the robot"
  const auto st =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_STALE; },
                      milliseconds(20000), [&] { rig.send_target({"HeadYaw"}, {0.2}); });
  ASSERT_TRUE(st) << sut.output();
  EXPECT_NE(st->reason().find("joint_state"), std::string::npos) << st->reason();
  EXPECT_EQ(st->robot(), "nao_v5");
  const int64_t until = mono_now_ns() + 1000 * kMs;
  while (mono_now_ns() < until) {
    rig.send_target({"HeadYaw"}, {0.2});
    std::this_thread::sleep_for(milliseconds(20));  // the retargeter's pace, not an oracle
  }
  EXPECT_TRUE(rig.take_commands().empty()) << "commanded without knowing where the robot is";
  // the robot appears: commands start, from where it is, for all 26 joints in profile order
  rig.start_robot();
  const auto ok =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() != msg::SAFETY_STALE; },
                      milliseconds(10000));
  ASSERT_TRUE(ok) << sut.output();
  const int64_t deadline = mono_now_ns() + 5000 * kMs;
  while (rig.command_count() == 0 && mono_now_ns() < deadline)
    std::this_thread::sleep_for(milliseconds(10));
  const auto cmds = rig.commands_since(0);
  ASSERT_FALSE(cmds.empty());
  const auto& c = cmds.front().cmd;
  EXPECT_EQ(c.robot(), "nao_v5");
  EXPECT_EQ(c.names(), rig.names);
  ASSERT_EQ(c.positions().size(), 26u);
  const auto start = rig.profile.posture("").value();
  for (size_t i = 0; i < 26; ++i) EXPECT_NEAR(c.positions()[i], start[i], 0.2) << rig.names[i];
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, StaleInputHoldsWithinTheConfiguredTimeThenGoesToTheSafePosture) {
  Rig rig;
  rig.start_robot();
  test::Process sut(
      rig.args({"--set", "watchdog.hold_after_s=0.2", "--set", "watchdog.safe_after_s=1.5", "--set",
                "watchdog.safe_posture=crouch", "--set", "ramp.ramp_time_s=0.3"}),
      {}, true);
  const size_t hy = *rig.profile.index("HeadYaw");
  Streamer stream{rig, hy};
  ASSERT_TRUE(rig.enable(std::ref(stream))) << sut.output();
  const auto following =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() <= msg::SAFETY_LIMITED; },
                      milliseconds(20000), std::ref(stream));
  ASSERT_TRUE(following) << rig.last_status.reason() << "\n" << sut.output();
  // follow for a second, then the retargeter goes silent
  const int64_t until = mono_now_ns() + 1000 * kMs;
  while (mono_now_ns() < until) {
    stream();
    std::this_thread::sleep_for(milliseconds(2));
  }
  const int64_t silent_at = stream.last;  // time of the last target
  const size_t from = rig.command_count();
  const auto holding =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_HOLDING; },
                      milliseconds(5000));
  const int64_t hold_seen = mono_now_ns();
  ASSERT_TRUE(holding) << rig.last_status.reason();
  EXPECT_NE(holding->reason().find("no fresh joint_target"), std::string::npos)
      << holding->reason();
  const double hold_s = static_cast<double>(hold_seen - silent_at) * 1e-9;
  std::printf("[stale] last target -> status HOLDING seen: %.1f ms (hold_after_s = 200 ms)\n",
              hold_s * 1e3);
  RecordProperty("stale_hold_ms", std::to_string(hold_s * 1e3));
  EXPECT_LT(hold_s, 0.2 + 0.5) << "generous bound: within the configured time plus scheduling";
  EXPECT_GE(hold_s, 0.2 - 0.01);
  // the commands: still flowing (100 Hz), and at rest shortly after the hold
  const auto ticks_since_hold = [&] {
    size_t n = 0;
    for (const auto& c : rig.commands_since(from)) n += c.at_mono >= hold_seen ? 1 : 0;
    return n;
  };
  ASSERT_TRUE(test::eventually([&] { return ticks_since_hold() > 60; }, milliseconds(10000)))
      << "the robot keeps receiving commands while holding: " << ticks_since_hold();
  const auto cmds = rig.commands_since(from);
  int64_t moving_until = 0;
  for (size_t k = 1; k < cmds.size(); ++k) {
    if (std::fabs(cmds[k].cmd.positions()[hy] - cmds[k - 1].cmd.positions()[hy]) > 1e-9)
      moving_until = cmds[k].at_mono;
  }
  const double stop_s = static_cast<double>(moving_until - silent_at) * 1e-9;
  std::printf(
      "[stale] last target -> last commanded motion: %.1f ms (the estimate is extrapolated 50 ms "
      "at most, "
      "then the command brakes)\n",
      stop_s * 1e3);
  RecordProperty("stale_stop_ms", std::to_string(stop_s * 1e3));
  EXPECT_LT(stop_s, 0.2 + 0.21 + 0.5) << "hold_after_s + v_max/a_max + generous scheduling";
  // Once holding (the filter has long taken the last target; `from` may precede its last few
  // targets on a loaded machine), every tick carries the newest target's source stamp.
  int64_t newest = 0;
  for (const auto& c : cmds) newest = std::max(newest, c.cmd.header().source_stamp_ns());
  size_t ticks = 0;
  for (const auto& c : cmds) {
    if (c.at_mono < hold_seen) continue;
    ++ticks;
    EXPECT_EQ(c.cmd.header().source_stamp_ns(), newest)
        << "ticks carry the newest target's source stamp";
  }
  EXPECT_GT(ticks, 30u) << "commands while holding";
  // later: the safe posture
  const auto stale = rig.wait_status(
      [](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_STALE; }, milliseconds(5000));
  ASSERT_TRUE(stale);
  EXPECT_NE(stale->reason().find("crouch"), std::string::npos) << stale->reason();
  const auto crouch = rig.profile.posture("crouch").value();
  const int64_t deadline = mono_now_ns() + 15000 * kMs;
  double err = 1e9;
  while (mono_now_ns() < deadline && err > 1e-3) {
    std::this_thread::sleep_for(milliseconds(50));
    const auto q = rig.robot_q();
    err = 0;
    for (size_t i = 0; i < q.size(); ++i) err = std::max(err, std::fabs(q[i] - crouch[i]));
  }
  EXPECT_LT(err, 1e-3) << "the robot reached the safe posture";
  EXPECT_GE(counter(rig.last_status, "stale_hold"), 1u);
  EXPECT_GE(counter(rig.last_status, "safe_posture"), 1u);
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, EstopLatchesUntilAnExplicitResetEvenIfSentBeforeTheFilterStarted) {
  Rig rig;
  rig.start_robot();
  rig.send_estop(true, false);  // latched (transient local): a late-joining filter still gets it
  test::Process sut(rig.args({"--set", "ramp.ramp_time_s=0.3"}), {}, true);
  const size_t hy = *rig.profile.index("HeadYaw");
  Streamer stream{rig, hy};
  auto st =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_ESTOPPED; },
                      milliseconds(20000), std::ref(stream));
  ASSERT_TRUE(st) << rig.last_status.reason() << "\n" << sut.output();
  EXPECT_TRUE(st->estop_latched());
  EXPECT_NE(st->reason().find("process_test"), std::string::npos) << st->reason();
  // targets stream, engage=false without reset: nothing moves, still latched
  rig.send_estop(false, false);
  const size_t from = rig.command_count();
  const int64_t until = mono_now_ns() + 1500 * kMs;
  while (mono_now_ns() < until) {
    stream();
    std::this_thread::sleep_for(milliseconds(2));
  }
  auto cmds = rig.commands_since(from);
  ASSERT_GT(cmds.size(), 100u);
  const auto start = rig.profile.posture("").value();
  for (const auto& c : cmds) {
    EXPECT_DOUBLE_EQ(c.cmd.positions()[hy], start[hy]) << "e-stop: the measured position";
    EXPECT_DOUBLE_EQ(c.cmd.velocities()[hy], 0.0);
  }
  st = rig.wait_status([](const msg::SafetyStatus&) { return true; }, milliseconds(2000));
  ASSERT_TRUE(st);
  EXPECT_EQ(st->code(), msg::SAFETY_ESTOPPED);
  EXPECT_TRUE(st->estop_latched());
  // an enable while latched is refused
  rig.send_estop(false, false, true);
  ASSERT_TRUE(rig.wait_health(
      [](const msg::Health& h) { return counter(h, "enables_refused") == 1; }, milliseconds(5000)));
  // the reset: no motion yet (a reset does not restart, ISO 13850) ...
  rig.send_estop(false, true);
  st = rig.wait_status([](const msg::SafetyStatus& s) { return !s.estop_latched(); },
                       milliseconds(5000), std::ref(stream));
  ASSERT_TRUE(st) << rig.last_status.reason();
  EXPECT_EQ(st->code(), msg::SAFETY_HOLDING);
  EXPECT_FALSE(st->enabled());
  EXPECT_NE(st->reason().find("enable"), std::string::npos) << st->reason();
  const size_t after_reset = rig.command_count();
  const int64_t until_r = mono_now_ns() + 500 * kMs;
  while (mono_now_ns() < until_r) {
    stream();
    std::this_thread::sleep_for(milliseconds(2));
  }
  for (const auto& c : rig.commands_since(after_reset)) {
    EXPECT_DOUBLE_EQ(c.cmd.positions()[hy], start[hy]) << "moved after a reset without an enable";
  }
  // ... until the enable: motion resumes (blended)
  ASSERT_TRUE(rig.enable(std::ref(stream)));
  st = rig.wait_status(
      [](const msg::SafetyStatus& s) {
        return !s.estop_latched() && s.code() <= msg::SAFETY_LIMITED;
      },
      milliseconds(5000), std::ref(stream));
  ASSERT_TRUE(st) << rig.last_status.reason();
  const size_t after = rig.command_count();
  const int64_t until2 = mono_now_ns() + 1500 * kMs;
  while (mono_now_ns() < until2) {
    stream();
    std::this_thread::sleep_for(milliseconds(2));
  }
  cmds = rig.commands_since(after);
  double span = 0;
  for (const auto& c : cmds) span = std::max(span, std::fabs(c.cmd.positions()[hy] - start[hy]));
  EXPECT_GT(span, 0.2) << "following again after the reset";
  EXPECT_EQ(counter(*st, "estop"), 1u);
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, ReleasingTheDeadmanStopsMotion) {
  Rig rig;
  rig.start_robot();
  test::Process sut(rig.args({"--set", "deadman.button=right_shoulder", "--set", "deadman.modes=[]",
                              "--set", "ramp.ramp_time_s=0.3"}),
                    {}, true);
  const size_t hy = *rig.profile.index("HeadYaw");
  Streamer stream{rig, hy};
  const uint32_t held = 1u << msg::BUTTON_RIGHT_SHOULDER;
  ASSERT_TRUE(rig.enable(std::ref(stream))) << sut.output();
  // no gamepad: deadman
  auto st =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_DEADMAN; },
                      milliseconds(20000), std::ref(stream));
  ASSERT_TRUE(st) << rig.last_status.reason() << "\n" << sut.output();
  // held: following
  auto with_pad = [&](uint32_t buttons) {
    return [&, buttons] {
      stream();
      static int64_t last = 0;
      if (mono_now_ns() - last > 16 * kMs) {
        last = mono_now_ns();
        rig.send_pad(buttons);
      }
    };
  };
  st = rig.wait_status([](const msg::SafetyStatus& s) { return s.code() <= msg::SAFETY_LIMITED; },
                       milliseconds(10000), with_pad(held));
  ASSERT_TRUE(st) << rig.last_status.reason();
  // released: deadman, and the commands come to rest
  st = rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_DEADMAN; },
                       milliseconds(5000), with_pad(0));
  ASSERT_TRUE(st);
  EXPECT_NE(st->reason().find("right_shoulder"), std::string::npos) << st->reason();
  const auto tick = with_pad(0);
  const int64_t settle = mono_now_ns() + 500 * kMs;  // v_max/a_max = 0.21 s of braking at most
  while (mono_now_ns() < settle) tick(), std::this_thread::sleep_for(milliseconds(2));
  const size_t from = rig.command_count();
  const int64_t until = mono_now_ns() + 1000 * kMs;
  while (mono_now_ns() < until) tick(), std::this_thread::sleep_for(milliseconds(2));
  const auto cmds = rig.commands_since(from);
  ASSERT_GT(cmds.size(), 50u);
  for (const auto& c : cmds)
    EXPECT_DOUBLE_EQ(c.cmd.positions()[hy], cmds.front().cmd.positions()[hy]);
  EXPECT_GE(counter(*st, "deadman"), 2u);
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, ActivationBlendsFromTheMeasuredStateWithoutAJump) {
  Rig rig;
  rig.start_robot();
  test::Process sut(rig.args({"--set", "ramp.ramp_time_s=1.0"}), {}, true);
  const size_t hy = *rig.profile.index("HeadYaw");
  ASSERT_TRUE(rig.enable()) << sut.output();
  // the robot is at rest at HeadYaw 0 and commanded there; then the target asks for 1.5 rad
  const auto waiting = rig.wait_status(
      [](const msg::SafetyStatus& s) {
        return s.code() == msg::SAFETY_HOLDING &&
               s.reason().find("first joint_target") != std::string::npos;
      },
      milliseconds(20000));
  ASSERT_TRUE(waiting) << sut.output();
  const size_t from = rig.command_count();
  auto target = rig.profile.posture("").value();
  target[hy] = 1.5;
  const int64_t until = mono_now_ns() + 2500 * kMs;
  while (mono_now_ns() < until) {
    rig.send_target(rig.names, target);
    std::this_thread::sleep_for(milliseconds(16));
  }
  const auto cmds = rig.commands_since(from);
  ASSERT_GT(cmds.size(), 100u);
  const double vmax = rig.profile.joints()[hy].velocity_radps;
  // speeds over the commands' own stamps (each the time of the step that computed it; a late step
  // on a loaded machine moves further, over a longer interval), over intervals of at least 8 ms
  // (as mimic monitor differences them): a command per target plus the 100 Hz ticks makes steps
  // of under a millisecond, whose speed is noise
  double biggest_step = 0, fastest = 0;
  size_t anchor = 0;
  for (size_t k = 1; k < cmds.size(); ++k) {
    const double step = std::fabs(cmds[k].cmd.positions()[hy] - cmds[k - 1].cmd.positions()[hy]);
    biggest_step = std::max(biggest_step, step);
    const double dt = static_cast<double>(cmds[k].cmd.header().publish_stamp_ns() -
                                          cmds[anchor].cmd.header().publish_stamp_ns()) *
                      1e-9;
    if (dt >= 0.008) {
      const double v =
          std::fabs(cmds[k].cmd.positions()[hy] - cmds[anchor].cmd.positions()[hy]) / dt;
      fastest = std::max(fastest, v);
      anchor = k;
    }
  }
  std::printf(
      "[activation] largest step between consecutive commands: %.4f rad, fastest %.2f rad/s (v_max "
      "%.2f)\n",
      biggest_step, fastest, vmax);
  EXPECT_LE(biggest_step, vmax * 0.03 + 1e-9)
      << "no jump: never more than the robot can move in three periods";
  // a 1 s smoothstep blend of 1.5 rad peaks at 2.25 rad/s; around it a ripple: each target updates
  // the Kalman estimate the blend heads for, and the follower closes that change in the (short)
  // step the target arrives in (seen up to 2.56 rad/s over 8 ms)
  EXPECT_LT(fastest, 1.25 * 2.25) << "the blend's peak and its ripple";
  EXPECT_NEAR(cmds.back().cmd.positions()[hy], 1.5, 1e-3);
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, RefusedTargetsAreCountedAndNeverMoveTheRobot) {
  Rig rig;
  rig.start_robot();
  test::Process sut(rig.args({}), {}, true);
  const auto waiting =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_HOLDING; },
                      milliseconds(20000));
  ASSERT_TRUE(waiting) << sut.output();
  const size_t from = rig.command_count();
  const auto st = rig.wait_status(
      [](const msg::SafetyStatus& s) {
        return counter(s, "name_rejected") > 0 && counter(s, "robot_rejected") > 0 &&
               counter(s, "nan_rejected") > 0 && counter(s, "gate_rejected") > 0 &&
               counter(s, "malformed_rejected") > 0;
      },
      milliseconds(10000),
      [&] {
        rig.send_target({"HeadYaw", "Tail"}, {0.5, 0.5});
        rig.send_target({"HeadYaw"}, {0.5}, 1.0f, 1, "bimanual");
        rig.send_target({"HeadYaw"}, {std::nan("")});
        rig.send_target({"HeadYaw"}, {0.5}, 1.0f, 3);
        rig.send_target({"HeadYaw"}, {0.5, 0.6});
        std::this_thread::sleep_for(milliseconds(20));
      });
  ASSERT_TRUE(st) << rig.last_status.reason();
  EXPECT_EQ(st->code(), msg::SAFETY_HOLDING) << "nothing acceptable arrived: still waiting";
  EXPECT_GT(st->interventions(), 4u);
  for (const auto& c : rig.commands_since(from)) EXPECT_DOUBLE_EQ(c.cmd.positions()[0], 0.0);
  const auto h = rig.wait_health(
      [](const msg::Health& x) { return counter(x, "name_rejected") > 0; }, milliseconds(5000));
  ASSERT_TRUE(h) << "counters are mirrored into mimic/health";
  EXPECT_GT(counter(*h, "targets_received"), counter(*h, "targets_accepted"));
  EXPECT_EQ(h->status(), msg::STATUS_DEGRADED) << h->last_error();
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, ATargetIsCommandedPromptlyWithItsSourceStampOnCyclone) {
  Rig rig;
  rig.start_robot();
  rig.follow = true;
  test::Process sut(rig.args({"--set", "ramp.enabled=false"}, "cyclone"), {}, true);
  const size_t hy = *rig.profile.index("HeadYaw");
  Streamer stream{rig, hy};
  ASSERT_TRUE(rig.enable(std::ref(stream))) << sut.output();
  const auto ok =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() <= msg::SAFETY_LIMITED; },
                      milliseconds(30000), std::ref(stream));
  ASSERT_TRUE(ok) << rig.last_status.reason() << "\n" << sut.output();
  // stamped targets at 60 Hz: each comes back as a command carrying its stamp
  std::vector<int64_t> sent;
  const int64_t until = mono_now_ns() + 2000 * kMs;
  const size_t from = rig.command_count();
  auto q = rig.profile.posture("").value();
  int64_t stamp = 1'000'000'000'000'000'000;
  while (mono_now_ns() < until) {
    q[hy] = 0.3 * std::sin(static_cast<double>(sent.size()) * 0.05);
    rig.send_target(rig.names, q, 1.0f, 1, "nao_v5", ++stamp);
    sent.push_back(stamp);
    std::this_thread::sleep_for(milliseconds(16));
  }
  // every command carries the newest target's stamp until the next: the last one's comes eventually
  EXPECT_TRUE(test::eventually(
      [&] {
        for (const auto& c : rig.commands_since(from)) {
          if (c.cmd.header().source_stamp_ns() == sent.back()) return true;
        }
        return false;
      },
      milliseconds(10000)))
      << "no command carries the last target's stamp";
  size_t seen = 0;
  for (const auto& c : rig.commands_since(from)) {
    const int64_t s = c.cmd.header().source_stamp_ns();
    if (s > 1'000'000'000'000'000'000 && std::find(sent.begin(), sent.end(), s) != sent.end())
      ++seen;
  }
  EXPECT_GT(seen, sent.size() * 8 / 10) << "commands carry their target's source stamp";
  // walking: clipped to the configured limits
  msg::WalkCommand w;
  w.robot("nao_v5");
  w.forward_mps(1.0);
  w.turn_radps(-2.0);
  double fwd = 0, turn = 0;
  const int64_t wuntil = mono_now_ns() + 3000 * kMs;
  while (mono_now_ns() < wuntil && (fwd < 0.1 - 1e-9 || turn > -0.5 + 1e-9)) {
    rig.walk_out->write(w);
    std::this_thread::sleep_for(milliseconds(10));
    for (const auto& c : rig.walk_in->take_all()) {
      EXPECT_LE(c.forward_mps(), 0.1 + 1e-12);
      EXPECT_GE(c.turn_radps(), -0.5 - 1e-12);
      fwd = c.forward_mps();
      turn = c.turn_radps();
    }
  }
  EXPECT_NEAR(fwd, 0.1, 1e-9);
  EXPECT_NEAR(turn, -0.5, 1e-9);
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, TheEstopToolEngagesAndResetsAndWaitsForTheConfirmation) {
  Rig rig;
  // no safety filter: the tool says so (exit 4) instead of pretending
  {
    test::Process tool(test::node_args(SAFETY_ESTOP_EXE, "fast", rig.cfg.domain_id,
                                       rig.cfg.topic_namespace, {"--set", "wait_s=1"}),
                       {}, true);
    const auto code = tool.wait(milliseconds(10000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 4) << tool.output();
  }
  rig.start_robot();
  test::Process sut(rig.args({}), {}, true);
  ASSERT_TRUE(
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_HOLDING; },
                      milliseconds(20000)))
      << sut.output();
  auto tool_args = [&](std::vector<std::string> extra) {
    return test::node_args(SAFETY_ESTOP_EXE, "cyclone", rig.cfg.domain_id, rig.cfg.topic_namespace,
                           std::move(extra));
  };
  {
    test::Process engage(tool_args({"--set", "reason=test"}), {}, true);
    const auto code = engage.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 0) << engage.output();
  }
  auto st =
      rig.wait_status([](const msg::SafetyStatus& s) { return s.code() == msg::SAFETY_ESTOPPED; },
                      milliseconds(5000));
  ASSERT_TRUE(st);
  EXPECT_NE(st->reason().find("safety_estop: test"), std::string::npos) << st->reason();
  std::this_thread::sleep_for(milliseconds(300));
  st = rig.wait_status([](const msg::SafetyStatus&) { return true; }, milliseconds(2000));
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->estop_latched()) << "still latched after the tool exited";
  {
    test::Process reset(tool_args({"--set", "action=reset"}), {}, true);
    const auto code = reset.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 0) << reset.output();
  }
  st = rig.wait_status([](const msg::SafetyStatus& s) { return !s.estop_latched(); },
                       milliseconds(5000));
  ASSERT_TRUE(st);
  EXPECT_NE(st->code(), msg::SAFETY_ESTOPPED);
  EXPECT_FALSE(st->enabled()) << "a reset does not enable";
  {
    test::Process enable(tool_args({"--set", "action=enable"}), {}, true);
    const auto code = enable.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 0) << enable.output();
  }
  st = rig.wait_status([](const msg::SafetyStatus& s) { return s.enabled(); }, milliseconds(5000));
  ASSERT_TRUE(st) << rig.last_status.reason();
  // an enable while latched: the tool says it was refused (exit 4), and nothing is enabled
  rig.send_estop(true, false);
  ASSERT_TRUE(rig.wait_status([](const msg::SafetyStatus& s) { return s.estop_latched(); },
                              milliseconds(5000)));
  {
    test::Process enable(tool_args({"--set", "action=enable", "--set", "wait_s=3"}), {}, true);
    const auto code = enable.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 4) << enable.output();
    EXPECT_NE(enable.output().find("latched"), std::string::npos) << enable.output();
  }
  st = rig.wait_status([](const msg::SafetyStatus&) { return true; }, milliseconds(2000));
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->estop_latched());
  EXPECT_FALSE(st->enabled());
  expect_clean_sigterm(sut);
}

TEST(SafetyFilterProcessTest, BadConfigurationExitsWithCode2) {
  Rig rig;
  for (const auto& bad :
       std::vector<std::vector<std::string>>{{"--set", "robot=r2d2"},
                                             {"--set", "watchdog.safe_posture=dance"},
                                             {"--set", "deadman.button=trigger"},
                                             {"--set", "jump.joint_overrides={Tail: 1}"},
                                             {"--set", "jump.joint_overrides={LHand: 20}"},
                                             {"--set", "jump.joint_overrides=[LHand=1]"},
                                             {"--set", "kalman.process_noise=-1"}}) {
    test::Process sut(rig.args(bad), {}, true);
    const auto code = sut.wait(milliseconds(10000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << bad[1] << "\n" << sut.output();
  }
}

}  // namespace
}  // namespace mimic::safety_filter
