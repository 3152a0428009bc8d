#pragma once
// DDS domain ids for process tests. The facade discovers on loopback by probing 16 participant
// indices per domain, so two test processes that share a domain can run out of indices even with
// their own topic namespaces: each test process gets a block of domains of its own.
//
// Domains 150..229 are this allocator's: 40 blocks of two (domain_for(0), domain_for(1)). A process
// claims the first free block from one picked by its pid with an flock on
// /tmp/mimic-test-domain-<block>.lock, held until it exits, so concurrent processes (ctest -j,
// other runs on the host) never share one. If all blocks are taken, the pid's block is used
// unclaimed. Ids outside the range that tests and scripts use on their own (keep them out of
// 150..229): 10..39 interop (C peer, no namespaces), 42 scripts/main_job.sh, 77 multihost (netns),
// 230 tests/bench/safety_soak.sh, 81 tests/deploy (netns), 97 and 98 the video scripts, 114
// tests/record, 231 and 232 tests/mimic_cli; tests/bench/latency_bench.sh probes 100..232 for ids
// with no bound port.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

namespace mimic::test {

inline constexpr int kFirstTestDomain = 150;
inline constexpr int kTestDomainBlocks = 40;
inline constexpr int kTestDomainsPerBlock = 2;

// The process's block index, claimed on first use.
inline int test_domain_block() {
  static const int block = [] {
    const int first = static_cast<int>(getpid() % kTestDomainBlocks);
    for (int i = 0; i < kTestDomainBlocks; ++i) {
      const int b = (first + i) % kTestDomainBlocks;
      const std::string path = "/tmp/mimic-test-domain-" + std::to_string(b) + ".lock";
      const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0)
        return b;  // fd stays open: the lock lives with the process
      close(fd);
    }
    return first;
  }();
  return block;
}

// Domain k (0 or 1; taken modulo 2) of this test process's block.
inline int domain_for(int k = 0) {
  return kFirstTestDomain + test_domain_block() * kTestDomainsPerBlock +
         ((k % kTestDomainsPerBlock) + kTestDomainsPerBlock) % kTestDomainsPerBlock;
}

}  // namespace mimic::test
