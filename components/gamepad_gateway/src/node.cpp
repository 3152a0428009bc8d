#include "node.hpp"
#include "mimic/core/clock.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <thread>

namespace mimic::gamepad_gateway {
namespace {

constexpr const char* kTopic = "operator/gamepad";
constexpr const char* kEStopTopic = "safety/estop";
constexpr int64_t kReportPeriodNs = 100'000'000;

}  // namespace

void GamepadGatewayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  if (cfg.rate_hz > cfg.poll_hz) {
    throw config::ConfigError("rate_hz: " + fmt::format("{:g}", cfg.rate_hz) +
                              " is above poll_hz (" + fmt::format("{:g}", cfg.poll_hz) + ")");
  }
  poll_ = Ticker(seconds_to_ns(1.0 / cfg.poll_hz));

  SdlOptions o;
  o.joycons_combined = cfg.joycons_combined;
  o.joycons_vertical = cfg.joycons_vertical;
  o.button_labels = cfg.button_labels;
  o.mappings_file = cfg.mappings_file;
  o.stick_deadzone = cfg.stick_deadzone;
  o.imu = cfg.imu;
  o.pair_imu_right = cfg.joycon_pair_imu == "right";
  auto pads = SdlGamepads::open(o);
  if (!pads) {
    if (!cfg.mappings_file.empty() &&
        pads.error().message.find(cfg.mappings_file) != std::string::npos) {
      throw config::ConfigError("mappings_file: " + pads.error().message);
    }
    throw StartError(pads.error().message);
  }
  pads_ = std::move(*pads);

  out_ = ctx.participant().writer<msg::GamepadState>(kTopic, dds::Qos::sensor_stream());
  estop_button_.emplace(msg::button_bit(cfg.estop_button));
  if (estop_button_->enabled()) {
    estop_out_ = ctx.participant().writer<msg::EStop>(kEStopTopic, dds::Qos::event_latched());
    estop_in_ = ctx.participant().reader<msg::EStop>(kEStopTopic, dds::Qos::event_latched());
    log().info("e-stop button: '{}' on any pad engages {}", cfg.estop_button, kEStopTopic);
  }
  ScheduleOptions s;
  s.period_ns = seconds_to_ns(1.0 / cfg.rate_hz);
  s.change_threshold = cfg.change_threshold;
  gateway_.emplace(*pads_, s, [this](const PadState& st) {
    to_msg(st, msg_);
    out_->write(msg_);
    if (estop_button_->pressed(st)) engage_estop(st);
  });

  if (cfg.virtual_test_device != "none") {
    // Device simulator (virtual_pad.hpp): read back through exactly the path of a real pad.
    const PadKind kind = *parse_kind(cfg.virtual_test_device);
    auto v = VirtualPad::attach(kind, std::string("mimic virtual ") + to_string(kind));
    if (!v) throw StartError(v.error().message);
    simulator_.emplace(std::move(*v));
    log().warn("virtual_test_device: attached a SIMULATED {} pad (not a real gamepad)",
               to_string(kind));
  }
  if (!cfg.virtual_test_press.empty()) {
    if (!simulator_) throw config::ConfigError("virtual_test_press: needs a virtual_test_device");
    press_bit_ = msg::button_bit(cfg.virtual_test_press);
    log().warn("virtual_test_press: the simulated pad presses '{}' every {:g} s",
               cfg.virtual_test_press, cfg.virtual_test_press_period_s);
  }
}

void GamepadGatewayNode::activate(Context&) {
  press_t0_ns_ = mono_now_ns();
  poll_.start(press_t0_ns_);
  next_report_ns_ = 0;  // first report after the first poll
}

