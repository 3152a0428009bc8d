#include "node.hpp"

#include <spdlog/fmt/fmt.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "mimic/core/clock.hpp"
#include "mimic/video/image_check.hpp"

namespace mimic::video_splitter {
namespace {

constexpr const char* kInTopic = "robot/camera";
constexpr const char* kOutTopic = "operator/stereo_view";
constexpr const char* kHealthTopic = "mimic/health";
constexpr int64_t kReportPeriodNs = 200'000'000;
constexpr int64_t kFaultWindowNs = 1'000'000'000;  // a rejected frame degrades the status for 1 s

int interpolation_flag(const std::string& s) {
  if (s == "nearest") return cv::INTER_NEAREST;
  if (s == "area") return cv::INTER_AREA;
  if (s == "cubic") return cv::INTER_CUBIC;
  return cv::INTER_LINEAR;
}

uint64_t counter(const msg::Health& h, const std::string& name, bool& found) {
  for (const auto& c : h.counters()) {
    if (c.name() == name) {
      found = true;
      return c.value();
    }
  }
  found = false;
  return 0;
}

}  // namespace

void VideoSplitterNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  cv::setNumThreads(cfg.threads <= 1 ? 0
                                     : cfg.threads);  // 0: OpenCV runs everything on this thread
  video::StereoOptions so;
  so.eye_width = cfg.eye_width;
  so.eye_height = cfg.eye_height;
  so.eye_fraction = cfg.eye_fraction;
  so.side_by_side = cfg.layout == "side_by_side";
  so.predistort = cfg.predistortion.enabled;
  so.k1 = cfg.predistortion.k1;
  so.k2 = cfg.predistortion.k2;
  so.interpolation = interpolation_flag(cfg.interpolation);
  if (auto ok = video::validate(so); !ok) throw config::ConfigError(ok.error().message);
  if (cfg.adaptive.loss_low > cfg.adaptive.loss_high) {
    throw config::ConfigError("adaptive.loss_low: must not exceed adaptive.loss_high");
  }
  if (cfg.adaptive.min_quality > cfg.jpeg.quality && cfg.adaptive.enabled) {
    log().warn("adaptive.min_quality {} > jpeg.quality {}: quality is not adapted",
               cfg.adaptive.min_quality, cfg.jpeg.quality);
  }
  composer_.emplace(so);

  video::AdaptiveOptions ao;
  ao.enabled = cfg.adaptive.enabled;
  ao.loss_high = cfg.adaptive.loss_high;
  ao.loss_low = cfg.adaptive.loss_low;
  ao.recover_s = cfg.adaptive.recover_s;
  ao.hold_s = cfg.adaptive.hold_s;
  ao.min_quality = cfg.adaptive.min_quality;
  ao.quality_step = cfg.adaptive.quality_step;
  ao.min_scale = cfg.adaptive.min_scale;
  ao.scale_step = cfg.adaptive.scale_step;
  ao.max_rate_divisor = cfg.adaptive.max_rate_divisor;
  ao.retry_s = cfg.adaptive.retry_s;
  ao.min_frames = cfg.adaptive.min_frames;
  adapt_.emplace(ao, cfg.jpeg.quality);

  min_period_ns_ = cfg.max_rate_hz > 0 ? seconds_to_ns(1.0 / cfg.max_rate_hz) : 0;
  out_msg_.format("jpeg");
  out_msg_.layout(cfg.layout);

  in_ = ctx.participant().reader<msg::ColorImage>(kInTopic, dds::Qos::video());
  dds::Qos out_qos = dds::Qos::video();
  if (cfg.reliable) {
    out_qos.name = "video_reliable";
    out_qos.reliability = dds::Qos::Reliability::reliable;
  }
  if (cfg.output_max_message_bytes > 0 &&
      cfg.output_max_message_bytes != ctx.participant().config().max_message_bytes) {
    if (cfg.output_max_message_bytes < 1024)
      throw config::ConfigError("output_max_message_bytes: 0 or 1024..65500");
    // Fast DDS receives no datagram larger than its own max_message_bytes: the camera hop and the
    // operator link each get the size their peers use.
    dds::DdsConfig oc = ctx.participant().config();
    oc.max_message_bytes = cfg.output_max_message_bytes;
    // under DDS-Security the second participant is the same identity as the first
    if (oc.security.identity.empty()) oc.security.identity = ctx.instance();
    auto p = dds::Participant::create(oc, ctx.instance() + "_stereo");
    if (!p) throw StartError("DDS (output participant): " + p.error().message);
    out_participant_ = *p;
    out_ = out_participant_->writer<msg::CompressedImage>(kOutTopic, out_qos);
    log().info("publishing {} with DDS messages of at most {} bytes", out_->topic(),
               cfg.output_max_message_bytes);
  } else {
    out_ = ctx.participant().writer<msg::CompressedImage>(kOutTopic, out_qos);
  }
  if (cfg.adaptive.enabled) {
    // Deep enough that the viewers' reports are not overwritten by other nodes' health.
    dds::Qos hq{"health_monitor", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_,
                64};
    health_in_ = ctx.participant().reader<msg::Health>(kHealthTopic, hq);
  }
  const cv::Size o = composer_->output_size(1.0);
  log().info("{} {}x{} (eyes {}x{}, {:.0f} % of the frame each), JPEG q{}{}{}", cfg.layout, o.width,
             o.height, cfg.eye_width, cfg.eye_height, cfg.eye_fraction * 100, cfg.jpeg.quality,
             cfg.predistortion.enabled ? ", barrel pre-distortion" : "",
             cfg.reliable ? ", reliable" : "");
  report(ctx, true);
}

