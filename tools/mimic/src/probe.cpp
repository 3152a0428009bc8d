// `mimic ping` / `mimic pong`: a round-trip latency probe over the facade.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include "commands.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::cli {
namespace {

constexpr const char* kPingTopic = "mimic/probe/ping";
constexpr const char* kPongTopic = "mimic/probe/pong";

struct ProbeTopics {
  std::string qos = "command";
  std::string channel = "";  // lets several probe pairs share a domain
  template <class V>
  void visit_topics(V& v) {
    v("qos", qos, "QoS profile of the probe topics", config::OneOf{dds::Qos::names()});
    v("channel", channel, "suffix of the probe topic names (several probe pairs on one domain)");
  }
  std::string ping_topic() const {
    return channel.empty() ? kPingTopic : std::string(kPingTopic) + "/" + channel;
  }
  std::string pong_topic() const {
    return channel.empty() ? kPongTopic : std::string(kPongTopic) + "/" + channel;
  }
};

dds::Qos qos_of(const std::string& name) {
  auto q = dds::Qos::by_name(name);
  if (!q) throw config::ConfigError(q.error().message);
  return *q;
}

class PongNode {
 public:
  static constexpr const char* kName = "pong";
  static constexpr const char* kDescription =
      "mimic pong: answers latency probes from `mimic ping`.";
  struct Config : ProbeTopics {
    int count = 0;
    template <class V>
    void visit(V& v) {
      visit_topics(v);
      v("count", count, "exit after answering this many probes (0 = run until stopped)",
        config::Range{0, 1e9});
    }
  };

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    in_ = ctx.participant().reader<msg::Probe>(cfg.ping_topic(), qos_of(cfg.qos));
    out_ = ctx.participant().writer<msg::Probe>(cfg.pong_topic(), qos_of(cfg.qos));
  }
  void activate(Context&) {}
  StepResult step(Context& ctx) {
    if (!in_->wait(std::chrono::milliseconds(100))) return StepResult::running;
    msg::Probe p;
    while (in_->take_next(p)) {
      out_->write(p);  // new header seq/stamp; id, origin stamp and payload echoed
      ++answered_;
      if (cfg_.count > 0 && answered_ >= static_cast<uint64_t>(cfg_.count)) return StepResult::done;
    }
    ctx.set_counter("answered", answered_);
    ctx.set_counter("gaps", in_->gaps());
    return StepResult::running;
  }
  void deactivate(Context&) {}

 private:
  Config cfg_;
  std::unique_ptr<dds::Reader<msg::Probe>> in_;
  std::unique_ptr<dds::Writer<msg::Probe>> out_;
  uint64_t answered_ = 0;
};

