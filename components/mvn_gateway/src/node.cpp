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

void add(DecoderCounters& a, const DecoderCounters& b) {
  a.datagrams += b.datagrams;
  a.samples += b.samples;
  a.messages += b.messages;
  a.split_samples += b.split_samples;
  a.unknown_type += b.unknown_type;
  a.duplicates += b.duplicates;
  a.gaps += b.gaps;
  a.out_of_order += b.out_of_order;
  a.restarts += b.restarts;
  for (size_t i = 0; i < kDropReasonCount; ++i) a.dropped[i] += b.dropped[i];
}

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
  std::vector<std::string> allowed = cfg.allowed_sources;
  if (!cfg.mvn_host.empty()) {
    if (cfg.mvn_host.find('/') != std::string::npos || !ipv4_endpoint(cfg.mvn_host, 0))
      throw config::ConfigError("mvn_host: '" + cfg.mvn_host + "' is not an IPv4 address");
    allowed.push_back(cfg.mvn_host);
  }
  auto filter = SourceFilter::parse(allowed);
  if (!filter) throw config::ConfigError("allowed_sources: " + filter.error().message);
  allowed_ = *filter;
  decoder_cfg_.limits.max_character_id = cfg.max_character_id;
  decoder_cfg_.limits.quaternion_norm_tolerance = cfg.quaternion_norm_tolerance;
  decoder_cfg_.reassembly_timeout_ns = seconds_to_ns(cfg.reassembly_timeout_s);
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
  log().info("listening for MVN datagrams on UDP {} from {} (characters: {}), publishing {}",
             endpoint_, allowed_.describe(),
             cfg.character_id < 0 ? std::string("all") : std::to_string(cfg.character_id),
             writer_->topic());
}

void MvnGatewayNode::activate(Context& ctx) {
  active_since_mono_ns_ = mono_now_ns();
  update_health(ctx, active_since_mono_ns_);
}

Decoder* MvnGatewayNode::decoder_for(uint32_t source_be, int64_t mono_ns) {
  auto it = sources_.find(source_be);
  if (it != sources_.end()) {
    it->second.last_mono_ns = mono_ns;
    return &it->second.decoder;
  }
  if (sources_.size() >= static_cast<size_t>(cfg_.max_sources)) {
    // room only by retiring a sender that went quiet
    auto oldest = sources_.begin();
    for (auto s = sources_.begin(); s != sources_.end(); ++s)
      if (s->second.last_mono_ns < oldest->second.last_mono_ns) oldest = s;
    if (mono_ns - oldest->second.last_mono_ns <= seconds_to_ns(cfg_.stale_timeout_s))
      return nullptr;
    add(retired_, oldest->second.decoder.counters());
    sources_.erase(oldest);
  }
  auto [pos, inserted] = sources_.emplace(source_be, Source{Decoder(decoder_cfg_), mono_ns});
  (void)inserted;
  log().info("MVN datagrams from {}", format_ipv4(source_be));
  return &pos->second.decoder;
}

DecoderCounters MvnGatewayNode::counters() const {
  DecoderCounters c = retired_;
  for (const auto& [addr, src] : sources_) add(c, src.decoder.counters());
  return c;
}

void MvnGatewayNode::handle(uint32_t source_be, const uint8_t* data, size_t size, int64_t wall_ns,
                            int64_t mono_ns) {
  if (!allowed_.allows(source_be)) {
    ++dropped_source_;
    static RateLimit rl(1.0);
    if (rl.ready())
      log().warn("dropped a datagram from {}: not in allowed_sources / mvn_host ({})",
                 format_ipv4(source_be), allowed_.describe());
    return;
  }
  Decoder* decoder = decoder_for(source_be, mono_ns);
  if (decoder == nullptr) {
    ++dropped_too_many_sources_;
    return;
  }
  const auto r = decoder->feed(data, size, wall_ns, mono_ns);
  if (r.outcome == Decoder::Outcome::dropped) {
    static RateLimit rl(1.0);
    if (rl.ready()) log().warn("dropped a {}-byte datagram: {}", size, to_string(r.reason));
    return;
  }
  if (r.outcome != Decoder::Outcome::pose) return;
  const PoseSample& s = decoder->pose();
  if (cfg_.character_id >= 0 && s.character_id != cfg_.character_id) {
    ++filtered_;
    return;
  }
  // a character is taken from one sender while that one streams it: a second stream of the same
  // suit (a replayed or spoofed one) neither interleaves with it nor blanks it
  Owner& owner = owners_[s.character_id];
  if (owner.source_be != 0 && owner.source_be != source_be &&
      mono_ns - owner.last_mono_ns <= seconds_to_ns(cfg_.stale_timeout_s)) {
    ++dropped_other_source_;
    static RateLimit rl(1.0);
    if (rl.ready())
      log().warn("dropped character {} from {}: {} streams it", s.character_id,
                 format_ipv4(source_be), format_ipv4(owner.source_be));
    return;
  }
  if (owner.source_be != source_be && owner.source_be != 0)
    log().info("character {} now from {} ({} went quiet)", s.character_id, format_ipv4(source_be),
               format_ipv4(owner.source_be));
  owner = {source_be, mono_ns};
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
        handle(batch_->source_be[i], batch_->data(i), batch_->size[i],
               batch_->stamp_ns[i] != 0 ? batch_->stamp_ns[i] : wall, mono);
      }
    }
  }
  const int64_t now = mono_now_ns();
  for (auto& [addr, src] : sources_) src.decoder.expire(now);
  update_health(ctx, now);
  return StepResult::running;
}

void MvnGatewayNode::update_health(Context& ctx, int64_t now) {
  const DecoderCounters c = counters();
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
  const uint64_t source_drops = dropped_source_ + dropped_other_source_ + dropped_too_many_sources_;
  ctx.set_counter("dropped", c.dropped_total() + truncated_ + source_drops);
  ctx.set_counter("dropped_source", dropped_source_);
  ctx.set_counter("dropped_other_source", dropped_other_source_);
  ctx.set_counter("dropped_too_many_sources", dropped_too_many_sources_);
  ctx.set_counter("sources", sources_.size());
  ctx.set_counter("dropped_truncated", truncated_);
  for (size_t i = 0; i < kDropReasonCount; ++i) {
    ctx.set_counter(std::string("dropped_") + to_string(static_cast<DropReason>(i)), c.dropped[i]);
  }

  // Status: stale when no character (of the filter) sent a pose within stale_timeout_s.
  const auto timeout_ns = seconds_to_ns(cfg_.stale_timeout_s);
  size_t live = 0, stale = 0;
  int64_t newest = 0;
  std::string stale_list;
  for (const auto& [id, owner] : owners_) {
    newest = std::max(newest, owner.last_mono_ns);
    if (now - owner.last_mono_ns > timeout_ns) {
      ++stale;
      stale_list += (stale_list.empty() ? "" : ", ") + std::to_string(id);
    } else {
      ++live;
    }
  }
  ctx.set_counter("characters", live);
  const uint64_t drops = c.dropped_total() + truncated_ + source_drops;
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
