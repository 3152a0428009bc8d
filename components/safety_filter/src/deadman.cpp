#include "mimic/safety_filter/deadman.hpp"

#include <utility>

namespace mimic::safety_filter {

void DeadmanTracker::on_gamepad(uint32_t pad_id, bool connected, uint32_t buttons, int64_t now_ns) {
  for (auto& p : pads_) {
    if (p.id == pad_id) {
      p = Pad{pad_id, connected, buttons, now_ns};
      return;
    }
  }
  if (pads_.size() < 64) pads_.push_back(Pad{pad_id, connected, buttons, now_ns});
}

bool DeadmanTracker::held(int64_t now_ns) const {
  if (bit_ < 0) return true;
  for (const auto& p : pads_) {
    if (p.connected && now_ns - p.at_ns <= timeout_ns_ && ((p.buttons >> bit_) & 1u) != 0)
      return true;
  }
  return false;
}

size_t DeadmanTracker::live_pads(int64_t now_ns) const {
  size_t n = 0;
  for (const auto& p : pads_) n += (p.connected && now_ns - p.at_ns <= timeout_ns_) ? 1 : 0;
  return n;
}

}  // namespace mimic::safety_filter
