#include "mimic/core/step_driver.hpp"

#include <exception>
#include <stdexcept>

#include "mimic/core/clock.hpp"
#include "mimic/core/wakeup.hpp"

namespace mimic {

void StepGate::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_.store(true);
}

StepThread parse_step_thread(const std::string& s) {
  return s == "dds" ? StepThread::dds : StepThread::node;
}

struct StepDriver::State {
  std::shared_ptr<StepGate> gate;
  StepThread thread = StepThread::node;
  std::function<int64_t()> step;
  Wakeup node_wakeup;  // the node thread's
  // data arrived that no step has taken yet (dds mode)
  std::atomic<bool> pending{false};
  // set by the node thread's first run(): no step runs on a delivery thread before the node is
  // active (readers are attached in configure())
  std::atomic<bool> started{false};
  std::atomic<int64_t> next_deadline_ns{0};
  std::atomic<uint64_t> dds_steps{0};
  std::atomic<uint64_t> node_steps{0};
  // a step that threw on a delivery thread: no more steps there; the node thread rethrows it
  std::mutex error_mutex;
  std::exception_ptr error;
  std::atomic<bool> failed{false};

  void wake_node() { node_wakeup.notify(); }
};

namespace {

// The State whose step runs on this thread (a write inside a step that delivers to a reader of the
// same node on the same thread must not try to run the step again).
thread_local const StepDriver::State* t_running = nullptr;

struct Running {
  explicit Running(const StepDriver::State* s) : previous(t_running) { t_running = s; }
  ~Running() { t_running = previous; }
  const StepDriver::State* previous;
};

}  // namespace

StepDriver::StepDriver() : state_(std::make_shared<State>()) {}

StepDriver::~StepDriver() {
  // The readers may outlive the driver (and their callbacks hold the state): no step after this.
  State& s = *state_;
  if (!s.gate) return;
  std::lock_guard<std::mutex> lock(s.gate->mutex());
  s.step = nullptr;
}

void StepDriver::configure(std::shared_ptr<StepGate> gate, StepThread thread,
                           std::function<int64_t()> step) {
  state_->gate = std::move(gate);
  state_->thread = thread;
  state_->step = std::move(step);
  state_->next_deadline_ns.store(mono_now_ns());
}

void StepDriver::on_data(State& s) {
  if (s.thread == StepThread::node || !s.started.load() || s.failed.load()) {
    s.wake_node();
    return;
  }
  s.pending.store(true);
  if (t_running == &s) return;  // this thread is inside the step already: it takes the data
  while (s.pending.load()) {
    std::unique_lock<std::mutex> lock(s.gate->mutex(), std::try_to_lock);
    if (!lock.owns_lock()) {
      // A step runs elsewhere (node thread or another delivery thread); it may already have taken
      // this sample, or not: the node thread runs the step once more.
      s.wake_node();
      return;
    }
    if (s.gate->closed() || !s.step) return;
    s.pending.store(false);
    const int64_t before = s.next_deadline_ns.load();
    try {
      Running running(&s);
      s.next_deadline_ns.store(s.step());
    } catch (...) {
      {
        std::lock_guard<std::mutex> e(s.error_mutex);
        s.error = std::current_exception();
      }
      s.failed.store(true);
      s.wake_node();
      return;
    }
    s.dds_steps.fetch_add(1, std::memory_order_relaxed);
    // the node thread sleeps towards the old deadline: wake it when the step brought it forward
    if (s.next_deadline_ns.load() < before) s.wake_node();
  }
}

void StepDriver::run(int64_t max_wait_ns) {
  State& s = *state_;
  if (!s.gate) throw std::logic_error("StepDriver::run before configure");
  const int64_t deadline = std::min(s.next_deadline_ns.load(), mono_now_ns() + max_wait_ns);
  s.node_wakeup.wait_until(deadline);
  if (s.failed.load()) {
    std::lock_guard<std::mutex> e(s.error_mutex);
    if (s.error) std::rethrow_exception(s.error);
  }
  std::lock_guard<std::mutex> lock(s.gate->mutex());
  if (s.gate->closed()) return;
  s.pending.store(false);
  {
    Running running(&s);
    s.next_deadline_ns.store(s.step());
  }
  s.node_steps.fetch_add(1, std::memory_order_relaxed);
  s.started.store(true);
}

StepThread StepDriver::thread() const { return state_->thread; }
uint64_t StepDriver::dds_steps() const { return state_->dds_steps.load(); }
uint64_t StepDriver::node_steps() const { return state_->node_steps.load(); }

}  // namespace mimic
