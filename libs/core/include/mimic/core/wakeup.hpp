#pragma once
// "Wait for data or a deadline": one condition a node's step waits on for several readers. Each
// reader's on_data() only signals it (the middleware thread never does work); the node thread
// wakes and takes. A fixed-rate loop passes its Ticker's next deadline (ticker.hpp).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace mimic {

class Wakeup {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
    cv_.notify_one();
  }
  // Registers notify() as the data callback of every reader given.
  template <class... Readers>
  void attach(Readers&... readers) {
    (readers.on_data([this] { notify(); }), ...);
  }
  // Waits until notified or the timeout passes; true when notified. Clears the notification.
  bool wait_for(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool woke = cv_.wait_for(lock, timeout, [this] { return pending_; });
    pending_ = false;
    return woke;
  }
  // Waits until notified or the monotonic time deadline_ns (mono_now_ns(): CLOCK_MONOTONIC, which
  // is steady_clock's); true when notified. Clears the notification.
  bool wait_until(int64_t deadline_ns) {
    const std::chrono::steady_clock::time_point deadline{std::chrono::nanoseconds(deadline_ns)};
    std::unique_lock<std::mutex> lock(mutex_);
    const bool woke = cv_.wait_until(lock, deadline, [this] { return pending_; });
    pending_ = false;
    return woke;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
};

}  // namespace mimic
