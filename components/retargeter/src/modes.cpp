#include "mimic/retargeter/modes.hpp"
#include "mimic/core/clock.hpp"

#include <algorithm>
#include <cmath>

#include "mimic/msg/all.hpp"
#include "mimic/msg/buttons.hpp"

namespace mimic::retargeter {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::idle: return "idle";
    case Mode::gamepad: return "gamepad";
    case Mode::full_body: return "full_body";
    case Mode::calibration: return "calibration";
  }
  return "?";
}

std::optional<Mode> mode_from_name(const std::string& name) {
  for (Mode m : {Mode::idle, Mode::gamepad, Mode::full_body, Mode::calibration})
    if (name == mode_name(m)) return m;
  return std::nullopt;
}

ModeMachine::Event ModeMachine::on_buttons(
    uint32_t buttons, const std::map<std::string, std::string>& posture_buttons) {
  const uint32_t pressed = buttons & ~last_buttons_;
  last_buttons_ = buttons;
  Event e;
  auto is = [&](uint32_t bit) { return (pressed >> bit) & 1u; };
  if (is(msg::BUTTON_B)) {
    menu_ = false;
    if (mode_ != Mode::idle) return request(Mode::idle);
    return e;
  }
  if (mode_ == Mode::calibration) return e;  // only B (abort) or a mode request leave calibration
  if (is(msg::BUTTON_START)) {
    menu_ = true;
    return e;
  }
  if (menu_ && is(msg::BUTTON_X)) {
    menu_ = false;
    return request(Mode::gamepad);
  }
  if (menu_ && is(msg::BUTTON_A)) {
    menu_ = false;
    return request(Mode::full_body);
  }
  if (mode_ == Mode::gamepad) {
    for (const auto& [button, posture] : posture_buttons) {
      const auto bit = msg::button_bit(button);
      if (bit && is(*bit)) e.posture = posture;
    }
  }
  return e;
}

ModeMachine::Event ModeMachine::request(Mode m) {
  Event e;
  e.mode_changed = m != mode_;
  mode_ = m;
  return e;
}

void Blend::start(const std::vector<double>& from, int64_t now_ns, double duration_s) {
  from_ = from;
  start_ns_ = now_ns;
  duration_ns_ = seconds_to_ns(std::max(0.0, duration_s));
}

void Blend::apply(std::vector<double>& q, const std::vector<uint8_t>& set, int64_t now_ns) const {
  if (!active(now_ns) || from_.size() != q.size()) return;
  const double t = std::clamp(
      static_cast<double>(now_ns - start_ns_) / static_cast<double>(duration_ns_), 0.0, 1.0);
  const double s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
  for (size_t i = 0; i < q.size(); ++i) {
    if (set[i] && std::isfinite(from_[i])) q[i] = from_[i] + s * (q[i] - from_[i]);
  }
}

}  // namespace mimic::retargeter
