#pragma once
// One condition a node's step waits on for several readers: each reader's on_data() only
// signals it (the middleware thread never does work), the node thread wakes and takes.
#include <chrono>
#include <condition_variable>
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

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
};

}  // namespace mimic
