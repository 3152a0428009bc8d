// An e-stop that nothing forgets (docs/safety.md, "E-stop"): targets stream (as the retargeter
// sends them) -> safety_filter -> robot_adapter (kinematic NAO), all real processes, the operator's
// actions through the shipped safety_estop tool.
//   1. fresh start (no persisted state): the robot does not move until an operator's enable;
//   2. enable: it follows; engage (the tool exits: no writer keeps the engage alive);
//   3. kill -9 the filter and the adapter, start them again: both come up latched from their
//      state files, and the robot does not move;
//   4. reset: still no motion (a reset does not restart); 5. enable: it follows again.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/robot_model/profile.hpp"
#include "operator.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

std::vector<std::string> args(const std::string& exe, const std::string& name,
                              std::vector<std::string> extra = {}) {
  return test::named_node_args(exe, name, test::domain_for(), std::move(extra));
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class Operator {
 public:
  Operator() : probe(test::domain_for(), test::topic_namespace()) {
    targets = probe.participant->writer<msg::JointTarget>("robot/joint_target",
                                                          dds::Qos::sensor_stream());
    states = probe.participant->reader<msg::JointState>(
        "robot/joint_state", dds::Qos{"probe", dds::Qos::Reliability::best_effort,
                                      dds::Qos::Durability::volatile_, 1024});
    status =
        probe.participant->reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
    t.robot("nao_v5");
    t.names({"LShoulderPitch", "RShoulderPitch"});
    t.tracking_confidence(1.0f);
    t.persons_in_view(1);
    start = mono_now_ns();
  }
  // Streams the shoulder swing for `ms` at the retargeter's pace; returns the range of
  // LShoulderPitch the robot reported meanwhile (NaN: no joint_state at all).
  double swing(int64_t ms) {
    // only the robot's motion from now on (not states queued before, e.g. of a killed adapter: a
    // restarted simulation starts in its neutral posture)
    states->take_all();
    double lo = 10, hi = -10;
    bool any = false;
    const int64_t until = mono_now_ns() + ms * 1'000'000;
    while (mono_now_ns() < until) {
      const double s = static_cast<double>(mono_now_ns() - start) * 1e-9;
      const double v = 1.0 + 0.5 * std::sin(2 * M_PI * 0.5 * s);
      t.positions({v, v});
      t.header().source_stamp_ns(wall_now_ns());
      targets->write(t);
      for (auto& st : states->take_all()) {
        for (size_t k = 0; k < st.names().size(); ++k) {
          if (st.names()[k] == "LShoulderPitch") {
            lo = std::min(lo, st.positions()[k]);
            hi = std::max(hi, st.positions()[k]);
            any = true;
          }
        }
      }
      std::this_thread::sleep_for(milliseconds(16));  // the retargeter's pace, not an oracle
    }
    return any ? hi - lo : NAN;
  }
  // Swings until the robot follows (range > 0.2 rad within a window) or 30 s pass.
  bool follows() {
    const int64_t deadline = mono_now_ns() + 30'000'000'000LL;
    while (mono_now_ns() < deadline) {
      const double r = swing(1500);
      if (r > 0.2) return true;
    }
    return false;
  }
  bool active(const std::string& instance) {
    return probe.wait_active(instance, milliseconds(30000));
  }
  test::HealthProbe probe;
  std::unique_ptr<dds::Writer<msg::JointTarget>> targets;
  std::unique_ptr<dds::Reader<msg::JointState>> states;
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> status;
  msg::JointTarget t;
  int64_t start = 0;
};

TEST(EStopRestart,
     AnEngagedEStopSurvivesKill9OfTheFilterAndTheAdapterAndNothingMovesUntilResetAndEnable) {
  Operator op;
  ASSERT_TRUE(op.probe.ok());
  const auto adapter_args =
      args(ROBOT_ADAPTER_EXE, "adapter",
           {"--set", "backend=kinematic", "--set", "robot=nao_v5", "--set", "speech.output=off"});
  const auto safety_args = args(SAFETY_FILTER_EXE, "safety", {"--set", "robot=nao_v5"});
  auto adapter = std::make_unique<test::Process>(adapter_args, std::vector<std::string>{}, true);
  auto safety = std::make_unique<test::Process>(safety_args, std::vector<std::string>{}, true);
  ASSERT_TRUE(op.active("safety")) << safety->output();
  ASSERT_TRUE(op.active("adapter")) << adapter->output();

  // 1. a fresh start: targets stream, nothing moves
  const double idle = op.swing(2500);
  ASSERT_FALSE(std::isnan(idle)) << "no joint_state";
  EXPECT_LT(idle, 0.002) << "the robot moved at start-up without an operator's enable";
  // 2. enable -> follows; engage -> both latch (the tool exits: nothing keeps the engage alive)
  auto r = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "enable");
  ASSERT_TRUE(r.ok()) << r.output;
  ASSERT_TRUE(op.follows()) << "the robot did not follow after the enable";
  r = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "engage");
  ASSERT_TRUE(r.ok()) << r.output;
  ASSERT_TRUE(op.probe.wait_health(
      "adapter", [](const msg::Health& h) { return test::counter_or(h, "estop_latched") == 1; },
      milliseconds(10000)));
  const std::string dir = test::Process::state_dir();
  const std::string ns = test::topic_namespace();
  EXPECT_NE(read_file(dir + "/" + ns + "safety.estop.yaml").find("latched: true"),
            std::string::npos);
  EXPECT_NE(read_file(dir + "/" + ns + "adapter.estop.yaml").find("latched: true"),
            std::string::npos);

  // 3. kill -9 both, start them again (as `restart: unless-stopped` would)
  safety->signal(SIGKILL);
  adapter->signal(SIGKILL);
  ASSERT_TRUE(safety->wait(milliseconds(5000)).has_value());
  ASSERT_TRUE(adapter->wait(milliseconds(5000)).has_value());
  adapter = std::make_unique<test::Process>(adapter_args, std::vector<std::string>{}, true);
  safety = std::make_unique<test::Process>(safety_args, std::vector<std::string>{}, true);
  auto h = op.probe.wait_health(
      "adapter",
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && test::counter_or(x, "estop_latched") == 1;
      },
      milliseconds(30000));
  ASSERT_TRUE(h) << "the restarted adapter forgot the e-stop\n" << adapter->output();
  auto hs = op.probe.wait_health(
      "safety",
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && test::counter_or(x, "estop_latched") == 1;
      },
      milliseconds(30000));
  ASSERT_TRUE(hs) << "the restarted safety filter forgot the e-stop\n" << safety->output();
  const double latched = op.swing(2500);
  ASSERT_FALSE(std::isnan(latched));
  EXPECT_LT(latched, 0.002) << "the robot moved after the restart although the e-stop was engaged";
  safety->drain();
  EXPECT_NE(safety->output().find("E-STOP latched before this start"), std::string::npos)
      << safety->output();

  // 4. reset: still nothing moves
  r = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "reset");
  ASSERT_TRUE(r.ok()) << r.output;
  ASSERT_TRUE(op.probe.wait_health(
      "adapter", [](const msg::Health& x) { return test::counter_or(x, "estop_latched") == 0; },
      milliseconds(10000)));
  const double after_reset = op.swing(2000);
  EXPECT_LT(after_reset, 0.002) << "the robot moved after a reset, before an enable";
  EXPECT_NE(read_file(dir + "/" + ns + "adapter.estop.yaml").find("latched: false"),
            std::string::npos);

  // 5. enable: it follows again
  r = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "enable");
  ASSERT_TRUE(r.ok()) << r.output;
  EXPECT_TRUE(op.follows()) << "the robot did not follow after reset + enable";
}

}  // namespace
}  // namespace mimic
