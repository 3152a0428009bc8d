// `mimic ping` / `mimic pong`: a round-trip latency probe over the facade.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include "commands.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/step_driver.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::cli {
namespace {

constexpr const char* kPingTopic = "mimic/probe/ping";
constexpr const char* kPongTopic = "mimic/probe/pong";

struct ProbeTopics {
  std::string qos = "command";
  std::string channel = "";  // lets several probe pairs share a domain
  std::string step_thread = "dds";
  template <class V>
  void visit_topics(V& v) {
    v("qos", qos, "QoS profile of the probe topics", config::OneOf{dds::Qos::names()});
    v("channel", channel, "suffix of the probe topic names (several probe pairs on one domain)");
    v("step_thread", step_thread,
      "where a probe is answered / a reply is taken: dds = on the DDS delivery thread, node = the "
      "listener wakes the node's thread (one hand-off per hop; docs/latency.md)",
      step_thread_choices());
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
    driver_.configure(ctx.gate(), parse_step_thread(cfg.step_thread),
                      [this, &ctx] { return answer(ctx); });
    driver_.attach(*in_);
  }
  void activate(Context&) {}
  StepResult step(Context&) {
    driver_.run();
    return done_.load() ? StepResult::done : StepResult::running;
  }
  void deactivate(Context&) {}

 private:
  int64_t answer(Context& ctx) {
    while (!done_.load() && in_->take_next(probe_)) {
      out_->write(probe_);  // new header seq/stamp; id, origin stamp and payload echoed
      ++answered_;
      if (cfg_.count > 0 && answered_ >= static_cast<uint64_t>(cfg_.count)) done_.store(true);
    }
    const int64_t now = mono_now_ns();
    if (now >= next_report_ns_) {
      next_report_ns_ = now + 200'000'000;
      ctx.set_counter("answered", answered_);
      ctx.set_counter("gaps", in_->gaps());
      ctx.set_counter("steps_dds", driver_.dds_steps());
    }
    return now + 100'000'000;
  }

  Config cfg_;
  std::unique_ptr<dds::Reader<msg::Probe>> in_;
  std::unique_ptr<dds::Writer<msg::Probe>> out_;
  StepDriver driver_;
  msg::Probe probe_;
  uint64_t answered_ = 0;
  int64_t next_report_ns_ = 0;
  std::atomic<bool> done_{false};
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
    probe_.origin(ctx.instance());
    probe_.payload().assign(static_cast<size_t>(cfg_.payload_bytes), 0xA5);
    period_ns_ = cfg_.rate_hz > 0 ? seconds_to_ns(1.0 / cfg_.rate_hz) : 0;
    rtt_us_.reserve(static_cast<size_t>(cfg_.count));
    driver_.configure(ctx.gate(), parse_step_thread(cfg.step_thread),
                      [this, &ctx] { return exchange(ctx); });
    driver_.attach(*in_);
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
    driver_.run();
    if (!finished_.load() && !ctx.stop_requested()) return StepResult::running;
    report();
    if (rtt_us_.empty()) throw std::runtime_error("no probe was answered");
    return StepResult::done;
  }
  void deactivate(Context&) {}

 private:
  // One step: takes replies (the probe outstanding is answered: its round trip ends here, on the
  // thread that took it), sends the next probe when it is due (back to back: at once; else on the
  // rate's schedule) and gives up on a probe unanswered after reply_timeout_s. Returns the next
  // deadline: the next send or the reply timeout.
  int64_t exchange(Context& ctx) {
    const int total = cfg_.warmup + cfg_.count;
    while (in_->take_next(reply_)) {
      if (!outstanding_ || reply_.id() != static_cast<uint64_t>(sent_ - 1) ||
          reply_.origin() != ctx.instance())
        continue;
      const int64_t now = mono_now_ns();
      if (sent_ - 1 >= cfg_.warmup) rtt_us_.push_back(static_cast<double>(now - sent_ns_) / 1e3);
      outstanding_ = false;
    }
    int64_t now = mono_now_ns();
    if (outstanding_ && now >= sent_ns_ + reply_timeout_ns()) {
      if (sent_ - 1 >= cfg_.warmup) ++lost_;
      outstanding_ = false;
    }
    if (!outstanding_ && sent_ >= total) {
      finished_.store(true);
      return now + 100'000'000;
    }
    if (!outstanding_ && now >= next_send_ns_) {
      probe_.id(static_cast<uint64_t>(sent_));
      probe_.header().source_stamp_ns(wall_now_ns());
      now = mono_now_ns();
      probe_.origin_stamp_ns(now);
      sent_ns_ = now;
      outstanding_ = true;
      ++sent_;
      // the schedule keeps its phase (like a sensor); back to back it is "now"
      next_send_ns_ = period_ns_ > 0
                          ? std::max((next_send_ns_ == 0 ? now : next_send_ns_) + period_ns_, now)
                          : now;
      out_->write(probe_);
    }
    return outstanding_ ? sent_ns_ + reply_timeout_ns() : next_send_ns_;
  }
  int64_t reply_timeout_ns() const { return seconds_to_ns(cfg_.reply_timeout_s); }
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
  StepDriver driver_;
  msg::Probe probe_, reply_;
  int64_t period_ns_ = 0;
  int sent_ = 0;  // probes sent (ids 0..sent_-1)
  bool outstanding_ = false;
  int64_t sent_ns_ = 0, next_send_ns_ = 0;
  std::atomic<bool> finished_{false};
  std::vector<double> rtt_us_;
  uint64_t lost_ = 0;
};

}  // namespace

int ping_main(int argc, char** argv) { return run<PingNode>(argc, argv); }
int pong_main(int argc, char** argv) { return run<PongNode>(argc, argv); }

}  // namespace mimic::cli
