#include "node.hpp"
#include "mimic/core/clock.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <thread>

namespace mimic::headset_gateway {
namespace {

constexpr const char* kTopic = "operator/headset";
constexpr const char* kFrameId = "operator";          // x forward, y left, z up (docs/devices.md)
constexpr int64_t kReportPeriodNs = 100'000'000;      // counters to the health message
constexpr int64_t kDegradedWindowNs = 1'000'000'000;  // a rejected datagram degrades for 1 s
constexpr int kMaxDatagramsPerStep = 256;

}  // namespace

void HeadsetGatewayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  period_ns_ = seconds_to_ns(1.0 / cfg.rate_hz);
  msg_.header().frame_id(kFrameId);

  // Checked whatever the source: a configuration is valid or not, independent of the mode.
  if (!parse_ipv4(cfg.udp.bind_address)) {
    throw config::ConfigError("udp.bind_address: '" + cfg.udp.bind_address +
                              "' is not an IPv4 address");
  }
  auto allowed = SourceFilter::parse(cfg.udp.allowed_sources);
  if (!allowed) throw config::ConfigError("udp.allowed_sources: " + allowed.error().message);
  allowed_sources_ = *allowed;

  if (cfg.source == "udp") {
    auto rx = UdpReceiver::bind(cfg.udp.bind_address, static_cast<uint16_t>(cfg.udp.port));
    if (!rx) throw StartError(rx.error().message);
    udp_.emplace(std::move(*rx));
    PoseStreamOptions o;
    o.unit_tolerance = cfg.udp.unit_tolerance;
    o.stale_timeout_ns = seconds_to_ns(cfg.stale_timeout_s);
    o.use_sender_stamp = cfg.udp.stamp == "sender";
    stream_.emplace(o);
    buffer_.resize(2048);
    msg_.device(cfg.device_name.empty() ? "udp" : cfg.device_name);
    ctx.set_counter("udp_port", udp_->port());
    log().info("receiving headset datagrams on udp {}:{}", cfg.udp.bind_address, udp_->port());
  } else {
    auto hs = OpenHmdHeadset::open(cfg.openhmd.device_index, cfg.openhmd.device);
    if (!hs) throw StartError(hs.error().message);
    headset_ = std::move(*hs);
    frozen_.emplace(seconds_to_ns(cfg.openhmd.frozen_timeout_s));
    log().info("OpenHMD: opened {}", headset_->info().describe());
    msg_.device(cfg.device_name.empty() ? headset_->info().product : cfg.device_name);
  }
  out_ = ctx.participant().writer<msg::HeadsetPose>(kTopic, dds::Qos::sensor_stream());
  report(ctx, true);
}

void HeadsetGatewayNode::activate(Context& ctx) {
  tick_ = Ticker(period_ns_);
  tick_.start();
  next_publish_ns_ = mono_now_ns();
  if (udp_) {
    ctx.set_status(msg::STATUS_STALE, "no headset datagram yet");
  }
}

StepResult HeadsetGatewayNode::step(Context& ctx) {
  const StepResult r = udp_ ? step_udp(ctx) : step_openhmd(ctx);
  report(ctx, false);
  return r;
}

void HeadsetGatewayNode::deactivate(Context& ctx) { report(ctx, true); }

void HeadsetGatewayNode::publish(const HeadSample& s) {
  msg_.header().source_stamp_ns(s.source_stamp_ns);
  auto& o = msg_.orientation();
  o.w(s.orientation.w);
  o.x(s.orientation.x);
  o.y(s.orientation.y);
  o.z(s.orientation.z);
  msg_.position_valid(s.position_valid);
  auto& p = msg_.position();
  p.x(s.position.x);
  p.y(s.position.y);
  p.z(s.position.z);
  out_->write(msg_);
  ++published_;
}

StepResult HeadsetGatewayNode::step_openhmd(Context& ctx) {
  if (!tick_.wait(50'000'000)) return StepResult::running;  // after a stall: no burst
  const int64_t now = mono_now_ns();

  auto r = headset_->read();
  if (!r) {
    ++read_errors_;
    static RateLimit rl(5.0);
    if (rl.ready()) log().warn("OpenHMD read failed: {}", r.error().message);
    ctx.set_status(msg::STATUS_ERROR, r.error().message);
    return StepResult::running;
  }
  const bool frozen = !headset_->info().is_null() && frozen_->observe(r->raw_xyzw, now);
  if (frozen) {
    if (!was_frozen_) {
      ++frozen_events_;
      log().warn("OpenHMD pose unchanged for {} s: not publishing until it moves",
                 cfg_.openhmd.frozen_timeout_s);
      ctx.set_status(msg::STATUS_STALE,
                     "OpenHMD pose frozen (device disconnected or tracking lost?)");
    }
    was_frozen_ = true;
    return StepResult::running;
  }
  was_frozen_ = false;
  HeadSample s;
  s.orientation = r->orientation;
  s.position = r->position;
  s.position_valid = r->position_valid;
  s.source_stamp_ns = wall_now_ns();
  publish(s);
  if (ctx.status() != msg::STATUS_OK) ctx.set_status(msg::STATUS_OK);
  return StepResult::running;
}

