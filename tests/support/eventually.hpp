#pragma once
// Waiting on an observed condition instead of a fixed sleep: a test that needs "the recorder has
// seen the last frame" asks for exactly that and gets it as soon as it holds, however loaded the
// machine is. The timeout is a bound for a broken system, not a guess at how long things take.
//
//   ASSERT_TRUE(test::eventually([&] { return reader->take_all().size() > 0; }, 10s)) << "...";
//
// pred is polled every `poll` (default 5 ms) until it returns true or the deadline passes; it is
// called once more at the deadline, so a condition that became true while the caller slept is not
// missed. Returns whether pred held.
#include <chrono>
#include <thread>

#include "mimic/core/clock.hpp"

namespace mimic::test {

template <class Pred>
bool eventually(Pred&& pred, std::chrono::milliseconds timeout,
                std::chrono::milliseconds poll = std::chrono::milliseconds(5)) {
  const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
  while (true) {
    if (pred()) return true;
    if (mono_now_ns() >= deadline) return pred();
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace mimic::test
