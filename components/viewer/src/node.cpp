#include "node.hpp"

#include <spdlog/fmt/fmt.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "mimic/core/clock.hpp"
#include "mimic/video/pattern.hpp"

namespace mimic::viewer {
namespace {

constexpr const char* kTopic = "operator/stereo_view";
constexpr int64_t kReportPeriodNs = 200'000'000;
constexpr int64_t kFaultWindowNs = 1'000'000'000;
constexpr int64_t kRepresentNs =
    100'000'000;  // re-present (overlay, expose) at 10 Hz without frames
constexpr int64_t kOverlayPeriodNs = 250'000'000;

nlohmann::json to_json(const Summary& s, double scale) {
  return {{"count", s.count},      {"min", s.min * scale}, {"p50", s.p50 * scale},
          {"p90", s.p90 * scale},  {"p99", s.p99 * scale}, {"max", s.max * scale},
          {"mean", s.mean * scale}};
}

// The marker box of one eye in fractions of the whole side-by-side image.
video::Box stereo_box(double eye_fraction, bool right) {
  video::Box b = video::marker_box_in_eye(eye_fraction, right);
  const double off = right ? 0.5 : 0.0;
  return {off + b.x0 / 2, off + b.x1 / 2, b.y0, b.y1};
}

}  // namespace

void ViewerNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  limits_.max_width = static_cast<uint32_t>(cfg.max_width);
  limits_.max_height = static_cast<uint32_t>(cfg.max_height);
  overlay_on_ = cfg.overlay;
  if (cfg.display.mode == "window") {
    DisplayOptions o;
    o.fullscreen = cfg.display.fullscreen;
    o.display_index = cfg.display.index;
    o.width = cfg.display.width;
    o.height = cfg.display.height;
    o.x = cfg.display.x;
    o.y = cfg.display.y;
    o.renderer = cfg.display.renderer;
    o.vsync = cfg.display.vsync;
    o.title = "mimic viewer (" + ctx.instance() + ")";
    auto d = Display::open(o);
    if (!d) throw StartError(d.error().message);
    display_ = std::move(*d);
    log().info("{}", display_->describe());
  } else {
    log().info("headless: decoding and measuring only");
  }
  dds::Qos q = dds::Qos::video();
  if (cfg.reliable) {
    q.name = "video_reliable";
    q.reliability = dds::Qos::Reliability::reliable;
  }
  in_ = ctx.participant().reader<msg::CompressedImage>(kTopic, q);
  if (!cfg.presented_topic.empty())
    presented_out_ = ctx.participant().writer<msg::FramePresented>(cfg.presented_topic,
                                                                   dds::Qos::sensor_stream());
  report(ctx, true);
}

void ViewerNode::activate(Context& ctx) {
  start_mono_ns_ = mono_now_ns();
  last_good_mono_ns_ = start_mono_ns_;
  next_stats_ns_ = start_mono_ns_ + seconds_to_ns(cfg_.stats_period_s);
  ctx.set_status(msg::STATUS_STALE, "no frame yet on " + in_->topic());
  update_overlay(true);
  if (display_) display_->present();
}

bool ViewerNode::measuring(int64_t source_stamp_ns) const {
  return measuring_ && source_stamp_ns >= measure_from_wall_ns_;
}

StepResult ViewerNode::step(Context& ctx) {
  if (display_) {
    switch (display_->poll()) {
      case UiEvent::quit: log().info("window closed"); return StepResult::done;
      case UiEvent::toggle_overlay:
        overlay_on_ = !overlay_on_;
        update_overlay(true);
        dirty_ = true;
        break;
      case UiEvent::toggle_fullscreen:
        display_->toggle_fullscreen();
        dirty_ = true;
        break;
      case UiEvent::none: break;
    }
  }
  if (in_->wait(std::chrono::milliseconds(display_ ? 10 : 100))) {
    if (auto m = in_->take_latest()) on_frame(*m, wall_now_ns());
  }
  const int64_t now = mono_now_ns();
  // Start of the measurement window.
  if (!measuring_ && first_frame_wall_ns_ != 0 && now >= measure_from_mono_ns_) {
    measuring_ = true;
    base_received_ = in_->received();
    base_lost_ = in_->gaps();
    log().info("measuring from now{}",
               cfg_.duration_s > 0 ? fmt::format(" for {:g} s", cfg_.duration_s) : "");
  }
  update_status(ctx);
  if (display_) {
    update_overlay(false);
    if (dirty_ || now - last_present_mono_ns_ > kRepresentNs) {
      display_->present();
      last_present_mono_ns_ = now;
      dirty_ = false;
    }
  }
  if (cfg_.stats_period_s > 0 && now >= next_stats_ns_) {
    next_stats_ns_ = now + seconds_to_ns(cfg_.stats_period_s);
    log_stats();
  }
  report(ctx, false);
  if (decoded_ == 0 && cfg_.first_frame_timeout_s > 0 &&
      now - start_mono_ns_ >= seconds_to_ns(cfg_.first_frame_timeout_s)) {
    log().error("no frame within {:g} s on {}: giving up", cfg_.first_frame_timeout_s,
                in_->topic());
    return StepResult::done;
  }
  if (measuring_ && cfg_.duration_s > 0 &&
      now - measure_from_mono_ns_ >= seconds_to_ns(cfg_.duration_s)) {
    log().info("measured {:g} s: done", cfg_.duration_s);
    return StepResult::done;
  }
  return StepResult::running;
}

