#pragma once
// Shared helpers of the video tests: the probe (tests/support's HealthProbe, with health waits by
// node name), process arguments, an Xvfb server owned by the test.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/core/exec_path.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::video_test {

using std::chrono::milliseconds;

// Process tests take their domain from test::domain_for() (domain.hpp); 97 and 98 are the
// scripts'. Every test also has its own topic namespace.
inline std::string unique_namespace(const std::string& tag) {
  static int n = 0;
  return "vid" + tag + std::to_string(getpid()) + "_" + std::to_string(++n);
}

using test::counter;
inline uint64_t counter0(const msg::Health& h, const std::string& name) {
  return test::counter_or(h, name, 0);
}

struct Probe : test::HealthProbe {
  Probe(int domain, const std::string& ns, const std::string& vendor = "fast")
      : HealthProbe(domain, ns, vendor, "video_probe") {
    if (!ok()) throw std::runtime_error("video probe participant");
  }
  std::vector<std::string> args(const std::string& exe, std::vector<std::string> extra,
                                const std::string& vendor = "fast") const {
    return HealthProbe::args(exe, vendor, std::move(extra));
  }
  // The first health report of `node` (its node name) satisfying pred; runs tick between polls.
  std::optional<msg::Health> wait_health(const std::string& node,
                                         const std::function<bool(const msg::Health&)>& pred,
                                         milliseconds timeout,
                                         const std::function<void()>& tick = {}) {
    return wait_any_health(
        [&](const msg::Health& h) {
          if (h.node_name() != node) return false;
          by_node[node] = h;
          return pred(h);
        },
        timeout, tick);
  }
  std::string last_of(const std::string& node) const {
    auto it = by_node.find(node);
    if (it == by_node.end()) return "(no health from " + node + ")";
    std::ostringstream s;
    s << node << ": state " << int(it->second.state()) << " status " << int(it->second.status())
      << " '" << it->second.last_error() << "'";
    for (const auto& c : it->second.counters()) s << " " << c.name() << "=" << c.value();
    return s.str();
  }
  std::map<std::string, msg::Health> by_node;  // the newest report of every node waited on
};

template <class T>
std::optional<T> wait_sample(dds::Reader<T>& r, const std::function<bool(const T&)>& pred,
                             milliseconds timeout) {
  return test::HealthProbe::wait_sample(r, pred, timeout);
}

// The first `name` on PATH (posix_spawn does not search it), or "".
inline std::string find_on_path(const std::string& name) {
  return mimic::find_on_path(name).value_or("");
}

// An Xvfb server on a free display number, owned (started and killed by PID) by the test.
class Xvfb {
 public:
  static std::string binary() { return find_on_path("Xvfb"); }
  // Tries display numbers from `first`; started() is false when none came up.
  Xvfb(int width, int height, int first = 60 + static_cast<int>(getpid() % 200)) {
    const std::string exe = binary();
    if (exe.empty()) return;
    for (int n = first; n < first + 20 && !proc_; ++n) {
      const std::string lock = "/tmp/.X" + std::to_string(n) + "-lock";
      const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n);
      if (access(lock.c_str(), F_OK) == 0 || access(sock.c_str(), F_OK) == 0) continue;
      auto p = std::make_unique<test::Process>(
          std::vector<std::string>{exe, ":" + std::to_string(n), "-screen", "0",
                                   std::to_string(width) + "x" + std::to_string(height) + "x24",
                                   "-nolisten", "tcp", "-noreset"},
          std::vector<std::string>{}, true);
      if (!p->started()) continue;
      const int64_t deadline = mono_now_ns() + 5'000'000'000LL;
      bool up = false;
      while (mono_now_ns() < deadline) {
        if (access(sock.c_str(), F_OK) == 0) {
          up = true;
          break;
        }
        if (p->wait(milliseconds(20))) break;  // exited: display taken or failed
      }
      if (up) {
        number_ = n;
        proc_ = std::move(p);
      } else {
        log_ += p->output();
      }
    }
  }
  ~Xvfb() {
    if (proc_) {
      proc_->signal(SIGTERM);
      if (!proc_->wait(milliseconds(3000))) proc_->signal(SIGKILL);
      proc_->wait(milliseconds(3000));
    }
  }
  bool started() const { return proc_ != nullptr; }
  std::string display() const { return ":" + std::to_string(number_); }
  const std::string& log() const { return log_; }
  pid_t pid() const { return proc_ ? proc_->pid() : -1; }

 private:
  int number_ = -1;
  std::unique_ptr<test::Process> proc_;
  std::string log_;
};

}  // namespace mimic::video_test
