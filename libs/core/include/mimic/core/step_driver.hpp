#pragma once
// Where a node's step runs when data arrives (docs/architecture.md, "Loops"; docs/latency.md).
//
//   node  the middleware's listener only wakes the node's own thread, which takes and computes (the
//         default of every node: a step that can block never stalls a DDS receive thread);
//   dds   a node whose step is bounded and non-blocking (retargeter, safety filter) runs it on the
//         DDS delivery thread that brought the data: no wake-up hand-off on the hot path.
//
// In both modes the node thread still runs the step at its deadlines (periodic duties: status,
// watchdogs, commands at a fixed rate). All steps of a node, on whichever thread, and everything
// the runtime does with the node's Context (health) are serialised by the Context's StepGate, so
// node code stays single-threaded. A delivery thread never blocks on the gate: when it is busy the
// delivery thread marks the work pending and leaves (the holder, or the node thread, runs it), so
// no lock order between the gate and the middleware's own locks can deadlock. Once the runtime
// leaves its loop it closes the gate: no step runs on any thread after that (deactivate() sees a
// quiet node).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "mimic/core/config.hpp"

namespace mimic {

// Serialises a node's steps and the runtime's use of its Context; closed when the node stops.
class StepGate {
 public:
  std::mutex& mutex() { return mutex_; }
  // Closes the gate: waits for a running step to finish; no step runs after this returns.
  void close();
  bool closed() const { return closed_.load(); }  // read with mutex() held for a decision

 private:
  std::mutex mutex_;
  std::atomic<bool> closed_{false};
};

enum class StepThread { node, dds };

// The config key every node with a StepDriver declares (`step_thread: dds | node`).
inline config::OneOf step_thread_choices() { return config::OneOf{{"dds", "node"}}; }
StepThread parse_step_thread(const std::string& s);  // "dds" | "node" (validated by the config)

class StepDriver {
 public:
  StepDriver();
  ~StepDriver();
  StepDriver(const StepDriver&) = delete;
  StepDriver& operator=(const StepDriver&) = delete;

  // step is the node's step body (take, compute, publish; never waits); it returns when the node
  // thread must run it next at the latest (monotonic ns: the next periodic duty). Call once in
  // configure(), before attach(), with the Context's gate (ctx.gate()).
  void configure(std::shared_ptr<StepGate> gate, StepThread thread, std::function<int64_t()> step);
  // Data on any of these readers runs (dds) or wakes (node) the step.
  template <class... Readers>
  void attach(Readers&... readers) {
    (readers.on_data([s = state_] { on_data(*s); }), ...);
  }
  // On the node thread (the node's step()): waits until woken by data (node mode), the step's own
  // deadline or max_wait_ns from now, then runs the step with the gate held. A step that threw on
  // a delivery thread rethrows here (a runtime fault, as on the node thread). Returns at once when
  // the gate is closed.
  void run(int64_t max_wait_ns = 100'000'000);

  StepThread thread() const;
  // Steps run on a delivery thread / on the node thread so far (health counters step_dds,
  // step_node).
  uint64_t dds_steps() const;
  uint64_t node_steps() const;

  struct State;

 private:
  static void on_data(State& s);
  std::shared_ptr<State> state_;  // shared with the readers' callbacks, which may outlive *this
};

}  // namespace mimic
