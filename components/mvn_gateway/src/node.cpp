#include "node.hpp"

#include <cstdio>

#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/mvn_gateway/body_pose.hpp"

namespace mimic::mvn_gateway {

namespace {
constexpr int kPollMs = 50;                // a step blocks at most this long
constexpr size_t kMaxBatchesPerStep = 64;  // then return, so health keeps flowing under load
constexpr int64_t kDegradedAfterDropNs = 2'000'000'000;

std::string seconds(int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", static_cast<double>(ns) / 1e9);
  return buf;
}
}  // namespace

void MvnGatewayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  position_scale_ = cfg.position_unit == "cm" ? 0.01 : 1.0;
  if (auto ep = ipv4_endpoint(cfg.bind_address, cfg.port); !ep) {
    throw config::ConfigError("bind_address: " + ep.error().message);
  }
  DecoderConfig dc;
  dc.limits.max_character_id = cfg.max_character_id;
  dc.limits.quaternion_norm_tolerance = cfg.quaternion_norm_tolerance;
  dc.reassembly_timeout_ns = seconds_to_ns(cfg.reassembly_timeout_s);
  decoder_.emplace(dc);
  batch_ = std::make_unique<ReceiveBatch>();
  writer_ = ctx.participant().writer<msg::BodyPose>(cfg.topic, dds::Qos::sensor_stream());
  auto sock = UdpSocket::bind(cfg.bind_address, cfg.port, cfg.receive_buffer_bytes);
  if (!sock) throw StartError(sock.error().message);
  socket_.emplace(std::move(*sock));
  endpoint_ = cfg.bind_address + ":" + std::to_string(socket_->port());
  const int effective = socket_->receive_buffer_bytes();
  // Linux reports twice the requested size (bookkeeping overhead) when it is granted.
  if (effective / 2 < cfg.receive_buffer_bytes) {
    log().warn("UDP receive buffer is {} bytes, {} requested: raise net.core.rmem_max",
               effective / 2, cfg.receive_buffer_bytes);
  }
  ctx.set_counter("port", socket_->port());
  ctx.set_counter("receive_buffer_bytes", static_cast<uint64_t>(effective));
  log().info("listening for MVN datagrams on UDP {} (characters: {}), publishing {}", endpoint_,
             cfg.character_id < 0 ? std::string("all") : std::to_string(cfg.character_id),
             writer_->topic());
}

void MvnGatewayNode::activate(Context& ctx) {
  active_since_mono_ns_ = mono_now_ns();
  update_health(ctx, active_since_mono_ns_);
}

void MvnGatewayNode::handle(const uint8_t* data, size_t size, int64_t wall_ns, int64_t mono_ns) {
  const auto r = decoder_->feed(data, size, wall_ns, mono_ns);
  if (r.outcome == Decoder::Outcome::dropped) {
    static RateLimit rl(1.0);
    if (rl.ready()) log().warn("dropped a {}-byte datagram: {}", size, to_string(r.reason));
    return;
  }
  if (r.outcome != Decoder::Outcome::pose) return;
  const PoseSample& s = decoder_->pose();
  if (cfg_.character_id >= 0 && s.character_id != cfg_.character_id) {
    ++filtered_;
    return;
  }
  to_body_pose(s, position_scale_, out_);
  writer_->write(out_);
  ++published_;
}

StepResult MvnGatewayNode::step(Context& ctx) {
  if (socket_->wait_readable(kPollMs)) {
    for (size_t b = 0; b < kMaxBatchesPerStep && !ctx.stop_requested(); ++b) {
      const size_t n = socket_->receive_batch(*batch_);
      if (n == 0) break;
      const int64_t mono = mono_now_ns();
      const int64_t wall = wall_now_ns();
      for (size_t i = 0; i < n; ++i) {
        if (batch_->truncated[i]) {
          ++truncated_;
          continue;
        }
        handle(batch_->data(i), batch_->size[i],
               batch_->stamp_ns[i] != 0 ? batch_->stamp_ns[i] : wall, mono);
      }
    }
  }
  const int64_t now = mono_now_ns();
  decoder_->expire(now);
  update_health(ctx, now);
  return StepResult::running;
}

