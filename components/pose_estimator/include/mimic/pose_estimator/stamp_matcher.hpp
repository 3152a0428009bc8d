#pragma once
// Pairs two streams by source stamp (header.source_stamp_ns), not by arrival ("latest").
//
// A (keypoints) is the driving stream: each A is paired with the B (depth) whose stamp is nearest,
// if that is within the tolerance. B is buffered (2D detection usually arrives later than the
// depth frame it was computed from). An A is dropped as unmatched when a B newer than its window
// has already arrived (streams are in stamp order, so its partner can no longer come) or when it
// waited longer than max_wait. B frames that no pending or future A can match are dropped.
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <iterator>
#include <optional>
#include <utility>

namespace mimic::pose_estimator {

struct MatcherConfig {
  int64_t tolerance_ns = 10'000'000;  // |stamp_a - stamp_b| allowed
  int64_t max_wait_ns = 500'000'000;  // how long an A waits for its B (arrival clock)
  size_t max_a = 16;                  // buffer sizes (oldest dropped first)
  size_t max_b = 8;
};

struct MatcherCounters {
  uint64_t matched = 0;
  uint64_t dropped_a = 0;  // A without a B within tolerance
  uint64_t dropped_b = 0;  // B no A used
};

template <class A, class B>
class StampMatcher {
 public:
  explicit StampMatcher(MatcherConfig cfg = {}) : cfg_(cfg) {}

  // now_ns: a monotonic arrival clock, used only for max_wait.
  void push_a(int64_t stamp_ns, A a, int64_t now_ns) {
    insert(as_, Item<A>{stamp_ns, now_ns, std::move(a)});
    if (!newest_a_ || stamp_ns > *newest_a_) newest_a_ = stamp_ns;
    while (as_.size() > cfg_.max_a) {
      as_.pop_front();
      ++counters_.dropped_a;
    }
  }
  void push_b(int64_t stamp_ns, B b, int64_t now_ns) {
    insert(bs_, Item<B>{stamp_ns, now_ns, std::move(b)});
    while (bs_.size() > cfg_.max_b) {
      bs_.pop_front();
      ++counters_.dropped_b;
    }
  }

  // The next matched pair (oldest A first), or nullopt when nothing can be matched yet.
  std::optional<std::pair<A, B>> pop(int64_t now_ns) {
    while (!as_.empty()) {
      const int64_t ta = as_.front().stamp;
      // B frames too old for this (the oldest) A and every later one
      while (!bs_.empty() && bs_.front().stamp < ta - cfg_.tolerance_ns) {
        bs_.pop_front();
        ++counters_.dropped_b;
      }
      std::optional<size_t> best;
      int64_t best_d = 0;
      bool newer_b = false;
      for (size_t i = 0; i < bs_.size(); ++i) {
        const int64_t d = std::llabs(bs_[i].stamp - ta);
        if (d <= cfg_.tolerance_ns && (!best || d < best_d)) {
          best = i;
          best_d = d;
        }
        if (bs_[i].stamp > ta + cfg_.tolerance_ns) newer_b = true;
      }
      if (best) {
        // a B nearer the next A may still be needed: only B frames before the chosen one go
        for (size_t i = 0; i < *best; ++i) ++counters_.dropped_b;
        std::pair<A, B> out{std::move(as_.front().value), std::move(bs_[*best].value)};
        bs_.erase(bs_.begin(), bs_.begin() + static_cast<std::ptrdiff_t>(*best) + 1);
        as_.pop_front();
        ++counters_.matched;
        return out;
      }
      if (newer_b || now_ns - as_.front().arrival > cfg_.max_wait_ns) {
        as_.pop_front();
        ++counters_.dropped_a;
        continue;
      }
      return std::nullopt;  // its B may still come
    }
    // no A pending: B frames older than the newest A's window cannot match a future A
    while (newest_a_ && !bs_.empty() && bs_.front().stamp < *newest_a_ - cfg_.tolerance_ns) {
      bs_.pop_front();
      ++counters_.dropped_b;
    }
    return std::nullopt;
  }

  const MatcherCounters& counters() const { return counters_; }
  size_t pending_a() const { return as_.size(); }
  size_t pending_b() const { return bs_.size(); }

 private:
  template <class T>
  struct Item {
    int64_t stamp;
    int64_t arrival;
    T value;
  };
  template <class T>
  static void insert(std::deque<Item<T>>& q, Item<T> item) {
    auto it = q.end();
    while (it != q.begin() && std::prev(it)->stamp > item.stamp) --it;  // usually appends
    q.insert(it, std::move(item));
  }
  MatcherConfig cfg_;
  std::deque<Item<A>> as_;
  std::deque<Item<B>> bs_;
  std::optional<int64_t> newest_a_;
  MatcherCounters counters_;
};

}  // namespace mimic::pose_estimator
