#pragma once
// Helpers for the mvn_gateway / mimic_replay process tests: a DDS probe on a private domain and
// namespace, health watching, counters, and a plain UDP socket on 127.0.0.1.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"

namespace mimic::mvn_test {

using std::chrono::milliseconds;

// Domains: test::domain_for(k) (domain.hpp); a per-pid topic namespace on top.
inline std::string unique_namespace() { return "mvn_test_" + std::to_string(getpid()); }

using test::counter;
using test::counter_or;

// The probe: the shared health probe on the test's domain and the mvn tests' namespace.
class Probe : public test::HealthProbe {
 public:
  explicit Probe(int domain, const std::string& vendor = "auto")
      : test::HealthProbe(domain, unique_namespace(), vendor, "mvn_probe") {}
};

// Common arguments of a process under test on the probe's domain.
inline std::vector<std::string> node_args(const std::string& exe, int domain,
                                          const std::string& name,
                                          std::vector<std::string> extra = {}) {
  std::vector<std::string> a{exe,
                             "--set",
                             "dds.domain_id=" + std::to_string(domain),
                             "--set",
                             "dds.topic_namespace=" + unique_namespace(),
                             "--set",
                             "health_period_s=0.1",
                             "--set",
                             "name=" + name};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// A UDP socket on 127.0.0.1, or another loopback address (a second sender), port 0 = ephemeral.
class TestSocket {
 public:
  explicit TestSocket(uint16_t port = 0, uint32_t address = INADDR_LOOPBACK) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    int buf = 4 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(address);
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~TestSocket() { ::close(fd_); }
  TestSocket(const TestSocket&) = delete;
  TestSocket& operator=(const TestSocket&) = delete;
  bool bound() const { return bound_; }
  uint16_t port() const {
    sockaddr_in a{};
    socklen_t n = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n);
    return ntohs(a.sin_port);
  }
  bool send_to(uint16_t port, const std::vector<uint8_t>& b) const {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a) ==
           static_cast<ssize_t>(b.size());
  }
  // One datagram, waiting up to timeout; nullopt on timeout.
  std::optional<std::vector<uint8_t>> receive(milliseconds timeout) const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    std::vector<uint8_t> b(65536);
    const ssize_t n = ::recv(fd_, b.data(), b.size(), 0);
    if (n < 0) return std::nullopt;
    b.resize(static_cast<size_t>(n));
    return b;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

}  // namespace mimic::mvn_test
