#pragma once
// Deadman from operator/gamepad: the newest sample of every pad (by pad_id) is kept; the deadman
// counts as held while any connected pad whose newest sample is younger than the timeout has the
// button's bit set.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mimic::safety_filter {

class DeadmanTracker {
 public:
  DeadmanTracker() = default;
  // bit < 0: no deadman (held() is always true).
  DeadmanTracker(int bit, int64_t timeout_ns) : bit_(bit), timeout_ns_(timeout_ns) {}
  bool enabled() const { return bit_ >= 0; }
  void on_gamepad(uint32_t pad_id, bool connected, uint32_t buttons, int64_t now_ns);
  bool held(int64_t now_ns) const;
  // Connected pads heard from within the timeout.
  size_t live_pads(int64_t now_ns) const;

 private:
  struct Pad {
    uint32_t id;
    bool connected;
    uint32_t buttons;
    int64_t at_ns;
  };
  int bit_ = -1;
  int64_t timeout_ns_ = 500'000'000;
  std::vector<Pad> pads_;
};

}  // namespace mimic::safety_filter
