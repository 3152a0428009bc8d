// `mimic topics` and `mimic echo`: introspection of a running system through DDS discovery.
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <thread>

#include "commands.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/msg/introspect.hpp"

namespace mimic::cli {
namespace {

class TopicsNode {
 public:
  static constexpr const char* kName = "topics";
  static constexpr const char* kDescription =
      "mimic topics: lists the participants and topics discovered on the domain.";
  struct Config {
    double wait_s = 2.0;
    template <class V>
    void visit(V& v) {
      v("wait_s", wait_s, "how long to listen to discovery before printing", config::Range{0, 600});
    }
  };
  void configure(const Config& cfg, Context&) { cfg_ = cfg; }
  void activate(Context&) {}
  StepResult step(Context& ctx) {
    const int64_t until = mono_now_ns() + seconds_to_ns(cfg_.wait_s);
    while (mono_now_ns() < until && !ctx.stop_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    auto parts = ctx.participant().discovered_participants();
    std::map<std::string, std::string> names;
    for (const auto& p : parts) names[p.key] = p.name;
    std::printf("participants (%zu):\n", parts.size());
    for (const auto& p : parts)
      std::printf("  %s  %s\n", p.key.c_str(), p.name.empty() ? "(unnamed)" : p.name.c_str());
    struct TopicInfo {
      std::set<std::string> types, writers, readers;
    };
    std::map<std::string, TopicInfo> topics;
    for (const auto& e : ctx.participant().discovered_endpoints()) {
      auto& t = topics[e.topic];
      t.types.insert(e.type);
      const std::string who =
          names.count(e.participant_key) ? names[e.participant_key] : e.participant_key;
      (e.is_writer ? t.writers : t.readers).insert(who.empty() ? e.participant_key : who);
    }
    std::printf("topics (%zu):\n", topics.size());
    for (const auto& [name, t] : topics) {
      std::string types, writers, readers;
      for (const auto& s : t.types) types += (types.empty() ? "" : ",") + s;
      for (const auto& s : t.writers) writers += (writers.empty() ? "" : ",") + s;
      for (const auto& s : t.readers) readers += (readers.empty() ? "" : ",") + s;
      std::printf("  %-32s %-28s writers: [%s] readers: [%s]\n", name.c_str(), types.c_str(),
                  writers.c_str(), readers.c_str());
    }
    std::fflush(stdout);
    return StepResult::done;
  }
  void deactivate(Context&) {}

 private:
  Config cfg_;
};

// One entry per IDL message type: subscribe and print.
using EchoLoop = std::function<StepResult(Context&)>;
using EchoFactory = EchoLoop (*)(Context&, const std::string& topic, const dds::Qos& qos, int count,
                                 int max_elements);

template <class T>
EchoLoop make_echo(Context& ctx, const std::string& topic, const dds::Qos& qos, int count,
                   int max_elements) {
  std::shared_ptr<dds::Reader<T>> reader = ctx.participant().reader<T>(topic, qos);
  auto printed = std::make_shared<int>(0);
  return [reader, printed, count, max_elements, topic](Context&) {
    if (!reader->wait(std::chrono::milliseconds(100))) return StepResult::running;
    T sample;
    while (reader->take_next(sample)) {
      std::printf("--- %s #%d (gaps %llu)\n%s", topic.c_str(), *printed + 1,
                  static_cast<unsigned long long>(reader->gaps()),
                  msg::to_text(sample, static_cast<size_t>(max_elements)).c_str());
      std::fflush(stdout);
      if (count > 0 && ++*printed >= count) return StepResult::done;
      if (count == 0) ++*printed;
    }
    return StepResult::running;
  };
}

template <class... Ts>
std::map<std::string, EchoFactory> echo_table(msg::TypeList<Ts...>) {
  return {{msg::TypeName<Ts>::value, &make_echo<Ts>}...};
}

class EchoNode {
 public:
  static constexpr const char* kName = "echo";
  static constexpr const char* kDescription =
      "mimic echo TOPIC: prints the samples published on a topic (its type is found by discovery).";
  static constexpr const char* kPositional = "topic";
  struct Config {
    std::string topic;
    std::string type;
    std::string qos = "sensor_stream";
    int count = 0;
    double discovery_timeout_s = 5;
    int max_elements = 8;
    template <class V>
    void visit(V& v) {
      v("topic", topic, "topic to print (relative to dds.topic_namespace)");
      v("type", type, "type name (default: found by discovery), e.g. mimic::msg::JointState");
      v("qos", qos, "QoS profile to subscribe with (best effort matches every writer)",
        config::OneOf{dds::Qos::names()});
      v("count", count, "exit after printing this many samples (0 = forever)",
        config::Range{0, 1e9});
      v("discovery_timeout_s", discovery_timeout_s, "how long to look for the topic's type",
        config::Range{0, 600});
      v("max_elements", max_elements, "sequence elements printed per field", config::Range{0, 1e6});
    }
  };
  void configure(const Config& cfg, Context&) {
    if (cfg.topic.empty()) throw config::ConfigError("topic: required (mimic echo TOPIC)");
    cfg_ = cfg;
  }
  void activate(Context& ctx) {
    static const auto table = echo_table(msg::EveryMessage{});
    std::string type = cfg_.type;
    const std::string full = ctx.participant().full_topic(cfg_.topic);
    const int64_t until = mono_now_ns() + seconds_to_ns(cfg_.discovery_timeout_s);
    while (type.empty() && mono_now_ns() < until && !ctx.stop_requested()) {
      for (const auto& e : ctx.participant().discovered_endpoints()) {
        if (e.topic == full) type = e.type;
      }
      if (type.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (type.empty())
      throw StartError("no writer or reader of '" + full + "' found; give --set type=...");
    auto it = table.find(type);
    if (it == table.end())
      throw StartError("'" + full + "' has type " + type + ", which is not a mimic message");
    auto q = dds::Qos::by_name(cfg_.qos);
    if (!q) throw config::ConfigError(q.error().message);
    loop_ = it->second(ctx, cfg_.topic, *q, cfg_.count, cfg_.max_elements);
  }
  StepResult step(Context& ctx) { return loop_(ctx); }
  void deactivate(Context&) {}

 private:
  Config cfg_;
  EchoLoop loop_;
};

}  // namespace

int topics_main(int argc, char** argv) { return run<TopicsNode>(argc, argv); }
int echo_main(int argc, char** argv) { return run<EchoNode>(argc, argv); }

}  // namespace mimic::cli
