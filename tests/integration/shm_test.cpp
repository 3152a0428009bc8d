// Fast DDS shared memory leaves no /dev/shm segments behind after a clean exit.
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <set>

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
                                "--set",       test::namespace_arg()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

std::set<std::string> shm_entries() {
  std::set<std::string> out;
  if (DIR* d = opendir("/dev/shm")) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.find("fastrtps") != std::string::npos ||
          n.find("fast_datasharing") != std::string::npos)
        out.insert(n);
    }
    closedir(d);
  }
  return out;
}

// Runs alone (RUN_SERIAL): /dev/shm is shared by every process on the host.
TEST(SharedMemoryTest, NoShmLeftoversAfterACleanExit) {
  const auto before = shm_entries();
  const int domain = test::domain_for();
  {
    test::Process pong_proc(pong(domain, "fast", {"--set", "dds.shared_memory=true"}));
    test::Process ping({MIMIC_CLI_EXE, "ping", "--set", "dds.vendor=fast", "--set",
                        "dds.domain_id=" + std::to_string(domain), "--set", "count=20", "--set",
                        "rate_hz=0", "--set", test::namespace_arg()});
    ASSERT_EQ(ping.wait(milliseconds(20000)), std::optional<int>(0)) << ping.output();
    EXPECT_NE(ping.output().find("received 20 lost 0"), std::string::npos) << ping.output();
    // while running, Fast DDS has its segments in /dev/shm
    const auto during = shm_entries();
    EXPECT_GT(during.size(), before.size()) << "shared memory transport was not in use";
    pong_proc.signal(SIGTERM);
    ASSERT_EQ(pong_proc.wait(milliseconds(5000)), std::optional<int>(0));
  }
  std::set<std::string> leftovers;
  for (const auto& n : shm_entries()) {
    if (before.count(n) == 0) leftovers.insert(n);
  }
  std::string list;
  for (const auto& n : leftovers) list += n + " ";
  EXPECT_TRUE(leftovers.empty()) << "left in /dev/shm: " << list;
}

}  // namespace
}  // namespace mimic
