// The console page in a real browser (Debian's chromium, headless, driven by puppeteer-core:
// js/console_page.mjs) against a running pipeline of real processes on one DDS domain:
//   mimic_replay (CMU 01_01 as an MVN UDP stream, looped) -> mvn_gateway -> retargeter ->
//   safety_filter -> robot_adapter (kinematic NAO); camera_gateway (test pattern) -> video_splitter
// and the console. What the page shows is checked in the page; what a click does is checked on
// the robot's own topic (robot/joint_state) and in the components' health.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "console_support.hpp"
#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "operator.hpp"
#include "temp_dir.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;
using test::ConsoleUnderTest;

// robot/joint_state as the test sees it: (publish stamp, positions), in arrival order.
class StateLog {
 public:
  StateLog(dds::Participant& p)
      : reader_(p.reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream())) {
    thread_ = std::thread([this] {
      while (!stop_) {
        if (!reader_->wait(milliseconds(20))) continue;
        for (auto& s : reader_->take_all()) {
          std::lock_guard<std::mutex> lock(mutex_);
          samples_.emplace_back(s.header().publish_stamp_ns(), s.positions());
        }
      }
    });
  }
  ~StateLog() {
    stop_ = true;
    thread_.join();
  }
  std::vector<std::pair<int64_t, std::vector<double>>> samples() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  std::unique_ptr<dds::Reader<msg::JointState>> reader_;
  std::mutex mutex_;
  std::vector<std::pair<int64_t, std::vector<double>>> samples_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// When the robot held after a click at t_ns: the first state sample from which every joint
// stays within 1 mrad for the next 300 ms of samples. -1: never (within the log), -2: the robot
// was not moving before the click (no measure).
double hold_latency_ms(const std::vector<std::pair<int64_t, std::vector<double>>>& s, int64_t t) {
  constexpr int64_t kSettle = 300'000'000;
  // moving before: more than 5 mrad within the 300 ms before the click
  size_t before = 0;
  while (before < s.size() && s[before].first < t - kSettle) ++before;
  double moved = 0;
  for (size_t j = before; j < s.size() && s[j].first < t; ++j)
    moved = std::max(moved, max_abs_diff(s[j].second, s[before].second));
  if (moved < 0.005) return -2;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i].first < t) continue;
    bool still = true, enough = false;
    for (size_t j = i + 1; j < s.size() && still; ++j) {
      if (s[j].first > s[i].first + kSettle) {
        enough = true;
        break;
      }
      still = max_abs_diff(s[j].second, s[i].second) < 0.001;
    }
    if (still && enough) return static_cast<double>(s[i].first - t) * 1e-6;
  }
  return -1;
}

double pct(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return NAN;
  return v[std::min(v.size() - 1,
                    static_cast<size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5))];
}

struct Pipeline {
  test::HealthProbe probe{test::domain_for(), test::topic_namespace()};
  test::TempDir state;  // this pipeline's own persisted e-stop latches
  std::vector<std::unique_ptr<test::Process>> procs;
  test::Process* retargeter = nullptr;
  ConsoleUnderTest console;

  test::Process* add(const std::string& exe, const std::string& name,
                     std::vector<std::string> extra) {
    procs.push_back(std::make_unique<test::Process>(
        test::named_node_args(exe, name, test::domain_for(), std::move(extra)),
        std::vector<std::string>{"MIMIC_STATE_DIR=" + state.path()}, true));
    return procs.back().get();
  }
  std::string outputs() {
    std::string s;
    for (auto& p : procs) s += p->output();
    return s + (console.process ? console.process->output() : "");
  }
  // Everything up, the robot enabled by the operator's tool, motion streaming.
  ::testing::AssertionResult start(bool video) {
    if (!probe.ok()) return ::testing::AssertionFailure() << "no probe participant";
    add(ROBOT_ADAPTER_EXE, "adapter", {"--set", "backend=kinematic", "--set", "speech.output=off"});
    add(SAFETY_FILTER_EXE, "safety", {});
    retargeter = add(RETARGETER_EXE, "retargeter", {});
    add(MVN_GATEWAY_EXE, "mvn", {"--set", "bind_address=127.0.0.1", "--set", "port=0"});
    if (video) {
      add(CAMERA_GATEWAY_EXE, "camera",
          {"--set", "source=pattern", "--set", "rate_hz=15", "--set", "width=320", "--set",
           "height=240"});
      add(VIDEO_SPLITTER_EXE, "splitter", {});
    }
    if (!console.start(test::domain_for(), {"--set", "health_period_s=0.2"}))
      return ::testing::AssertionFailure() << "console did not start\n" << outputs();
    for (const char* who : {"adapter", "safety", "retargeter", "mvn"})
      if (!probe.wait_active(who, milliseconds(60000)))
        return ::testing::AssertionFailure() << who << " not active\n" << outputs();
    auto mvn = probe.wait_health(
        "mvn", [](const msg::Health& h) { return test::counter_or(h, "port", 0) != 0; },
        milliseconds(20000));
    if (!mvn) return ::testing::AssertionFailure() << "mvn_gateway reported no port";
    add(MVN_REPLAY_EXE, "replay",
        {"--set", "destination_port=" + std::to_string(test::counter_or(*mvn, "port", 0)), "--set",
         "loop=true"});
    auto e = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "enable");
    if (!e.ok()) return ::testing::AssertionFailure() << "enable: " << e.output;
    return ::testing::AssertionSuccess();
  }
};

