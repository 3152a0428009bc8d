// The safety filter killed mid-run: retargeted motion (JointTarget from this test, the real
// retargeter's topic) -> safety_filter -> robot_adapter (kinematic NAO), all real processes. After
// SIGKILL of the safety filter the adapter holds the robot still and reports on mimic/health that
// it lost its command source.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>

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

TEST(PipelineTest, KillingTheSafetyFilterMidRunMakesTheAdapterHoldAndReportIt) {
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  auto profile = *robot_model::RobotProfile::load_by_id("nao_v5");
  auto targets =
      probe.participant->writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
  auto states = probe.participant->reader<msg::JointState>(
      "robot/joint_state",
      dds::Qos{"probe", dds::Qos::Reliability::best_effort, dds::Qos::Durability::volatile_, 1024});
  test::Process adapter(
      args(ROBOT_ADAPTER_EXE, "adapter", {"--set", "backend=kinematic", "--set", "robot=nao_v5"}));
  test::Process safety(args(SAFETY_FILTER_EXE, "safety", {"--set", "robot=nao_v5"}));
  ASSERT_TRUE(probe.wait_active("safety", milliseconds(20000)));
  ASSERT_TRUE(probe.wait_active("adapter", milliseconds(20000)));
  const auto enabled = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "enable");
  ASSERT_TRUE(enabled.ok()) << enabled.output;
  // a slow shoulder swing, as the retargeter would send it, at 60 Hz
  msg::JointTarget t;
  t.robot("nao_v5");
  t.names({"LShoulderPitch", "RShoulderPitch"});
  t.tracking_confidence(1.0f);
  t.persons_in_view(1);
  auto latest_q = [&](double& q) {
    bool got = false;
    for (auto& s : states->take_all()) {
      for (size_t k = 0; k < s.names().size(); ++k)
        if (s.names()[k] == "LShoulderPitch") q = s.positions()[k], got = true;
    }
    return got;
  };
  // the swing goes on until the robot has followed it (on a loaded machine the chain can take
  // seconds to connect): the range counts from the first state near the target (the ramp from
  // the start posture is not following)
  double q = NAN, q_min = 10, q_max = -10;
  bool following = false;
  const int64_t start = mono_now_ns();
  while (mono_now_ns() - start < 4'000'000'000LL ||
         (q_max - q_min <= 0.2 && mono_now_ns() - start < 30'000'000'000LL)) {
    const double s = static_cast<double>(mono_now_ns() - start) * 1e-9;
    const double v = 1.0 + 0.5 * std::sin(2 * M_PI * 0.5 * s);
    t.positions({v, v});
    t.header().source_stamp_ns(wall_now_ns());
    targets->write(t);
    if (latest_q(q)) {
      following = following || std::abs(q - v) < 0.1;
      if (following) q_min = std::min(q_min, q), q_max = std::max(q_max, q);
    }
    std::this_thread::sleep_for(milliseconds(16));  // the retargeter's pace
  }
  ASSERT_GT(q_max - q_min, 0.2) << "the robot did not follow the targets before the kill";
  // kill the safety filter while targets keep coming (the operator side does not know)
  safety.signal(SIGKILL);
  const int64_t killed = mono_now_ns();
  auto stale = probe.wait_health(
      "adapter",
      [](const msg::Health& h) {
        return h.status() == msg::STATUS_STALE &&
               h.last_error().find("command source lost") != std::string::npos;
      },
      milliseconds(3000));
  ASSERT_TRUE(stale) << adapter.output();
  const double after_ms = static_cast<double>(mono_now_ns() - killed) * 1e-6;
  RecordProperty("stale_after_kill_ms", std::to_string(after_ms));
  std::printf("adapter reported 'command source lost' %.0f ms after the safety filter was killed\n",
              after_ms);
  // the robot holds: over the next second LShoulderPitch moves less than 2 mrad, although this
  // test still sends swinging targets (they have no path to the robot any more)
  states->take_all();
  std::this_thread::sleep_for(milliseconds(100));
  double first = NAN, lo = 10, hi = -10;
  const int64_t hold_start = mono_now_ns();
  while (mono_now_ns() - hold_start < 1'000'000'000LL) {
    const double s = static_cast<double>(mono_now_ns() - start) * 1e-9;
    const double v = 1.0 + 0.5 * std::sin(2 * M_PI * 0.5 * s);
    t.positions({v, v});
    targets->write(t);
    if (latest_q(q)) {
      if (std::isnan(first)) first = q;
      lo = std::min(lo, q), hi = std::max(hi, q);
    }
    std::this_thread::sleep_for(milliseconds(16));
  }
  ASSERT_FALSE(std::isnan(first)) << "the adapter stopped publishing joint_state";
  EXPECT_LT(hi - lo, 0.002);
}

}  // namespace
}  // namespace mimic
