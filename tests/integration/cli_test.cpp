// The `mimic` CLI against real processes: introspection and Fast DDS discovery-server deployments.
#include <gtest/gtest.h>
#include <unistd.h>

#include "domain.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;

std::vector<std::string> cli(std::vector<std::string> args, int domain, const char* vendor) {
  std::vector<std::string> argv{MIMIC_CLI_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const std::string& s : {"dds.vendor=" + std::string(vendor),
                               "dds.domain_id=" + std::to_string(domain), test::namespace_arg()}) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return argv;
}

class CliVendorTest : public testing::TestWithParam<const char*> {};

TEST_P(CliVendorTest, TopicsListsARunningPongAndItsTopics) {
  const int domain = test::domain_for(GetParam()[0] == 'f' ? 0 : 1);
  test::Process pong(cli({"pong", "--set", "name=pong_for_topics"}, domain, GetParam()));
  test::Process sut(cli({"topics", "--set", "wait_s=2"}, domain, GetParam()));
  ASSERT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(0));
  const std::string& out = sut.output();
  EXPECT_NE(out.find("pong_for_topics"), std::string::npos) << out;
  EXPECT_NE(out.find("mimic/probe/ping"), std::string::npos) << out;
  EXPECT_NE(out.find("mimic::msg::Probe"), std::string::npos) << out;
  EXPECT_NE(out.find("mimic/health"), std::string::npos) << out;
}

TEST_P(CliVendorTest, EchoFindsTheTypeByDiscoveryAndPrintsFields) {
  const int domain = test::domain_for(GetParam()[0] == 'f' ? 0 : 1);
  test::Process pong(cli({"pong", "--set", "name=pong_for_echo", "--set", "health_period_s=0.2"},
                         domain, GetParam()));
  test::Process sut(cli({"echo", "mimic/health", "--set", "count=2", "--set", "qos=state_latched"},
                        domain, GetParam()));
  ASSERT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(0));
  const std::string& out = sut.output();
  EXPECT_NE(out.find("instance: \"pong_for_echo\""), std::string::npos) << out;
  EXPECT_NE(out.find("header.seq: "), std::string::npos) << out;
}

TEST_P(CliVendorTest, EchoOfAnUnknownTopicIsAStartFailure) {
  test::Process sut(cli({"echo", "no/such/topic", "--set", "discovery_timeout_s=0.5"},
                        test::domain_for(GetParam()[0] == 'f' ? 0 : 1), GetParam()),
                    {}, true);
  EXPECT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(3));
  EXPECT_NE(sut.output().find("no/such/topic"), std::string::npos) << sut.output();
}

INSTANTIATE_TEST_SUITE_P(Vendors, CliVendorTest, testing::Values("fast", "cyclone"));

TEST(DiscoveryServerTest, FastParticipantsFindEachOtherOnlyThroughTheServer) {
  const int domain = test::domain_for();
  const std::string port = std::to_string(21000 + getpid() % 5000);
  const std::vector<std::string> via_server{"--set", "dds.peers=[]",
                                            "--set", "dds.shared_memory=false",
                                            "--set", "dds.discovery_server=127.0.0.1:" + port};
  auto with = [&](std::vector<std::string> a) {
    auto v = cli(std::move(a), domain, "fast");
    v.insert(v.end(), via_server.begin(), via_server.end());
    return v;
  };
  {  // no server: nobody is found
    test::Process pong(with({"pong"}));
    test::Process sut(with({"ping", "--set", "count=5", "--set", "discovery_timeout_s=2"}), {},
                      true);
    EXPECT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(3)) << sut.output();
  }
  test::Process server({FAST_DISCOVERY_SERVER_EXE, "-i", "0", "-l", "127.0.0.1", "-p", port});
  ASSERT_TRUE(server.wait_for_line("Server is running", milliseconds(10000))) << server.output();
  test::Process pong(with({"pong"}));
  test::Process sut(with({"ping", "--set", "count=20", "--set", "discovery_timeout_s=10"}));
  ASSERT_EQ(sut.wait(milliseconds(30000)), std::optional<int>(0)) << sut.output();
  EXPECT_NE(sut.output().find("received 20 lost 0"), std::string::npos) << sut.output();
  server.signal(SIGINT);
  server.wait(milliseconds(5000));
}

TEST(DiscoveryServerTest, AServerOffLoopbackThroughLoopbackOnlyInterfacesIsABadConfigNotAnAbort) {
  // Fast DDS 2.9 itself would abort on this combination; the facade refuses it with the keys named
  auto args = cli({"pong", "--set", "count=1"}, test::domain_for(), "fast");
  for (const char* a : {"--set", "dds.interfaces=[lo]", "--set", "dds.peers=[]", "--set",
                        "dds.discovery_server=10.255.0.1:11811"})
    args.emplace_back(a);
  test::Process sut(args, {}, true);
  EXPECT_EQ(sut.wait(milliseconds(20000)), std::optional<int>(3)) << sut.output();
  EXPECT_NE(sut.output().find("dds.interfaces only allow loopback"), std::string::npos)
      << sut.output();
}

}  // namespace
}  // namespace mimic
