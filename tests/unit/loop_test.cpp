// The core loop primitives (docs/architecture.md "Loops"): Ticker's schedule and overrun count,
// Wakeup's deadline wait, the second <-> nanosecond conversions. No timing assertions: deadlines
// are placed far in the past or the future.
#include <gtest/gtest.h>

#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/core/wakeup.hpp"

namespace mimic {
namespace {

TEST(ClockTest, SecondsAndNanosecondsConvertAndRoundToTheNearestNanosecond) {
  EXPECT_EQ(seconds_to_ns(0.1), 100'000'000);
  EXPECT_EQ(seconds_to_ns(1.0 / 3.0), 333'333'333);
  EXPECT_EQ(seconds_to_ns(2.0 / 3.0), 666'666'667) << "rounded, not truncated";
  EXPECT_EQ(seconds_to_ns(-0.5), -500'000'000);
  EXPECT_DOUBLE_EQ(ns_to_seconds(1'500'000'000), 1.5);
  EXPECT_DOUBLE_EQ(ns_to_seconds(seconds_to_ns(0.03)), 0.03);
}

TEST(ClockTest, AClockPairReadsBothClocksAtOneInstant) {
  const int64_t mono0 = mono_now_ns(), wall0 = wall_now_ns();
  const ClockPair p = clock_pair_now();
  const int64_t mono1 = mono_now_ns(), wall1 = wall_now_ns();
  EXPECT_GE(p.mono_ns, mono0);
  EXPECT_LE(p.mono_ns, mono1);
  EXPECT_GE(p.wall_ns, wall0);
  EXPECT_LE(p.wall_ns, wall1);
}

TEST(TickerTest, ACycleIsDueAtItsDeadlineAndNotBefore) {
  Ticker sut(seconds_to_ns(10.0));
  sut.start(mono_now_ns() + seconds_to_ns(3600.0));
  EXPECT_FALSE(sut.wait(1'000'000)) << "waited 1 ms of an hour: not due";
  EXPECT_EQ(sut.overruns(), 0u);
  Ticker now(seconds_to_ns(10.0));
  const int64_t t0 = mono_now_ns();
  now.start(t0);
  EXPECT_TRUE(now.wait());
  EXPECT_EQ(now.next_ns(), t0 + seconds_to_ns(10.0))
      << "deadlines are absolute, spaced by the period";
  EXPECT_EQ(now.overruns(), 0u);
}

TEST(TickerTest, AnOverrunOfMoreThanAPeriodIsCountedAndRestartsTheScheduleWithoutABurst) {
  Ticker sut(1'000'000);                          // 1 ms
  sut.start(mono_now_ns() - seconds_to_ns(1.0));  // a second late: 1000 cycles missed
  EXPECT_TRUE(sut.wait());
  EXPECT_EQ(sut.overruns(), 1u);
  EXPECT_GT(sut.next_ns(), mono_now_ns() - 1'000'000) << "the schedule restarts from now";
  EXPECT_LE(sut.next_ns(), mono_now_ns() + 1'000'000);
}

TEST(WakeupTest, WaitUntilReturnsOnANotificationOrAtTheDeadline) {
  Wakeup sut;
  sut.notify();
  EXPECT_TRUE(sut.wait_until(mono_now_ns() + seconds_to_ns(3600.0))) << "already notified";
  EXPECT_FALSE(sut.wait_until(mono_now_ns() - 1)) << "the notification was cleared";
  std::thread t([&] { sut.notify(); });
  EXPECT_TRUE(sut.wait_until(mono_now_ns() + seconds_to_ns(3600.0)));
  t.join();
}

}  // namespace
}  // namespace mimic