void ViewerNode::on_frame(const msg::CompressedImage& m, int64_t received_wall_ns) {
  const int64_t t0 = mono_now_ns();
  const auto r = decode_frame(m.format(), m.width(), m.height(),
                              std::span<const uint8_t>(m.data().data(), m.data().size()), decoder_,
                              scratch_, limits_);
  if (!r) {
    switch (r.fault) {
      case FrameFault::corrupt: ++corrupt_; break;
      case FrameFault::bad_size: ++bad_size_; break;
      default: ++bad_format_; break;
    }
    last_fault_ =
        std::string("rejected frame seq ") + std::to_string(m.header().seq()) + ": " + r.reason;
    last_fault_mono_ns_ = t0;
    static RateLimit rl(2.0);
    if (rl.ready()) log().warn("{} (keeping the last good frame)", last_fault_);
    return;
  }
  const int64_t decoded_wall = wall_now_ns();
  const int64_t decoded_mono = mono_now_ns();
  std::swap(frame_, scratch_);
  frame_w_ = r.width;
  frame_h_ = r.height;
  ++decoded_;
  last_good_mono_ns_ = decoded_mono;
  last_frame_mono_ns_ = decoded_mono;
  last_quality_ = m.quality();
  last_bytes_ = m.data().size();
  fps_.tick(decoded_mono);
  if (first_frame_wall_ns_ == 0) {
    first_frame_wall_ns_ = decoded_wall;
    measure_from_wall_ns_ = decoded_wall + seconds_to_ns(cfg_.stats_skip_s);
    measure_from_mono_ns_ = decoded_mono + seconds_to_ns(cfg_.stats_skip_s);
    log().info("first frame {}x{} {} ({} bytes, quality {})", r.width, r.height, m.layout(),
               m.data().size(), m.quality());
  }
  const int64_t src = m.header().source_stamp_ns();
  const bool measure = measuring(src);
  const double lat_us = static_cast<double>(decoded_wall - src) / 1e3;
  recent_latency_us_.add(lat_us);
  if (measure) {
    ++measured_decoded_;
    latency_us_.add(lat_us);
    decode_us_.add(static_cast<double>(decoded_mono - t0) / 1e3);
  }
  const int64_t marker_stamp = cfg_.marker ? decode_marker(m, decoded_wall) : 0;
  int64_t presented_wall = decoded_wall;
  if (display_) {
    display_->set_frame(frame_.data(), frame_w_, frame_h_);
    display_->present();
    presented_wall = wall_now_ns();
    ++presented_;
    last_present_mono_ns_ = mono_now_ns();
    dirty_ = false;
    if (measure) present_latency_us_.add(static_cast<double>(presented_wall - src) / 1e3);
  }
  if (presented_out_) {
    msg::FramePresented p;
    p.header().source_stamp_ns(src);
    p.header().frame_id(m.header().frame_id());
    p.frame_publish_stamp_ns(m.header().publish_stamp_ns());
    p.frame_seq(m.header().seq());
    p.received_ns(received_wall_ns);
    p.decoded_ns(decoded_wall);
    p.presented_ns(presented_wall);
    p.marker_stamp_ns(marker_stamp);
    p.on_screen(display_ != nullptr);
    presented_out_->write(p);
  }
}

int64_t ViewerNode::decode_marker(const msg::CompressedImage& m, int64_t decoded_wall_ns) {
  video::ImageRef img{
      frame_.data(),           frame_w_, frame_h_, static_cast<size_t>(frame_w_) * 3, 3,
      video::ChannelOrder::rgb};
  std::optional<video::MarkerPayload> p;
  if (m.layout() == "side_by_side") {
    p = video::decode_marker(img, stereo_box(cfg_.eye_fraction, false));
    const auto right = video::decode_marker(img, stereo_box(cfg_.eye_fraction, true));
    if (p && right && !(*p == *right)) ++marker_eye_mismatch_;
    if (!p) p = right;
  } else {
    p = video::decode_marker(img);
  }
  if (!p) {
    ++marker_failed_;
    return 0;
  }
  ++marker_ok_;
  if (p->stamp_ns != m.header().source_stamp_ns())
    ++marker_mismatch_;  // e.g. not the pattern's own stamp
  const double lat_us = static_cast<double>(decoded_wall_ns - p->stamp_ns) / 1e3;
  recent_marker_us_.add(lat_us);
  if (!measuring(p->stamp_ns)) return p->stamp_ns;
  marker_latency_us_.add(lat_us);
  if (!marker_first_) marker_first_ = p->frame;
  if (!marker_prev_ || *marker_prev_ != p->frame) ++marker_distinct_;
  marker_prev_ = p->frame;
  marker_last_ = std::max(marker_last_.value_or(p->frame), p->frame);
  return p->stamp_ns;
}

