// The gamepad's e-stop button through DDS (docs/safety.md, "E-stop"): real processes on one domain,
// gamepad_gateway with its device simulator (an SDL virtual Pro controller read through the same
// path as hardware) pressing Home (`guide`, the shipped estop_button) every 3 s, safety_filter
// and robot_adapter (kinematic NAO). A press engages both, once per press; the operator's reset
// (the shipped tool) clears both latches; the next press engages again.
#include <gtest/gtest.h>

#include <string>

#include "domain.hpp"
#include "health_probe.hpp"
#include "operator.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

TEST(GamepadEStop, AHomePressOnThePadLatchesTheFilterAndTheAdapterOncePerPressUntilReset) {
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  auto status =
      probe.participant->reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
  test::Process adapter(
      test::named_node_args(ROBOT_ADAPTER_EXE, "adapter", test::domain_for(),
                            {"--set", "backend=kinematic", "--set", "speech.output=off"}),
      {}, true);
  test::Process safety(test::named_node_args(SAFETY_FILTER_EXE, "safety", test::domain_for(), {}),
                       {}, true);
  for (const char* who : {"safety", "adapter"}) {
    ASSERT_TRUE(probe.wait_active(who, milliseconds(30000))) << who << "\n"
                                                             << safety.output() << adapter.output();
  }
  auto latched = [&](const char* who, uint64_t engages_at_least) {
    const char* engages = std::string(who) == "safety" ? "estop_engages" : "estops";
    return probe.wait_health(
        who,
        [&](const msg::Health& h) {
          return test::counter_or(h, "estop_latched", 0) == 1 &&
                 test::counter_or(h, engages, 0) >= engages_at_least;
        },
        milliseconds(20000));
  };
  // nothing engaged before the pad exists
  auto h = probe.wait_health(
      "safety", [](const msg::Health&) { return true; }, milliseconds(5000));
  ASSERT_TRUE(h);
  EXPECT_EQ(test::counter_or(*h, "estop_latched"), 0u);

  test::Process pad(test::named_node_args(
                        GAMEPAD_GATEWAY_EXE, "pad", test::domain_for(),
                        {"--set", "virtual_test_device=pro", "--set", "virtual_test_press=guide",
                         "--set", "virtual_test_press_period_s=3", "--set", "health_period_s=0.1"}),
                    {}, true);
  // 1. the first press latches both
  ASSERT_TRUE(latched("safety", 1)) << safety.output() << pad.output();
  ASSERT_TRUE(latched("adapter", 1)) << adapter.output();
  std::optional<msg::SafetyStatus> st;
  for (int64_t until = mono_now_ns() + 10'000'000'000LL;
       mono_now_ns() < until && !(st && st->estop_latched());) {
    if (status->wait(milliseconds(100))) st = status->take_latest();
  }
  ASSERT_TRUE(st && st->estop_latched());
  EXPECT_NE(st->reason().find("gamepad_gateway"), std::string::npos) << st->reason();
  // 2. once per press: after one more press the gateway counted 2 and the filter 2 engages
  auto presses = [&](uint64_t at_least) {
    return probe.wait_health(
        "pad",
        [&](const msg::Health& x) { return test::counter_or(x, "estop_presses", 0) >= at_least; },
        milliseconds(20000));
  };
  ASSERT_TRUE(presses(2)) << pad.output();
  const auto f = latched("safety", 2);
  ASSERT_TRUE(f);
  const auto g = presses(0);
  EXPECT_LE(test::counter_or(*f, "estop_engages"), test::counter_or(*g, "estop_presses"))
      << "never more engages than presses (a held button is one press)";
  // 3. the operator's reset, right after a press (the next one is 3 s away), clears both latches
  ASSERT_TRUE(presses(test::counter_or(*g, "estop_presses") + 1));
  const auto r = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "reset");
  ASSERT_TRUE(r.ok()) << r.output;
  const auto cleared = probe.wait_health(
      "safety", [](const msg::Health& x) { return test::counter_or(x, "estop_latched", 1) == 0; },
      milliseconds(10000));
  ASSERT_TRUE(cleared);
  // 4. and the next press engages again
  ASSERT_TRUE(latched("safety", test::counter_or(*cleared, "estop_engages") + 1))
      << safety.output();
  ASSERT_TRUE(latched("adapter", 1));
}

}  // namespace
}  // namespace mimic
