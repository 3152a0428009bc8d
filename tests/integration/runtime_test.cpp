// The component runtime, observed through a real process (`mimic pong`) and a probe participant.
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <thread>

#include <yaml-cpp/yaml.h>
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"

#include "domain.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

std::vector<std::string> pong(int domain, const char* vendor, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{MIMIC_CLI_EXE, "pong",
                                "--set",       "dds.vendor=" + std::string(vendor),
                                "--set",       "dds.domain_id=" + std::to_string(domain),
                                "--set",       "health_period_s=0.1",
                                "--set",       test::namespace_arg()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

TEST(RuntimeTest, UnknownKeyExitsWithBadConfigCodeAndNamesTheKey) {
  test::Process sut({MIMIC_CLI_EXE, "pong", "--set", "dds.domian_id=3"}, {}, true);
  EXPECT_EQ(sut.wait(milliseconds(10000)), std::optional<int>(2));
  EXPECT_NE(sut.output().find("dds.domian_id"), std::string::npos) << sut.output();
}

TEST(RuntimeTest, OutOfRangeValueInConfigFileExitsWithBadConfigCode) {
  const std::string path = testing::TempDir() + "/bad_range.yaml";
  std::ofstream(path) << "dds:\n  domain_id: 999\n";
  test::Process sut({MIMIC_CLI_EXE, "pong", "--config", path}, {}, true);
  EXPECT_EQ(sut.wait(milliseconds(10000)), std::optional<int>(2));
  EXPECT_NE(sut.output().find("dds.domain_id: 999 is outside 0..232"), std::string::npos)
      << sut.output();
}

TEST(RuntimeTest, BadVendorIsAStartFailure) {
  test::Process sut({MIMIC_CLI_EXE, "pong"}, {"MIMIC_DDS=opendds"}, true);
  EXPECT_EQ(sut.wait(milliseconds(10000)), std::optional<int>(3));
  EXPECT_NE(sut.output().find("opendds"), std::string::npos) << sut.output();
}

TEST(RuntimeTest, PrintConfigShowsTheEffectiveLayeredConfig) {
  const std::string path = testing::TempDir() + "/layer.yaml";
  std::ofstream(path) << "count: 5\ndds:\n  domain_id: 9\n";
  test::Process sut(
      {MIMIC_CLI_EXE, "pong", "--config", path, "--set", "dds.domain_id=10", "--print-config"});
  EXPECT_EQ(sut.wait(milliseconds(10000)), std::optional<int>(0));
  const auto cfg = YAML::Load(sut.output());
  EXPECT_EQ(cfg["count"].as<int>(), 5);
  EXPECT_EQ(cfg["dds"]["domain_id"].as<int>(), 10) << "--set wins over files";
}

class RuntimeVendorTest : public testing::TestWithParam<const char*> {};

TEST_P(RuntimeVendorTest, PublishesHealthAndExitsCleanlyWithinOneSecondOfSigterm) {
  const int domain = test::domain_for(GetParam()[0] == 'f' ? 0 : 1);
  dds::DdsConfig cfg;
  cfg.vendor = GetParam();
  cfg.domain_id = domain;
  cfg.topic_namespace = test::topic_namespace();
  auto probe = dds::Participant::create(cfg, "probe");
  ASSERT_TRUE(probe) << probe.error().message;
  auto health = (*probe)->reader<msg::Health>("mimic/health", dds::Qos::state_latched());
  test::Process sut(pong(domain, GetParam(), {"--set", "name=pong_under_test"}));
  std::optional<msg::Health> h;
  const int64_t deadline = mono_now_ns() + 15'000'000'000LL;
  while (!(h && h->state() == msg::LIFECYCLE_ACTIVE) && mono_now_ns() < deadline) {
    if (health->wait(milliseconds(100))) h = health->take_latest();
  }
  ASSERT_TRUE(h.has_value()) << "no health message";
  EXPECT_EQ(h->node_name(), "pong");
  EXPECT_EQ(h->instance(), "pong_under_test");
  EXPECT_EQ(h->pid(), static_cast<uint32_t>(sut.pid()));
  EXPECT_EQ(h->state(), msg::LIFECYCLE_ACTIVE);

  const int64_t t0 = mono_now_ns();
  sut.signal(SIGTERM);
  const auto code = sut.wait(milliseconds(1000));
  ASSERT_TRUE(code.has_value()) << "no exit within 1 s of SIGTERM";
  EXPECT_EQ(*code, 0);
  RecordProperty("sigterm_exit_ms", std::to_string((mono_now_ns() - t0) / 1'000'000));
  // the last health says it finished
  bool finalized = false;
  while (health->wait(milliseconds(500))) {
    for (auto& m : health->take_all()) finalized |= m.state() == msg::LIFECYCLE_FINALIZED;
    if (finalized) break;
  }
  EXPECT_TRUE(finalized);
  // a peer that left cleanly is unmatched at once, so readers can tell their source is gone
  const int64_t gone_deadline = mono_now_ns() + 5'000'000'000LL;
  while (health->matched_writers() > 0 && mono_now_ns() < gone_deadline)
    std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(health->matched_writers(), 0u);
}

TEST_P(RuntimeVendorTest, AKilledPeerIsUnmatchedAfterTheLeaseDuration) {
  const int domain = test::domain_for(GetParam()[0] == 'f' ? 0 : 1);
  dds::DdsConfig cfg;
  cfg.vendor = GetParam();
  cfg.domain_id = domain;
  cfg.topic_namespace = test::topic_namespace();
  cfg.lease_duration_s = 1.0;
  auto probe = dds::Participant::create(cfg, "probe");
  ASSERT_TRUE(probe) << probe.error().message;
  auto health = (*probe)->reader<msg::Health>("mimic/health", dds::Qos::state_latched());
  // no shared memory: a SIGKILLed process cannot remove its /dev/shm segments
  test::Process sut(
      pong(domain, GetParam(),
           {"--set", "dds.lease_duration_s=1.0", "--set", "dds.shared_memory=false"}));
  const int64_t match_deadline = mono_now_ns() + 15'000'000'000LL;
  while (health->matched_writers() == 0 && mono_now_ns() < match_deadline)
    std::this_thread::sleep_for(milliseconds(10));
  ASSERT_EQ(health->matched_writers(), 1u);
  sut.signal(SIGKILL);  // no goodbye: only the lease can tell
  ASSERT_TRUE(sut.wait(milliseconds(5000)).has_value());
  const int64_t t0 = mono_now_ns();
  while (health->matched_writers() > 0 && mono_now_ns() < t0 + 10'000'000'000LL)
    std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(health->matched_writers(), 0u) << "a vanished peer must be unmatched";
  RecordProperty("unmatched_after_ms", std::to_string((mono_now_ns() - t0) / 1'000'000));
}

INSTANTIATE_TEST_SUITE_P(Vendors, RuntimeVendorTest, testing::Values("fast", "cyclone"));

}  // namespace
}  // namespace mimic
