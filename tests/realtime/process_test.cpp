// The realtime section of every process (docs/latency.md, "Real-time settings"), observed where the
// operating system shows it: /proc/<pid>/task/<tid>/{stat,status} of a running safety_filter. Every
// thread (the node's, the DDS vendors' receive and delivery threads) runs SCHED_FIFO at the
// configured priority on the configured CPUs, and the memory is locked; a process that may not do
// so stops at start-up with the key and the missing capability named (exit 3), never silently.
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <optional>
#include <sstream>

#include "domain.hpp"
#include "health_probe.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::test {
namespace {

// AddressSanitizer's mlockall interceptor does nothing (the process and this test are built alike):
// under ASan the memory-locking checks cannot observe a lock and are left out.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kMlockObservable = false;
#else
constexpr bool kMlockObservable = true;
#endif

using namespace std::chrono_literals;

std::vector<std::string> tasks(pid_t pid) {
  std::vector<std::string> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] != '.') out.push_back(dir + "/" + e->d_name);
    }
    closedir(d);
  }
  return out;
}

// Fields 40 (rt_priority) and 41 (policy) of a task's stat (after the parenthesised name).
std::pair<int, int> priority_and_policy(const std::string& task) {
  std::ifstream f(task + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return {-1, -1};
  std::istringstream rest(s.substr(close + 2));
  std::vector<std::string> fields;
  std::string x;
  while (rest >> x) fields.push_back(x);
  // rest starts at field 3 (state)
  if (fields.size() < 39) return {-1, -1};
  return {std::stoi(fields[40 - 3]), std::stoi(fields[41 - 3])};
}

std::string status_value(const std::string& path, const std::string& key) {
  std::ifstream f(path + "/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      auto v = line.substr(key.size() + 1);
      v.erase(0, v.find_first_not_of(" \t"));
      return v;
    }
  }
  return "";
}

class RealtimeProcessTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RealtimeProcessTest, EveryThreadRunsSchedFifoOnTheConfiguredCpuWithLockedMemory) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root (CAP_SYS_NICE, CAP_IPC_LOCK)";
  HealthProbe probe(domain_for(0), topic_namespace(), GetParam());
  ASSERT_TRUE(probe.ok());
  Process p(probe.args(SAFETY_FILTER_EXE, GetParam(),
                       {"--set", "realtime.priority=10", "--set", "realtime.cpus=[0]", "--set",
                        "realtime.lock_memory=true"}),
            {}, true);
  ASSERT_TRUE(probe.wait_active("safety_filter", 30s)) << p.output();
  const auto h = probe.latest("safety_filter");
  ASSERT_TRUE(h);
  EXPECT_EQ(counter_or(*h, "realtime_priority"), 10u);
  const auto ts = tasks(p.pid());
  ASSERT_GE(ts.size(), 3u) << "the node thread, the signal watcher and the DDS threads";
  for (const auto& t : ts) {
    const auto [prio, policy] = priority_and_policy(t);
    const std::string name = status_value(t, "Name");
    EXPECT_EQ(policy, SCHED_FIFO) << t << " (" << name << ")";
    EXPECT_EQ(prio, 10) << t << " (" << name << ")";
    EXPECT_EQ(status_value(t, "Cpus_allowed_list"), "0") << t << " (" << name << ")";
  }
  const std::string locked = status_value("/proc/" + std::to_string(p.pid()), "VmLck");
  EXPECT_NE(locked, "");
  if (kMlockObservable) {
    EXPECT_NE(locked, "0 kB") << "mlockall locked nothing";
  }
}

// A safety_filter started with `set` after prlimit sets `limit` to 0 and setpriv drops `cap` from
// root's capabilities: its exit code and output.
std::pair<std::optional<int>, std::string> start_without(const std::string& vendor,
                                                         const std::string& limit,
                                                         const std::string& cap,
                                                         const std::string& set) {
  std::vector<std::string> argv{"/usr/bin/prlimit", "--" + limit + "=0:0",    "--",
                                "/usr/bin/setpriv", "--bounding-set=-" + cap, "--inh-caps=-" + cap};
  const auto node =
      node_args(SAFETY_FILTER_EXE, vendor, domain_for(0), topic_namespace(), {"--set", set});
  argv.insert(argv.end(), node.begin(), node.end());
  Process p(argv, {}, true);
  const auto code = p.wait(30s);
  return {code, p.output()};
}

TEST_P(RealtimeProcessTest, WithoutThePrivilegeTheProcessStopsAtStartUpNamingTheKey) {
  if (geteuid() != 0) GTEST_SKIP() << "drops root's capabilities with setpriv";
  const auto [code, out] = start_without(GetParam(), "rtprio", "sys_nice", "realtime.priority=10");
  ASSERT_TRUE(code) << out;
  EXPECT_EQ(*code, 3) << out;
  EXPECT_NE(out.find("realtime.priority 10: SCHED_FIFO not allowed"), std::string::npos) << out;
  EXPECT_NE(out.find("CAP_SYS_NICE"), std::string::npos) << out;
  if (!kMlockObservable) return;

  const auto [code2, out2] =
      start_without(GetParam(), "memlock", "ipc_lock", "realtime.lock_memory=true");
  ASSERT_TRUE(code2) << out2;
  EXPECT_EQ(*code2, 3) << out2;
  EXPECT_NE(out2.find("realtime.lock_memory: mlockall"), std::string::npos) << out2;
}

TEST(RealtimeConfigTest, OutOfRangeSettingsAreConfigurationErrors) {
  for (const std::string set :
       {"realtime.priority=99", "realtime.priority=-1", "realtime.cpus=[-1]", "realtime.cpu=[0]"}) {
    Process p({SAFETY_FILTER_EXE, "--print-config", "--set", set}, {}, true);
    const auto code = p.wait(30s);
    ASSERT_TRUE(code) << set;
    EXPECT_EQ(*code, 2) << set << ": " << p.output();
    EXPECT_NE(p.output().find("realtime."), std::string::npos) << p.output();
  }
  // a CPU this machine does not have: a start-up error naming the key
  Process p(node_args(SAFETY_FILTER_EXE, "auto", domain_for(0), topic_namespace(),
                      {"--set", "realtime.cpus=[1023]"}),
            {}, true);
  const auto code = p.wait(30s);
  ASSERT_TRUE(code) << p.output();
  EXPECT_EQ(*code, 3) << p.output();
  EXPECT_NE(p.output().find("realtime.cpus [1023]: sched_setaffinity"), std::string::npos)
      << p.output();
}

INSTANTIATE_TEST_SUITE_P(Vendors, RealtimeProcessTest, ::testing::Values("fast", "cyclone"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace mimic::test