void MvnGatewayNode::update_health(Context& ctx, int64_t now) {
  const auto& c = decoder_->counters();
  ctx.set_counter("datagrams", c.datagrams);
  ctx.set_counter("samples", c.samples);
  ctx.set_counter("published", published_);
  ctx.set_counter("filtered", filtered_);
  ctx.set_counter("messages", c.messages);
  ctx.set_counter("split_samples", c.split_samples);
  ctx.set_counter("unknown_type", c.unknown_type);
  ctx.set_counter("duplicates", c.duplicates);
  ctx.set_counter("gaps", c.gaps);
  ctx.set_counter("out_of_order", c.out_of_order);
  ctx.set_counter("restarts", c.restarts);
  ctx.set_counter("stale", stale_events_);
  ctx.set_counter("dropped", c.dropped_total() + truncated_);
  ctx.set_counter("dropped_truncated", truncated_);
  for (size_t i = 0; i < kDropReasonCount; ++i) {
    ctx.set_counter(std::string("dropped_") + to_string(static_cast<DropReason>(i)), c.dropped[i]);
  }

  // Status: stale when no character (of the filter) sent a pose within stale_timeout_s.
  const auto timeout_ns = seconds_to_ns(cfg_.stale_timeout_s);
  size_t live = 0, stale = 0;
  int64_t newest = 0;
  std::string stale_list;
  for (uint8_t id : decoder_->characters()) {
    if (cfg_.character_id >= 0 && id != cfg_.character_id) continue;
    const CharacterState* cs = decoder_->character(id);
    if (cs == nullptr || cs->samples == 0) continue;
    newest = std::max(newest, cs->last_sample_mono_ns);
    if (now - cs->last_sample_mono_ns > timeout_ns) {
      ++stale;
      stale_list += (stale_list.empty() ? "" : ", ") + std::to_string(id);
    } else {
      ++live;
    }
  }
  ctx.set_counter("characters", live);
  const uint64_t drops = c.dropped_total() + truncated_;
  if (drops != drops_seen_) {
    drops_seen_ = drops;
    last_drop_mono_ns_ = now;
  }
  uint8_t status = msg::STATUS_OK;
  std::string reason;
  if (live == 0 && stale == 0) {
    if (now - active_since_mono_ns_ > timeout_ns) {
      status = msg::STATUS_STALE;
      reason = "no MVN pose sample received on UDP " + endpoint_ + " for " +
               seconds(now - active_since_mono_ns_) + " s";
    }
  } else if (live == 0) {
    status = msg::STATUS_STALE;
    reason = "MVN stream stopped: last pose sample " + seconds(now - newest) +
             " s ago (character " + stale_list + ")";
  } else if (stale > 0) {
    status = msg::STATUS_DEGRADED;
    reason = "character " + stale_list + " stopped streaming";
  } else if (last_drop_mono_ns_ != 0 && now - last_drop_mono_ns_ < kDegradedAfterDropNs) {
    status = msg::STATUS_DEGRADED;
    reason = "dropping invalid MVN datagrams (" + std::to_string(drops) + " so far)";
  }
  if (status != status_) {
    if (status == msg::STATUS_STALE) {
      ++stale_events_;
      ctx.set_counter("stale", stale_events_);
      log().warn("{}", reason);
    } else if (status == msg::STATUS_OK) {
      log().info("MVN stream ok");
    }
    status_ = status;
  }
  ctx.set_status(status, reason);
}

void MvnGatewayNode::deactivate(Context& ctx) {
  update_health(ctx, mono_now_ns());
  socket_.reset();
}

}  // namespace mimic::mvn_gateway
