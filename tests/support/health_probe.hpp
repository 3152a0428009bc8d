#pragma once
// The probe of every process test: a participant on the test's domain and topic namespace with a
// deep mimic/health reader (several processes publish health on one keyless topic, so depth 1
// could hide one behind another), the node arguments for that domain and namespace, and the waits
// for an observed condition (a health report, any sample) with an optional `tick` run between
// polls (e.g. keep sending). A test's own probe derives from it and adds its topics' readers and
// writers.
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "mimic/core/clock.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "test_env.hpp"

namespace mimic::test {

inline std::optional<uint64_t> counter(const msg::Health& h, const std::string& name) {
  for (const auto& c : h.counters()) {
    if (c.name() == name) return c.value();
  }
  return std::nullopt;
}
inline uint64_t counter_or(const msg::Health& h, const std::string& name, uint64_t dflt = ~0ull) {
  return counter(h, name).value_or(dflt);
}

class HealthProbe {
 public:
  HealthProbe(int domain, const std::string& topic_namespace, const std::string& vendor = "auto",
              const std::string& name = "test_probe") {
    cfg.vendor = vendor;
    cfg.domain_id = domain;
    cfg.topic_namespace = topic_namespace;
    auto p = dds::Participant::create(cfg, name);
    if (p) participant = *p;
    if (participant) {
      health = participant->reader<msg::Health>(
          "mimic/health", dds::Qos{"probe_health", dds::Qos::Reliability::reliable,
                                   dds::Qos::Durability::transient_local, 64});
    }
  }
  bool ok() const { return participant != nullptr; }

  // The command line of `exe` on this probe's domain and namespace (test_env.hpp's node_args).
  std::vector<std::string> args(const std::string& exe, const std::string& vendor,
                                std::vector<std::string> extra = {}) const {
    return node_args(exe, vendor, cfg.domain_id, cfg.topic_namespace, std::move(extra));
  }

  // The first sample taken from r that satisfies pred, waiting up to timeout; tick runs before
  // every poll (at least every `poll`).
  template <class T>
  static std::optional<T> wait_sample(
      dds::Reader<T>& r, const std::function<bool(const T&)>& pred,
      std::chrono::milliseconds timeout, const std::function<void()>& tick = {},
      std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (mono_now_ns() < deadline) {
      if (tick) tick();
      if (r.wait(poll)) {
        for (auto& m : r.take_all()) {
          if (pred(m)) return m;
        }
      }
    }
    return std::nullopt;
  }
  // The first health report of any process that satisfies pred (wait_sample on mimic/health).
  std::optional<msg::Health> wait_any_health(
      const std::function<bool(const msg::Health&)>& pred, std::chrono::milliseconds timeout,
      const std::function<void()>& tick = {},
      std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
    return wait_sample<msg::Health>(
        *health,
        [&](const msg::Health& h) {
          last[h.instance()] = h;
          return pred(h);
        },
        timeout, tick, poll);
  }

  // The newest health sample of `instance` that satisfies pred, waiting up to timeout.
  std::optional<msg::Health> wait_health(const std::string& instance,
                                         const std::function<bool(const msg::Health&)>& pred,
                                         std::chrono::milliseconds timeout,
                                         const std::function<void()>& tick = {}) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (true) {
      if (tick) tick();
      msg::Health h;
      std::optional<msg::Health> found;
      while (health->take_next(h)) {
        last[h.instance()] = h;
        if (h.instance() != instance) continue;
        if (pred(h)) found = h;
      }
      if (found) return found;
      const int64_t left = deadline - mono_now_ns();
      if (left <= 0) return std::nullopt;
      health->wait(
          std::chrono::nanoseconds(std::min<int64_t>(left, tick ? 20'000'000 : 50'000'000)));
    }
  }
  // Waits until `instance` reports LIFECYCLE_ACTIVE (it configured and activated).
  bool wait_active(const std::string& instance, std::chrono::milliseconds timeout) {
    return wait_health(
               instance, [](const msg::Health& h) { return h.state() == msg::LIFECYCLE_ACTIVE; },
               timeout)
        .has_value();
  }
  // The newest health of instance seen so far by wait_health.
  std::optional<msg::Health> latest(const std::string& instance) const {
    auto it = last.find(instance);
    if (it == last.end()) return std::nullopt;
    return it->second;
  }

  dds::DdsConfig cfg;
  std::shared_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Reader<msg::Health>> health;
  std::map<std::string, msg::Health> last;  // the newest report of every instance seen
};

}  // namespace mimic::test