void HeadsetGatewayNode::drain_udp() {
  for (int i = 0; i < kMaxDatagramsPerStep; ++i) {
    const auto d = udp_->receive(buffer_);
    if (!d) return;
    const int64_t mono = mono_now_ns();
    if (!allowed_sources_.allows(d->source_be)) {
      stream_->count_bad_source(mono);
      continue;
    }
    const size_t n = std::min(d->size, buffer_.size());
    auto s = stream_->on_datagram(std::span<const uint8_t>(buffer_.data(), n), wall_now_ns(), mono);
    if (!s) continue;
    pending_ = *s;
    if (cfg_.device_name.empty() && d->source_be != last_source_be_) {
      last_source_be_ = d->source_be;
      msg_.device("udp:" + format_ipv4(d->source_be));
    }
  }
}

StepResult HeadsetGatewayNode::step_udp(Context& ctx) {
  int64_t now = mono_now_ns();
  int timeout_ms = 50;
  if (pending_)
    timeout_ms = static_cast<int>(std::clamp<int64_t>((next_publish_ns_ - now) / 1'000'000, 0, 50));
  if (udp_->wait(timeout_ms)) drain_udp();
  now = mono_now_ns();
  if (pending_ && now >= next_publish_ns_) {
    publish(*pending_);
    pending_.reset();
    next_publish_ns_ = now + period_ns_;
  }

  stream_->update(now);
  uint8_t status = msg::STATUS_OK;
  if (stream_->stale(now)) {
    status = msg::STATUS_STALE;
  } else if (stream_->last_rejected_mono_ns() != 0 &&
             now - stream_->last_rejected_mono_ns() < kDegradedWindowNs) {
    status = msg::STATUS_DEGRADED;
  }
  if (status != ctx.status()) {
    report(ctx, true);  // the counters that explain the new status go out with it
    const std::string where = "udp " + cfg_.udp.bind_address + ":" + std::to_string(udp_->port());
    if (status == msg::STATUS_STALE) {
      ctx.set_status(status, stream_->last_accepted_mono_ns() == 0
                                 ? "no valid headset datagram yet on " + where
                                 : fmt::format("no valid headset datagram for {:g} s on {}",
                                               cfg_.stale_timeout_s, where));
      log().warn("headset stream stale ({})", where);
    } else if (status == msg::STATUS_DEGRADED) {
      ctx.set_status(status, "invalid headset datagrams on " + where + " (see counters)");
    } else {
      ctx.set_status(status);
      log().info("headset stream fresh ({})", where);
    }
  }
  return StepResult::running;
}

void HeadsetGatewayNode::report(Context& ctx, bool force) {
  const int64_t now = mono_now_ns();
  if (!force && now < next_report_ns_) return;
  next_report_ns_ = now + kReportPeriodNs;
  ctx.set_counter("published", published_);
  ctx.set_counter("loop_overruns", tick_.overruns());
  if (stream_) {
    const auto& c = stream_->counters();
    ctx.set_counter("datagrams", c.datagrams);
    ctx.set_counter("accepted", c.accepted);
    ctx.set_counter("dropped", c.dropped());
    ctx.set_counter("bad_size", c.bad_size);
    ctx.set_counter("bad_magic", c.bad_magic);
    ctx.set_counter("bad_version", c.bad_version);
    ctx.set_counter("bad_header", c.bad_header);
    ctx.set_counter("bad_source", c.bad_source);
    ctx.set_counter("non_finite", c.non_finite);
    ctx.set_counter("non_unit", c.non_unit);
    ctx.set_counter("normalised", c.normalised);
    ctx.set_counter("seq_missing", c.seq_missing);
    ctx.set_counter("seq_duplicate", c.seq_duplicate);
    ctx.set_counter("seq_out_of_order", c.seq_out_of_order);
    ctx.set_counter("seq_restart", c.seq_restart);
    ctx.set_counter("stale_events", c.stale_events);
  }
  if (headset_) {
    ctx.set_counter("read_errors", read_errors_);
    ctx.set_counter("frozen_events", frozen_events_);
  }
}

}  // namespace mimic::headset_gateway
