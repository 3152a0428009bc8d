#include "mimic/gamepad_gateway/gateway.hpp"

namespace mimic::gamepad_gateway {

bool PublishSchedule::due(const PadState& s, int64_t now_mono_ns) {
  auto it = last_.find(s.pad_id);
  if (it == last_.end()) {
    last_.emplace(s.pad_id, Last{s, now_mono_ns});
    return true;
  }
  Last& l = it->second;
  if (now_mono_ns - l.at_ns < opt_.period_ns && !input_changed(s, l.state, opt_.change_threshold))
    return false;
  l.state = s;
  l.at_ns = now_mono_ns;
  return true;
}

void GamepadGateway::emit(const PadState& s) {
  sink_(s);
  ++published_;
}

void GamepadGateway::step(int64_t now_mono_ns, int64_t now_wall_ns) {
  removed_.clear();
  pads_.poll(now_wall_ns, removed_);
  for (const auto& r : removed_) {
    emit(r);
    schedule_.forget(r.pad_id);
  }
  for (const auto& p : pads_.pads()) {
    if (schedule_.due(p, now_mono_ns)) emit(p);
  }
}

void GamepadGateway::release_all(int64_t now_wall_ns) {
  for (const auto& p : pads_.pads()) {
    PadState off;
    off.pad_id = p.pad_id;
    off.name = p.name;
    off.kind = p.kind;
    off.connected = false;
    off.stamp_ns = now_wall_ns;
    emit(off);
    schedule_.forget(p.pad_id);
  }
}

}  // namespace mimic::gamepad_gateway