void ViewerNode::update_status(Context& ctx) {
  const int64_t now = mono_now_ns();
  const int64_t silent = now - last_good_mono_ns_;
  const bool stale = silent > seconds_to_ns(cfg_.stale_timeout_s);
  const bool was_stale = stale_;
  // stale_ first: the overlay drawn on a transition must already show (or drop) the banner.
  stale_ = stale || decoded_ == 0;
  if (stale && !was_stale) {
    ++stale_events_;
    log().warn("stream stale: no good frame for {:g} s on {} (showing the last good frame)",
               cfg_.stale_timeout_s, in_->topic());
    update_overlay(true);
    dirty_ = true;
  } else if (!stale && was_stale && decoded_ > 0) {
    if (stale_events_ > 0) log().info("stream fresh again");
    update_overlay(true);
    dirty_ = true;
  }
  uint8_t status = msg::STATUS_OK;
  std::string why;
  const bool recent_fault = last_fault_mono_ns_ != 0 && now - last_fault_mono_ns_ < kFaultWindowNs;
  if (stale_) {
    status = msg::STATUS_STALE;
    why = decoded_ == 0
              ? "stream stale: no frame yet on " + in_->topic()
              : fmt::format(
                    "stream stale: no good frame for {:.1f} s on {} (showing the last good frame)",
                    static_cast<double>(silent) / 1e9, in_->topic());
    if (recent_fault) why += "; " + last_fault_;
  } else if (recent_fault) {
    status = msg::STATUS_DEGRADED;
    why = last_fault_ + " (showing the last good frame)";
  }
  if (status != ctx.status()) report(ctx, true);
  if (status != ctx.status() || (status != msg::STATUS_OK && now >= next_report_ns_))
    ctx.set_status(status, why);
}

void ViewerNode::update_overlay(bool force) {
  if (!display_) return;
  const int64_t now = mono_now_ns();
  if (!force && now < next_overlay_ns_) return;
  next_overlay_ns_ = now + kOverlayPeriodNs;
  std::vector<std::string> lines;
  if (stale_) {
    lines.push_back(decoded_ == 0
                        ? "STREAM STALE: waiting for the first frame"
                        : fmt::format("STREAM STALE: no frame for {:.1f} s",
                                      static_cast<double>(now - last_good_mono_ns_) / 1e9));
  }
  if (overlay_on_) {
    const Summary l = recent_latency_us_.summary();
    const Summary mk = recent_marker_us_.summary();
    std::string lat = fmt::format("latency {:.1f} ms (p99 {:.1f})", l.p50 / 1e3, l.p99 / 1e3);
    if (mk.count > 0) lat += fmt::format("  pixels {:.1f} ms", mk.p50 / 1e3);
    lines.push_back(lat);
    const uint64_t rx = in_->received(), lost = in_->gaps();
    const double loss =
        rx + lost > 0 ? 100.0 * static_cast<double>(lost) / static_cast<double>(rx + lost) : 0.0;
    lines.push_back(fmt::format("{:.1f} fps  {}x{} q{} {:.0f} KB  lost {:.1f} %", fps_.rate(now),
                                frame_w_, frame_h_, last_quality_,
                                static_cast<double>(last_bytes_) / 1024.0, loss));
    if (corrupt_ + bad_size_ + bad_format_ > 0) {
      lines.push_back(fmt::format("rejected: {} corrupt, {} bad size, {} bad format", corrupt_,
                                  bad_size_, bad_format_));
    }
  }
  display_->set_overlay(lines, stale_);
}

void ViewerNode::log_stats() {
  const int64_t now = mono_now_ns();
  const Summary l = recent_latency_us_.summary();
  const Summary mk = recent_marker_us_.summary();
  log().info(
      "{:.1f} fps, latency p50 {:.1f} p99 {:.1f} ms (marker p50 {:.1f} ms, {} ok / {} failed), "
      "received {} lost {} "
      "corrupt {} bad_size {}{}",
      fps_.rate(now), l.p50 / 1e3, l.p99 / 1e3, mk.p50 / 1e3, marker_ok_, marker_failed_,
      in_->received(), in_->gaps(), corrupt_, bad_size_, stale_ ? ", STALE" : "");
}