class PingNode {
 public:
  static constexpr const char* kName = "ping";
  static constexpr const char* kDescription =
      "mimic ping: sends latency probes to `mimic pong` (one outstanding at a time) and prints "
      "round-trip statistics.";
  struct Config : ProbeTopics {
    int count = 100;
    double rate_hz = 100;
    int payload_bytes = 1024;
    double discovery_timeout_s = 10;
    double reply_timeout_s = 1;
    int warmup = 10;
    std::string json;
    template <class V>
    void visit(V& v) {
      visit_topics(v);
      v("count", count, "number of measured probes", config::Range{1, 1e9});
      v("rate_hz", rate_hz, "probe rate (0 = as fast as replies come)", config::Range{0, 1e6});
      v("payload_bytes", payload_bytes, "payload size of each probe", config::Range{0, 64 << 20});
      v("discovery_timeout_s", discovery_timeout_s, "how long to wait for a pong",
        config::Range{0.1, 600});
      v("reply_timeout_s", reply_timeout_s, "a probe without reply after this is lost",
        config::Range{0.001, 60});
      v("warmup", warmup, "unmeasured probes sent first", config::Range{0, 1e6});
      v("json", json, "also write the statistics to this JSON file");
    }
  };

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    out_ = ctx.participant().writer<msg::Probe>(cfg.ping_topic(), qos_of(cfg.qos));
    in_ = ctx.participant().reader<msg::Probe>(cfg.pong_topic(), qos_of(cfg.qos));
  }
  void activate(Context& ctx) {
    const auto timeout =
        std::chrono::milliseconds(static_cast<int64_t>(cfg_.discovery_timeout_s * 1000));
    if (!out_->wait_for_readers(1, timeout) || !in_wait_writers(timeout)) {
      throw StartError("no pong answered within " + std::to_string(cfg_.discovery_timeout_s) +
                       " s (is `mimic pong` running on the same domain?)");
    }
    log().info("pong found; {} probes of {} bytes", cfg_.count, cfg_.payload_bytes);
    (void)ctx;
  }
  StepResult step(Context& ctx) {
    const int total = cfg_.warmup + cfg_.count;
    const int64_t period_ns = cfg_.rate_hz > 0 ? seconds_to_ns(1.0 / cfg_.rate_hz) : 0;
    int64_t next = mono_now_ns();
    msg::Probe p;
    p.origin(ctx.instance());
    p.payload().assign(static_cast<size_t>(cfg_.payload_bytes), 0xA5);
    for (int i = 0; i < total && !ctx.stop_requested(); ++i) {
      p.id(static_cast<uint64_t>(i));
      p.header().source_stamp_ns(wall_now_ns());
      const int64_t sent = mono_now_ns();
      p.origin_stamp_ns(sent);
      out_->write(p);
      const int64_t deadline = sent + seconds_to_ns(cfg_.reply_timeout_s);
      bool got = false;
      msg::Probe r;
      while (!got && mono_now_ns() < deadline) {
        if (!in_->wait(std::chrono::nanoseconds(deadline - mono_now_ns()))) break;
        while (in_->take_next(r)) {
          if (r.id() == static_cast<uint64_t>(i) && r.origin() == ctx.instance()) got = true;
        }
      }
      if (i >= cfg_.warmup) {
        if (got) {
          rtt_us_.push_back(static_cast<double>(mono_now_ns() - sent) / 1e3);
        } else {
          ++lost_;
        }
      }
      if (period_ns > 0) {
        next += period_ns;
        const int64_t wait = next - mono_now_ns();
        if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
      }
    }
    report();
    if (rtt_us_.empty()) throw std::runtime_error("no probe was answered");
    return StepResult::done;
  }
  void deactivate(Context&) {}

 private:
  bool in_wait_writers(std::chrono::milliseconds timeout) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000;
    while (in_->matched_writers() == 0) {
      if (mono_now_ns() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  static double pct(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t i =
        std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size())));
    return v[i];
  }
  void report() {
    const double p50 = pct(rtt_us_, 50), p90 = pct(rtt_us_, 90), p99 = pct(rtt_us_, 99);
    const double mx = rtt_us_.empty() ? 0 : *std::max_element(rtt_us_.begin(), rtt_us_.end());
    const double mn = rtt_us_.empty() ? 0 : *std::min_element(rtt_us_.begin(), rtt_us_.end());
    std::printf(
        "probes %d payload %d B: received %zu lost %llu | round trip us: min %.1f p50 %.1f p90 "
        "%.1f p99 %.1f max %.1f\n",
        cfg_.count, cfg_.payload_bytes, rtt_us_.size(), static_cast<unsigned long long>(lost_), mn,
        p50, p90, p99, mx);
    std::fflush(stdout);
    if (!cfg_.json.empty()) {
      std::ofstream f(cfg_.json);
      f << "{\"count\": " << cfg_.count << ", \"payload_bytes\": " << cfg_.payload_bytes
        << ", \"received\": " << rtt_us_.size() << ", \"lost\": " << lost_
        << ", \"rtt_us\": {\"min\": " << mn << ", \"p50\": " << p50 << ", \"p90\": " << p90
        << ", \"p99\": " << p99 << ", \"max\": " << mx << "}}\n";
    }
  }
  Config cfg_;
  std::unique_ptr<dds::Writer<msg::Probe>> out_;
  std::unique_ptr<dds::Reader<msg::Probe>> in_;
  std::vector<double> rtt_us_;
  uint64_t lost_ = 0;
};

}  // namespace

int ping_main(int argc, char** argv) { return run<PingNode>(argc, argv); }
int pong_main(int argc, char** argv) { return run<PongNode>(argc, argv); }

}  // namespace mimic::cli