void VideoSplitterNode::activate(Context& ctx) {
  last_input_mono_ns_ = mono_now_ns();
  ctx.set_status(msg::STATUS_STALE, "no camera frame yet on " + in_->topic());
}

StepResult VideoSplitterNode::step(Context& ctx) {
  if (in_->wait(std::chrono::milliseconds(100))) {
    if (auto m = in_->take_latest()) process(*m, ctx);  // newest wins: anything older is dropped
  }
  read_viewer_health();
  update_status(ctx);
  report(ctx, false);
  return StepResult::running;
}

void VideoSplitterNode::deactivate(Context& ctx) {
  report(ctx, true);
  out_.reset();
  out_participant_.reset();
}

void VideoSplitterNode::process(const msg::ColorImage& in, Context& ctx) {
  (void)ctx;
  ++frames_in_;
  const int64_t t0 = mono_now_ns();
  const auto check =
      video::check_raw_image(in.width(), in.height(), in.step(), in.encoding(), in.data().size());
  if (!check) {
    (check.fault == video::ImageFault::bad_size ? bad_size_ : bad_encoding_)++;
    last_fault_ = "rejected camera frame: " + check.reason;
    last_fault_mono_ns_ = t0;
    static RateLimit rl(2.0);
    if (rl.ready()) log().warn("{}", last_fault_);
    return;
  }
  last_input_mono_ns_ = t0;
  if (stale_) {
    stale_ = false;
    log().info("camera frames {}x{} {} flowing", in.width(), in.height(), in.encoding());
  }

  const video::StreamSetting s = adapt_->current();
  if (s.rate_divisor > 1 && frames_in_ % static_cast<uint64_t>(s.rate_divisor) != 0) {
    ++skipped_adaptive_;
    return;
  }
  if (min_period_ns_ > 0 && last_publish_mono_ns_ != 0 &&
      t0 - last_publish_mono_ns_ < min_period_ns_ * 9 / 10) {
    ++skipped_rate_;
    return;
  }

  const int type = check.channels == 3 ? CV_8UC3 : CV_8UC1;
  const cv::Mat src(static_cast<int>(in.height()), static_cast<int>(in.width()), type,
                    const_cast<uint8_t*>(in.data().data()), in.step());
  composer_->compose(src, s.scale, stereo_);
  const video::PixelOrder order =
      check.channels == 1 ? video::PixelOrder::gray
                          : (check.rgb ? video::PixelOrder::rgb : video::PixelOrder::bgr);
  auto size = encoder_.encode(stereo_.data, stereo_.cols, stereo_.rows, stereo_.step, order,
                              s.quality, out_msg_.data(), cfg_.jpeg.fast_dct);
  if (!size) {
    ++encode_errors_;
    last_fault_ = size.error().message;
    last_fault_mono_ns_ = t0;
    static RateLimit rl(2.0);
    if (rl.ready()) log().error("{}", last_fault_);
    return;
  }
  out_msg_.header().source_stamp_ns(in.header().source_stamp_ns());  // capture time, unchanged
  out_msg_.header().frame_id(in.header().frame_id());
  out_msg_.width(static_cast<uint32_t>(stereo_.cols));
  out_msg_.height(static_cast<uint32_t>(stereo_.rows));
  out_msg_.quality(static_cast<uint32_t>(s.quality));
  out_->write(out_msg_);
  ++frames_out_;
  last_publish_mono_ns_ = t0;
  last_jpeg_bytes_ = *size;
  last_process_us_ = static_cast<uint64_t>((mono_now_ns() - t0) / 1000);
  process_us_sum_ += static_cast<double>(last_process_us_);
}