StepResult GamepadGatewayNode::step(Context& ctx) {
  if (!poll_.wait(50'000'000)) return StepResult::running;
  const int64_t now = mono_now_ns();
  simulate_press(now);
  gateway_->step(now, wall_now_ns());
  // The engage is latched (transient local) for processes that start later, until someone resets
  // the e-stop: then this writer's history goes (a new writer), so a restarted filter or adapter
  // is not re-latched by an engage that was already reset.
  if (estop_in_) {
    for (const auto& e : estop_in_->take_all()) {
      if (engaged_ && e.reset() && !e.engage()) {
        engaged_ = false;
        estop_out_ = ctx.participant().writer<msg::EStop>(kEStopTopic, dds::Qos::event_latched());
        log().info("e-stop reset by '{}': this gateway's engage is withdrawn for late joiners",
                   e.source());
      }
    }
  }
  if (now >= next_report_ns_) {
    next_report_ns_ = now + kReportPeriodNs;
    report(ctx);
  }
  return StepResult::running;
}

// Device simulator: the virtual pad's button goes down for 0.2 s once per period (the first
// press one period after the start), read back through SDL like a real press.
void GamepadGatewayNode::simulate_press(int64_t now) {
  if (!press_bit_ || !simulator_) return;
  const auto period = seconds_to_ns(cfg_.virtual_test_press_period_s);
  const int64_t t = now - press_t0_ns_;
  const bool down = t >= period && t % period < 200'000'000;
  if (down != press_down_ && simulator_->set_button(*press_bit_, down)) press_down_ = down;
}

void GamepadGatewayNode::engage_estop(const PadState& st) {
  msg::EStop e;
  e.header().source_stamp_ns(st.stamp_ns);
  e.engage(true);
  e.reset(false);
  e.source(fmt::format("gamepad_gateway: pad {} ({})", st.pad_id, st.name));
  e.reason(fmt::format("e-stop button '{}' pressed", cfg_.estop_button));
  estop_out_->write(e);
  engaged_ = true;
  log().warn("E-STOP engaged: '{}' pressed on pad {} ({})", cfg_.estop_button, st.pad_id, st.name);
}

void GamepadGatewayNode::deactivate(Context& ctx) {
  // Safe state: every reader sees its pads released.
  if (gateway_) gateway_->release_all(wall_now_ns());
  report(ctx);
}

void GamepadGatewayNode::report(Context& ctx) {
  const auto& c = pads_->counters();
  const auto n = static_cast<int>(pads_->pads().size());
  uint64_t imu = 0;
  for (const auto& p : pads_->pads()) imu += p.has_imu ? 1 : 0;
  ctx.set_counter("pads_connected", static_cast<uint64_t>(n));
  ctx.set_counter("pads_with_imu", imu);
  ctx.set_counter("connects", c.connects);
  ctx.set_counter("disconnects", c.disconnects);
  ctx.set_counter("unmapped_joysticks", c.unmapped_joysticks);
  ctx.set_counter("open_failures", c.open_failures);
  ctx.set_counter("sensor_failures", c.sensor_failures);
  ctx.set_counter("published", gateway_ ? gateway_->published() : 0);
  ctx.set_counter("estop_presses", estop_button_ ? estop_button_->presses() : 0);
  ctx.set_counter("loop_overruns", poll_.overruns());
  const uint8_t status = n < cfg_.expected_pads ? msg::STATUS_DEGRADED : msg::STATUS_OK;
  if (status != ctx.status() ||
      (status == msg::STATUS_DEGRADED && c.unmapped_joysticks > reported_unmapped_)) {
    if (status == msg::STATUS_DEGRADED) {
      std::string why = fmt::format("{} of {} expected gamepads connected", n, cfg_.expected_pads);
      if (!pads_->last_unmapped().empty())
        why += "; joystick " + pads_->last_unmapped() + " has no mapping";
      ctx.set_status(status, why);
      log().warn("{}", why);
    } else {
      ctx.set_status(status);
    }
    reported_unmapped_ = c.unmapped_joysticks;
  }
}

}  // namespace mimic::gamepad_gateway