std::string ViewerNode::stats_json() const {
  nlohmann::json j;
  const uint64_t rx = in_->received() - base_received_, lost = in_->gaps() - base_lost_;
  const double dur =
      measuring_ ? static_cast<double>(last_frame_mono_ns_ - measure_from_mono_ns_) / 1e9 : 0.0;
  j["node"] = "viewer";
  j["measured"] = measuring_;
  j["duration_s"] = std::max(0.0, dur);
  j["skip_s"] = cfg_.stats_skip_s;
  j["frames_received"] = rx;
  j["frames_lost"] = lost;
  j["delivered_fraction"] =
      rx + lost > 0 ? static_cast<double>(rx) / static_cast<double>(rx + lost) : 0.0;
  j["frames_decoded"] = measured_decoded_;
  j["fps"] = dur > 0 ? static_cast<double>(measured_decoded_) / dur : 0.0;
  j["latency_ms"] = to_json(latency_us_.summary(), 1e-3);
  j["decode_ms"] = to_json(decode_us_.summary(), 1e-3);
  if (display_) j["present_latency_ms"] = to_json(present_latency_us_.summary(), 1e-3);
  nlohmann::json mk;
  mk["decoded"] = marker_ok_;
  mk["failed"] = marker_failed_;
  mk["stamp_mismatch"] = marker_mismatch_;
  mk["eye_mismatch"] = marker_eye_mismatch_;
  mk["distinct_frames"] = marker_distinct_;
  if (marker_first_ && marker_last_) {
    const uint64_t span = static_cast<uint64_t>(*marker_last_ - *marker_first_) + 1;
    mk["first_frame"] = *marker_first_;
    mk["last_frame"] = *marker_last_;
    mk["camera_frames"] = span;
    mk["delivered_fraction"] = static_cast<double>(marker_distinct_) / static_cast<double>(span);
  }
  mk["latency_ms"] = to_json(marker_latency_us_.summary(), 1e-3);
  j["marker"] = mk;
  j["totals"] = {{"received", in_->received()},   {"lost", in_->gaps()},
                 {"decoded", decoded_},           {"corrupt", corrupt_},
                 {"bad_size", bad_size_},         {"bad_format", bad_format_},
                 {"stale_events", stale_events_}, {"presented", presented_}};
  j["last_frame"] = {{"width", frame_w_},
                     {"height", frame_h_},
                     {"quality", last_quality_},
                     {"jpeg_bytes", last_bytes_}};
  j["stale_at_exit"] = stale_;
  return j.dump(2) + "\n";
}

void ViewerNode::deactivate(Context& ctx) {
  report(ctx, true);
  log_stats();
  if (!cfg_.stats_file.empty()) {
    if (write_file_atomically(cfg_.stats_file, stats_json())) {
      log().info("statistics written to {}", cfg_.stats_file);
    } else {
      log().error("cannot write statistics to {}", cfg_.stats_file);
    }
  }
  display_.reset();
}

void ViewerNode::report(Context& ctx, bool force) {
  const int64_t now = mono_now_ns();
  if (!force && now < next_report_ns_) return;
  next_report_ns_ = now + kReportPeriodNs;
  ctx.set_counter("frames_received", in_ ? in_->received() : 0);
  ctx.set_counter("frames_lost", in_ ? in_->gaps() : 0);
  ctx.set_counter("frames_out_of_order", in_ ? in_->out_of_order() : 0);
  ctx.set_counter("frames_decoded", decoded_);
  ctx.set_counter("frames_presented", presented_);
  ctx.set_counter("frames_corrupt", corrupt_);
  ctx.set_counter("frames_bad_size", bad_size_);
  ctx.set_counter("frames_bad_format", bad_format_);
  ctx.set_counter("stale_events", stale_events_);
  ctx.set_counter("marker_decoded", marker_ok_);
  ctx.set_counter("marker_failed", marker_failed_);
  ctx.set_counter("width", static_cast<uint64_t>(frame_w_));
  ctx.set_counter("height", static_cast<uint64_t>(frame_h_));
  const Summary l = recent_latency_us_.summary();
  ctx.set_counter("latency_p50_us", static_cast<uint64_t>(std::max(0.0, l.p50)));
  ctx.set_counter("latency_p99_us", static_cast<uint64_t>(std::max(0.0, l.p99)));
  const Summary mk = recent_marker_us_.summary();
  ctx.set_counter("marker_latency_p50_us", static_cast<uint64_t>(std::max(0.0, mk.p50)));
  ctx.set_counter("fps_milli", static_cast<uint64_t>(fps_.rate(now) * 1000));
  ctx.set_counter("overlay", overlay_on_ ? 1 : 0);
}

}  // namespace mimic::viewer