void VideoSplitterNode::read_viewer_health() {
  if (!health_in_) return;
  const int64_t now = mono_now_ns();
  msg::Health h;
  while (health_in_->take_next(h)) {
    if (h.node_name() != cfg_.adaptive.viewer_node || h.state() != msg::LIFECYCLE_ACTIVE) continue;
    bool has_rx = false, has_lost = false;
    const uint64_t rx = counter(h, "frames_received", has_rx);
    const uint64_t lost = counter(h, "frames_lost", has_lost);
    if (!has_rx || !has_lost) continue;
    adapt_->on_report(h.instance() + "/" + h.host() + "/" + std::to_string(h.pid()), rx, lost, now);
  }
  adapt_->expire(now);
  if (adapt_->level() != last_level_) {
    const auto& s = adapt_->current();
    const cv::Size e = composer_->eye_size(s.scale);
    const bool down = adapt_->level() > last_level_;
    const bool undone = adapt_->steps_undone() != last_undone_;
    log().warn(
        "viewer loss {:.1f} %: {} to quality {}, eyes {}x{}, every {} frame(s)",
        adapt_->last_loss() * 100,
        down ? "stepping down" : (undone ? "undoing a step that did not help" : "stepping up"),
        s.quality, e.width, e.height, s.rate_divisor);
    last_undone_ = adapt_->steps_undone();
    last_level_ = adapt_->level();
  }
}

void VideoSplitterNode::update_status(Context& ctx) {
  const int64_t now = mono_now_ns();
  const bool stale = now - last_input_mono_ns_ > seconds_to_ns(cfg_.stale_timeout_s);
  if (stale && !stale_) {
    stale_ = true;
    ++stale_events_;
    log().warn("no camera frame for {:g} s on {}", cfg_.stale_timeout_s, in_->topic());
  }
  uint8_t status = msg::STATUS_OK;
  std::string why;
  if (stale_) {
    status = msg::STATUS_STALE;
    why = frames_in_ == 0 ? "no camera frame yet on " + in_->topic()
                          : fmt::format("no valid camera frame for {:g} s on {}",
                                        cfg_.stale_timeout_s, in_->topic());
    if (last_fault_mono_ns_ != 0 && now - last_fault_mono_ns_ < kFaultWindowNs)
      why += " (" + last_fault_ + ")";
  } else if (last_fault_mono_ns_ != 0 && now - last_fault_mono_ns_ < kFaultWindowNs) {
    status = msg::STATUS_DEGRADED;
    why = last_fault_;
  } else if (adapt_->level() > 0) {
    status = msg::STATUS_DEGRADED;
    const auto& s = adapt_->current();
    const cv::Size e = composer_->eye_size(s.scale);
    why = fmt::format("adapted to viewer loss {:.1f} %: quality {}, eyes {}x{}, every {} frame(s)",
                      adapt_->last_loss() * 100, s.quality, e.width, e.height, s.rate_divisor);
  }
  if (status != ctx.status()) report(ctx, true);
  ctx.set_status(status, why);
}

void VideoSplitterNode::report(Context& ctx, bool force) {
  const int64_t now = mono_now_ns();
  if (!force && now < next_report_ns_) return;
  next_report_ns_ = now + kReportPeriodNs;
  ctx.set_counter("frames_in", frames_in_);
  ctx.set_counter("frames_out", frames_out_);
  ctx.set_counter("input_gaps", in_ ? in_->gaps() : 0);
  ctx.set_counter("skipped_rate", skipped_rate_);
  ctx.set_counter("skipped_adaptive", skipped_adaptive_);
  ctx.set_counter("bad_size", bad_size_);
  ctx.set_counter("bad_encoding", bad_encoding_);
  ctx.set_counter("encode_errors", encode_errors_);
  ctx.set_counter("stale_events", stale_events_);
  ctx.set_counter("jpeg_bytes", last_jpeg_bytes_);
  ctx.set_counter("process_us", last_process_us_);
  ctx.set_counter("process_us_avg",
                  frames_out_ > 0
                      ? static_cast<uint64_t>(process_us_sum_ / static_cast<double>(frames_out_))
                      : 0);
  if (adapt_ && composer_) {
    const auto& s = adapt_->current();
    const cv::Size e = composer_->eye_size(s.scale);
    ctx.set_counter("quality", static_cast<uint64_t>(s.quality));
    ctx.set_counter("eye_width", static_cast<uint64_t>(e.width));
    ctx.set_counter("eye_height", static_cast<uint64_t>(e.height));
    ctx.set_counter("rate_divisor", static_cast<uint64_t>(s.rate_divisor));
    ctx.set_counter("adapt_level", static_cast<uint64_t>(adapt_->level()));
    ctx.set_counter("adapt_steps_down", adapt_->steps_down());
    ctx.set_counter("adapt_steps_up", adapt_->steps_up());
    ctx.set_counter("adapt_steps_undone", adapt_->steps_undone());
    ctx.set_counter("viewer_loss_permille",
                    static_cast<uint64_t>(std::lround(adapt_->last_loss() * 1000)));
  }
}

}  // namespace mimic::video_splitter
