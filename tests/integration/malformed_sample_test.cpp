// Undecodable samples on the wire: a Cyclone C writer (mimic_c_bad_writer) publishes a one-byte
// type named mimic::msg::Probe on `mimic pong`'s ping topic. On either backend the node drops them,
// counts them in its health (dds_malformed), keeps answering real probes, and mimic_record's topic
// stats count them per topic (malformed).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

std::vector<std::string> with_dds(std::vector<std::string> argv, const std::string& vendor,
                                  int domain) {
  for (const std::string& s :
       {"dds.vendor=" + vendor, "dds.domain_id=" + std::to_string(domain), test::namespace_arg()}) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return argv;
}

// "malformed" of `topic` in mimic_record's summary_json; -1 when absent
long long recorded_malformed(const std::string& json, const std::string& topic) {
  const auto at = json.find("\"topic\": \"" + topic + "\"");
  if (at == std::string::npos) return -1;
  const auto m = json.find("\"malformed\": ", at);
  if (m == std::string::npos || m > json.find('}', at)) return -1;
  return std::stoll(json.substr(m + 13));
}

class MalformedSampleTest : public testing::TestWithParam<std::string> {};

TEST_P(MalformedSampleTest, IsCountedInHealthAndTopicStatsAndTheNodeKeepsRunning) {
  const std::string vendor = GetParam();
  const int domain = test::domain_for(vendor == "fast" ? 0 : 1);
  test::HealthProbe probe(domain, test::topic_namespace(), vendor);
  ASSERT_TRUE(probe.ok());
  test::Process pong(with_dds(
      {MIMIC_CLI_EXE, "pong", "--set", "name=malformed_pong", "--set", "health_period_s=0.1"},
      vendor, domain));
  const auto zero = probe.wait_health(
      "malformed_pong",
      [](const msg::Health& h) { return test::counter(h, "dds_malformed") == 0u; },
      milliseconds(20000));
  ASSERT_TRUE(zero) << "no health with dds_malformed = 0\n" << pong.output();

  const std::string summary = testing::TempDir() + "malformed_record_" + vendor + ".json";
  std::remove(summary.c_str());
  test::Process rec(with_dds(
      {MIMIC_RECORD_EXE, "--set", "output=", "--set", "topics=[mimic/probe/ping]", "--set",
       "discovery_s=0", "--set", "progress_period_s=0", "--set", "summary_json=" + summary},
      vendor, domain));
  ASSERT_TRUE(rec.wait_for_line("mimic_record: subscribed", milliseconds(20000))) << rec.output();

  // pong's and the recorder's readers
  test::Process bad({MIMIC_C_BAD_WRITER_EXE, "--domain", std::to_string(domain), "--topic",
                     test::topic_namespace() + "/mimic/probe/ping", "--readers", "2", "--count",
                     "5", "--period-ms", "200"});
  ASSERT_EQ(bad.wait(milliseconds(30000)), std::optional<int>(0)) << bad.output();
  ASSERT_NE(bad.output().find("wrote 5"), std::string::npos) << bad.output();

  // reliable and acknowledged by pong's reader: all 5 are taken and dropped
  const auto counted = probe.wait_health(
      "malformed_pong",
      [](const msg::Health& h) { return test::counter_or(h, "dds_malformed", 0) >= 5; },
      milliseconds(20000));
  ASSERT_TRUE(counted) << pong.output();
  EXPECT_EQ(test::counter_or(*counted, "dds_malformed"), 5u);

  // still answering real probes, and still alive
  test::Process ping(
      with_dds({MIMIC_CLI_EXE, "ping", "--set", "count=5", "--set", "discovery_timeout_s=10"},
               vendor, domain));
  ASSERT_EQ(ping.wait(milliseconds(30000)), std::optional<int>(0)) << ping.output();
  EXPECT_NE(ping.output().find("received 5 lost 0"), std::string::npos) << ping.output();
  const auto later = probe.wait_health(
      "malformed_pong", [&](const msg::Health& h) { return h.uptime_ns() > counted->uptime_ns(); },
      milliseconds(10000));
  ASSERT_TRUE(later) << pong.output();
  EXPECT_EQ(test::counter_or(*later, "dds_malformed"), 5u) << "real probes are not malformed";

  pong.signal(SIGINT);
  EXPECT_EQ(pong.wait(milliseconds(10000)), std::optional<int>(0)) << pong.output();
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(milliseconds(10000)), std::optional<int>(0)) << rec.output();
  std::ifstream f(summary);
  ASSERT_TRUE(f) << rec.output();
  std::stringstream json;
  json << f.rdbuf();
  // best-effort recorder reader: what is written before it has matched the writer back is lost
  // (under ASan all 5 once, written at once); 200 ms apart, the later ones arrive
  const long long malformed = recorded_malformed(json.str(), "mimic/probe/ping");
  EXPECT_GE(malformed, 1) << json.str();
  EXPECT_LE(malformed, 5) << json.str();
}

INSTANTIATE_TEST_SUITE_P(Vendors, MalformedSampleTest, testing::Values("fast", "cyclone"),
                         [](const testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace mimic