std::string screenshot_dir() {
  std::filesystem::create_directories(CONSOLE_SCREENSHOT_DIR);
  return CONSOLE_SCREENSHOT_DIR;
}

TEST(ConsolePage, ShowsThePipelineLiveAndAClickStopsTheRobotResetOnlyConfirmedNeverStale) {
  ASSERT_EQ(test::console_npm(), "");
  Pipeline p;
  ASSERT_TRUE(p.start(true));
  const std::string expect = "adapter,safety,retargeter,mvn,camera,splitter,replay,console";

  // 1. the page loads: every component alive, the plot moves, both video views change; the
  //    screenshot is checked in the browser (e-stop red, alive rows green, not blank)
  {
    auto s = test::node_script(
        "console_page.mjs",
        {"--url", p.console.url(), "--scenario", "load", "--expect", expect, "--expect-stereo",
         "--out", screenshot_dir(), "--timeout-s", "90", "--chromium", CHROMIUM_EXE});
    auto rc = s->wait(milliseconds(150000));
    s->drain();
    ASSERT_EQ(rc.value_or(-1), 0) << s->output() << p.console.process->output();
    auto last = test::final_line(s->output());
    EXPECT_TRUE(last.value("ok", false)) << last.dump();
    EXPECT_TRUE(std::filesystem::exists(screenshot_dir() + "/console.png"));
  }

  // 2. e-stop clicks: each makes the robot hold (seen on robot/joint_state); reset needs the
  //    confirmation (an unconfirmed one changes nothing), enable re-arms
  StateLog states(*p.probe.participant);
  const int cycles = 10;
  auto s = test::node_script("console_page.mjs", {"--url", p.console.url(), "--scenario", "estop",
                                                  "--cycles", std::to_string(cycles), "--timeout-s",
                                                  "200", "--chromium", CHROMIUM_EXE});
  auto rc = s->wait(milliseconds(240000));
  s->drain();
  ASSERT_EQ(rc.value_or(-1), 0) << s->output() << p.console.process->output();
  std::vector<int64_t> clicks;
  int unconfirmed_ignored = 0, resets = 0;
  for (const auto& j : test::json_lines(s->output())) {
    const std::string ev = j.value("event", "");
    if (ev == "estop_click") clicks.push_back(j["t_ns"].get<int64_t>());
    if (ev == "unconfirmed_reset_ignored") ++unconfirmed_ignored;
    if (ev == "reset") ++resets;
  }
  ASSERT_EQ(clicks.size(), static_cast<size_t>(cycles)) << s->output();
  EXPECT_GE(unconfirmed_ignored, 1) << s->output();
  EXPECT_EQ(resets, cycles);
  // let the last hold settle in the log
  const int64_t last_click = clicks.back();
  ASSERT_TRUE(test::eventually(
      [&] {
        auto v = states.samples();
        return !v.empty() && v.back().first > last_click + 1'000'000'000LL;
      },
      milliseconds(20000)));
  const auto log = states.samples();
  std::vector<double> holds;
  for (int64_t t : clicks) {
    const double ms = hold_latency_ms(log, t);
    EXPECT_NE(ms, -1) << "no hold after the click at " << t;
    if (ms >= 0) {
      holds.push_back(ms);
      EXPECT_LT(ms, 1000) << "the robot held only " << ms << " ms after the click";
    }
  }
  ASSERT_GE(holds.size(), static_cast<size_t>(cycles / 2))
      << "the robot was not moving at most clicks";
  std::printf(
      "e-stop click -> robot/joint_state hold (%zu clicks): p50 %.1f ms, p99 %.1f ms, max %.1f "
      "ms\n",
      holds.size(), pct(holds, 50), pct(holds, 99), pct(holds, 100));
  ::testing::Test::RecordProperty("estop_click_to_hold_p50_ms", std::to_string(pct(holds, 50)));
  ::testing::Test::RecordProperty("estop_click_to_hold_p99_ms", std::to_string(pct(holds, 99)));
  // the adapter and the filter counted every engage from the console
  auto h = p.probe.wait_health(
      "adapter", [&](const msg::Health& x) { return test::counter_or(x, "estops", 0) >= cycles; },
      milliseconds(10000));
  EXPECT_TRUE(h) << "robot_adapter did not count " << cycles << " e-stops";
  auto ch = p.probe.wait_health(
      "console",
      [&](const msg::Health& x) {
        return test::counter_or(x, "estops_sent", 0) == static_cast<uint64_t>(cycles) &&
               test::counter_or(x, "resets_sent", 0) == static_cast<uint64_t>(cycles);
      },
      milliseconds(10000));
  ASSERT_TRUE(ch) << "console counters";

  // 3. a stale page cannot reset: with the e-stop latched, the console is frozen (SIGSTOP) under
  //    the page; the page shows STALE and refuses reset / enable; after SIGCONT the e-stop is
  //    still latched and the console sent no reset
  auto e = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "engage");
  ASSERT_TRUE(e.ok()) << e.output;
  auto st =
      test::node_script("console_page.mjs", {"--url", p.console.url(), "--scenario", "stale",
                                             "--timeout-s", "90", "--chromium", CHROMIUM_EXE});
  ASSERT_TRUE(st->wait_for_line("\"event\":\"ready\"", milliseconds(90000))) << st->output();
  p.console.process->signal(SIGSTOP);
  const bool stale = st->wait_for_line("\"event\":\"stale\"", milliseconds(30000));
  p.console.process->signal(SIGCONT);
  ASSERT_TRUE(stale) << st->output();
  rc = st->wait(milliseconds(60000));
  st->drain();
  EXPECT_EQ(rc.value_or(-1), 0) << st->output();
  auto status =
      p.probe.participant->reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
  auto latched = test::HealthProbe::wait_sample<msg::SafetyStatus>(
      *status, [](const msg::SafetyStatus&) { return true; }, milliseconds(10000));
  ASSERT_TRUE(latched);
  EXPECT_TRUE(latched->estop_latched()) << "the e-stop was reset from a stale page";
  auto after = p.probe.wait_health(
      "console", [](const msg::Health&) { return true; }, milliseconds(10000));
  ASSERT_TRUE(after);
  EXPECT_EQ(test::counter_or(*after, "resets_sent", 0), static_cast<uint64_t>(cycles));
}

