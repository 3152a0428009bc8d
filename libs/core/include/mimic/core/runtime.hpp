#pragma once
// The common main() of every mimic process: CLI, layered YAML config with validation, logging,
// lifecycle (configure -> activate -> step... -> deactivate), SIGINT/SIGTERM through a watcher
// thread, health publishing, and distinct exit codes.
//
//   struct MyNode {
//     static constexpr const char* kName = "my_node";
//     static constexpr const char* kDescription = "what it does";
//     struct Config { ...; template <class V> void visit(V& v); };
//     void configure(const Config&, mimic::Context&);  // create readers/writers; may throw
//     void activate(mimic::Context&);
//     mimic::StepResult step(mimic::Context&);         // one cycle; block at most ~100 ms
//     void deactivate(mimic::Context&);                 // drive outputs to a safe state
//   };
//   int main(int argc, char** argv) { return mimic::run<MyNode>(argc, argv); }
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/config.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/core/log.hpp"

namespace mimic {

// Process exit codes (docs/runtime.md).
constexpr int kExitOk = 0;
constexpr int kExitBadConfig = 2;     // unknown key, out-of-range value, unreadable file, bad CLI
constexpr int kExitStartFailed = 3;   // configure/activate failed (DDS, devices, files)
constexpr int kExitRuntimeFault = 4;  // a fault while running

enum class StepResult { running, done };

// Real-time settings of the process (docs/latency.md, "Real-time settings"), applied before the DDS
// participant starts its threads, so that every thread of the process (DDS receive and delivery
// threads, the node thread) inherits them. Off by default; a setting the process may not apply is a
// start-up error naming the key and the capability it needs, never silently ignored.
struct RealtimeConfig {
  int priority = 0;
  std::vector<int> cpus;
  bool lock_memory = false;
  template <class V>
  void visit(V& v) {
    v("priority", priority,
      "SCHED_FIFO priority of every thread of the process (1..98; 0 = normal scheduling); needs "
      "CAP_SYS_NICE or an rtprio limit",
      config::Range{0, 98});
    v("cpus", cpus, "CPU affinity: run only on these CPUs (e.g. [1]; empty = any)",
      config::Range{0, 1023});
    v("lock_memory", lock_memory,
      "mlockall: the process's memory stays resident (no page faults on the control path); needs "
      "CAP_IPC_LOCK or a memlock limit");
  }
};

struct RuntimeConfig {
  std::string name;  // instance name; default: the component name
  std::string log_level = "info";
  double health_period_s = 1.0;  // health message period
  RealtimeConfig realtime;
  dds::DdsConfig dds;
  template <class V>
  void visit(V& v) {
    v("name", name, "instance name (default: component name)");
    v("log_level", log_level, "trace | debug | info | warn | error | off",
      config::OneOf{{"trace", "debug", "info", "warn", "error", "off"}});
    v("health_period_s", health_period_s, "period of the health message", config::Range{0.05, 60});
    v.section("realtime", realtime, "real-time scheduling, CPU affinity, memory locking");
    v.section("dds", dds, "DDS deployment settings (docs/dds.md)");
  }
};

class StepGate;  // step_driver.hpp

// What a node sees of the runtime.
class Context {
 public:
  Context();
  dds::Participant& participant() { return *participant_; }
  std::shared_ptr<dds::Participant> participant_ptr() { return participant_; }
  bool stop_requested() const { return stop_->load(); }
  const std::string& instance() const { return instance_; }
  // Health status reported on mimic/health (msg::STATUS_*), with the last error text.
  void set_status(uint8_t status, const std::string& last_error = "");
  void set_counter(const std::string& name, uint64_t value);
  uint8_t status() const { return status_; }
  // Serialises the node's steps (StepDriver, on whichever thread) with the runtime's use of this
  // Context (health); closed when the runtime leaves its loop.
  const std::shared_ptr<StepGate>& gate() const { return gate_; }

 private:
  friend class RuntimeCore;
  std::shared_ptr<dds::Participant> participant_;
  const std::atomic<bool>* stop_ = nullptr;
  std::string instance_;
  uint8_t status_ = 0;
  std::string last_error_;
  std::map<std::string, uint64_t> counters_;
  std::shared_ptr<StepGate> gate_;
};

// The non-template part of run().
class RuntimeCore {
 public:
  struct Hooks {
    std::function<void(const YAML::Node&)> apply;  // overlays one YAML layer
    std::function<std::string()> dump;             // effective config as YAML
    std::function<void(Context&)> configure, activate, deactivate;
    std::function<StepResult(Context&)> step;
    std::function<void()> destroy;  // releases the node (and with it its endpoints)
  };
  RuntimeCore(const char* name, const char* description, const char* positional, RuntimeConfig& rt);
  int run(int argc, char** argv, const Hooks& hooks);

 private:
  const char* name_;
  const char* description_;
  const char* positional_;
  RuntimeConfig& rt_;
};

template <class T, class = void>
struct PositionalKey {
  static constexpr const char* value = nullptr;
};
template <class T>
struct PositionalKey<T, std::void_t<decltype(T::kPositional)>> {
  static constexpr const char* value = T::kPositional;
};

// The whole configuration of a node: runtime keys, `dds:`, and the node's own keys at top level.
template <class NodeConfig>
struct FullConfig {
  RuntimeConfig rt;
  NodeConfig node;
  template <class V>
  void visit(V& v) {
    rt.visit(v);
    config::visit_struct(node, v);
  }
};

template <class Node>
int run(int argc, char** argv) {
  FullConfig<typename Node::Config> full;
  auto node_ptr = std::make_unique<Node>();
  Node& node = *node_ptr;
  RuntimeCore core(Node::kName, Node::kDescription, PositionalKey<Node>::value, full.rt);
  RuntimeCore::Hooks hooks;
  hooks.apply = [&](const YAML::Node& n) { config::apply_yaml(full, n); };
  hooks.dump = [&] { return config::to_yaml(full); };
  hooks.configure = [&](Context& c) { node.configure(full.node, c); };
  hooks.activate = [&](Context& c) { node.activate(c); };
  hooks.step = [&](Context& c) { return node.step(c); };
  hooks.deactivate = [&](Context& c) { node.deactivate(c); };
  hooks.destroy = [&] { node_ptr.reset(); };
  return core.run(argc, argv, hooks);
}

}  // namespace mimic
