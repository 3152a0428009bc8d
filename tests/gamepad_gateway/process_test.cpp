// gamepad_gateway as a real process, observed through a probe participant (operator/gamepad,
// mimic/health) and exit codes. Inside the process, `virtual_test_device` attaches SDL's virtual
// pad (a device simulator) that is read through the same path as real hardware.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

std::string unique_namespace() {
  static int n = 0;
  return "gpp" + std::to_string(getpid()) + "_" + std::to_string(++n);
}

struct Probe : test::HealthProbe {
  Probe() : HealthProbe(test::domain_for(), unique_namespace(), "fast", "probe") {
    if (!ok()) throw std::runtime_error("probe participant");
    pads = participant->reader<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
  }
  std::vector<std::string> args(const std::string& vendor, std::vector<std::string> extra) const {
    return HealthProbe::args(GAMEPAD_GATEWAY_EXE, vendor, std::move(extra));
  }
  std::unique_ptr<dds::Reader<msg::GamepadState>> pads;
};

uint64_t counter(const msg::Health& h, const std::string& name) {
  return test::counter_or(h, name, 0);
}

class GamepadProcessTest : public testing::TestWithParam<const char*> {};

TEST_P(GamepadProcessTest, SimulatedJoyConIsPublishedAndReleasedOnSigterm) {
  Probe probe;
  test::Process sut(
      probe.args(GetParam(), {"--set", "virtual_test_device=joycon_right", "--set", "rate_hz=50"}),
      {}, true);
  const std::string name = "mimic virtual joycon_right";
  int seen = 0;
  std::optional<msg::GamepadState> last;
  test::HealthProbe::wait_sample<msg::GamepadState>(
      *probe.pads,
      [&](const msg::GamepadState& m) {
        if (m.name() != name) return false;
        last = m;
        return ++seen >= 5;  // periodic messages keep coming
      },
      milliseconds(20000));
  ASSERT_GE(seen, 5) << sut.output();
  EXPECT_EQ(last->kind(), "joycon_right");
  EXPECT_TRUE(last->connected());
  EXPECT_EQ(last->buttons(), 0u);
  EXPECT_FLOAT_EQ(last->left_x(), 0);
  EXPECT_FALSE(last->has_imu());
  const uint32_t pad_id = last->pad_id();

  const auto h = test::HealthProbe::wait_sample<msg::Health>(
      *probe.health,
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && counter(x, "pads_connected") >= 1;
      },
      milliseconds(5000));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->node_name(), "gamepad_gateway");
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  EXPECT_GE(counter(*h, "connects"), 1u);
  EXPECT_GE(counter(*h, "published"), 1u);

  sut.signal(SIGTERM);
  const auto code = sut.wait(milliseconds(1000));
  ASSERT_TRUE(code.has_value()) << "no exit within 1 s of SIGTERM";
  EXPECT_EQ(*code, 0) << sut.output();
  // Its last word for the pad: connected = false, nothing held.
  const auto released = test::HealthProbe::wait_sample<msg::GamepadState>(
      *probe.pads,
      [&](const msg::GamepadState& m) { return m.pad_id() == pad_id && !m.connected(); },
      milliseconds(3000));
  ASSERT_TRUE(released.has_value());
  EXPECT_EQ(released->buttons(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Vendors, GamepadProcessTest, testing::Values("fast", "cyclone"));

TEST(GamepadProcessHealthTest, FewerPadsThanExpectedIsDegraded) {
  Probe probe;
  test::Process sut(probe.args("fast", {"--set", "expected_pads=16"}), {}, true);
  const auto h = test::HealthProbe::wait_sample<msg::Health>(
      *probe.health,
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && x.status() == msg::STATUS_DEGRADED;
      },
      milliseconds(15000));
  ASSERT_TRUE(h.has_value()) << sut.output();
  EXPECT_NE(h->last_error().find("of 16 expected gamepads"), std::string::npos) << h->last_error();
  sut.signal(SIGTERM);
  EXPECT_EQ(sut.wait(milliseconds(1000)), std::optional<int>(0));
}

TEST(GamepadConfigTest, BadConfigurationExitsWithCode2NamingTheKey) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--set", "rate_hz=500"}, "rate_hz"},  // above poll_hz
      {{"--set", "poll_hz=5"}, "poll_hz"},
      {{"--set", "virtual_test_device=xbox"}, "virtual_test_device"},
      {{"--set", "joycon_pair_imu=both"}, "joycon_pair_imu"},
      {{"--set", "stick_deadzone=1.5"}, "stick_deadzone"},
      {{"--set", "mappings_file=/nonexistent/db.txt"}, "mappings_file"},
      {{"--set", "joycons_combined=maybe"}, "joycons_combined"},
      {{"--set", "virtual_test_press=guide"},
       "virtual_test_press"},                   // without a virtual_test_device
      {{"--set", "deadzone=0.1"}, "deadzone"},  // unknown key
  };
  Probe probe;
  for (const auto& [args, key] : cases) {
    SCOPED_TRACE(key);
    test::Process sut(probe.args("fast", args), {}, true);
    EXPECT_EQ(sut.wait(milliseconds(15000)), std::optional<int>(2)) << sut.output();
    EXPECT_NE(sut.output().find(key), std::string::npos) << sut.output();
  }
}

// The shipped config file is checked against --print-config by
// tests/integration/shipped_config_test.

}  // namespace
}  // namespace mimic