TEST(ConsolePage, AKilledComponentTurnsRedOnThePageWithinTwoSeconds) {
  ASSERT_EQ(test::console_npm(), "");
  Pipeline p;
  ASSERT_TRUE(p.start(false));
  auto s = test::node_script("console_page.mjs",
                             {"--url", p.console.url(), "--scenario", "killed", "--instance",
                              "retargeter", "--timeout-s", "90", "--chromium", CHROMIUM_EXE});
  ASSERT_TRUE(s->wait_for_line("\"event\":\"ready\"", milliseconds(90000))) << s->output();
  const int64_t killed_ns = wall_now_ns();
  p.retargeter->signal(SIGKILL);
  auto rc = s->wait(milliseconds(60000));
  s->drain();
  ASSERT_EQ(rc.value_or(-1), 0) << s->output();
  int64_t red_ns = 0;
  for (const auto& j : test::json_lines(s->output()))
    if (j.value("event", "") == "red") red_ns = j["t_ns"].get<int64_t>();
  ASSERT_GT(red_ns, 0) << s->output();
  const double seconds = static_cast<double>(red_ns - killed_ns) * 1e-9;
  std::printf("retargeter SIGKILLed: red on the page after %.2f s\n", seconds);
  ::testing::Test::RecordProperty("killed_to_red_s", std::to_string(seconds));
  EXPECT_GT(seconds, 0);
  EXPECT_LE(seconds, 2.0) << "the page showed the killed component alive for too long";
}

}  // namespace
}  // namespace mimic
