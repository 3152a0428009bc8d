#include "node.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "mimic/core/clock.hpp"
#include "mimic/video/pattern.hpp"

namespace mimic::camera_gateway {
namespace {

constexpr const char* kTopic = "robot/camera";
constexpr int64_t kReportPeriodNs = 200'000'000;
constexpr int kDefaultPatternWidth = 640;
constexpr int kDefaultPatternHeight = 480;

void sleep_ns(int64_t ns) {
  if (ns <= 0) return;
  timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  nanosleep(&ts, nullptr);
}

}  // namespace

// ---- DeviceReader ----

DeviceReader::DeviceReader(CaptureRequest req, double reopen_period_s,
                           std::unique_ptr<Capture> first)
    : req_(std::move(req)),
      reopen_period_ns_(seconds_to_ns(reopen_period_s)),
      cap_(std::move(first)) {
  thread_ = std::thread([this] { run(); });  // after every member is initialised
}

DeviceReader::~DeviceReader() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::string DeviceReader::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

bool DeviceReader::take(cv::Mat& out, int64_t& stamp_ns, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return fresh_; });
  if (!fresh_) return false;
  std::swap(out, frame_);
  stamp_ns = stamp_ns_;
  fresh_ = false;
  return true;
}

void DeviceReader::run() {
  cv::Mat f;
  int64_t next_try = 0;
  while (!stop_) {
    if (!cap_) {
      sleep_ns(std::min<int64_t>(reopen_period_ns_, 100'000'000));
      if (mono_now_ns() < next_try) continue;
      next_try = mono_now_ns() + reopen_period_ns_;
      ++reopens_;
      auto c = Capture::open(req_);
      if (!c) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = c.error().message;
        continue;
      }
      cap_ = std::move(*c);
      connected_ = true;
      log().info("camera reopened: {}", cap_->describe());
      continue;
    }
    if (!cap_->read(f)) {
      ++read_errors_;
      connected_ = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = "camera '" + req_.target + "' stopped delivering frames (disconnected?)";
      }
      log().warn("camera '{}': read failed, closing it and retrying every {:g} s", req_.target,
                 static_cast<double>(reopen_period_ns_) / 1e9);
      cap_.reset();
      continue;
    }
    const int64_t stamp = wall_now_ns();  // as the frame leaves the driver
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::swap(frame_, f);
      stamp_ns_ = stamp;
      fresh_ = true;
    }
    cv_.notify_one();
  }
}

// ---- node ----

void CameraGatewayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  msg_.header().frame_id(cfg.frame_id);
  msg_.encoding("bgr8");
  if (cfg.source == "pattern") {
    if (cfg.rate_hz <= 0) throw config::ConfigError("rate_hz: the pattern needs a rate > 0");
    const int w = cfg.width > 0 ? cfg.width : kDefaultPatternWidth;
    const int h = cfg.height > 0 ? cfg.height : kDefaultPatternHeight;
    if (w < 64 || h < 48)
      throw config::ConfigError("width/height: the pattern needs at least 64 x 48 pixels");
    period_ns_ = seconds_to_ns(1.0 / cfg.rate_hz);
    msg_.width(static_cast<uint32_t>(w));
    msg_.height(static_cast<uint32_t>(h));
    msg_.step(static_cast<uint32_t>(w * 3));
    msg_.data().assign(static_cast<size_t>(w) * 3 * static_cast<size_t>(h), 0);
    set_intrinsics(w, h);
    log().info("test pattern {}x{} at {:g} Hz", w, h, cfg.rate_hz);
  } else if (cfg.source == "file") {
    CaptureRequest req{cfg.file.path, true, 0, 0, 0, "any"};
    auto c = Capture::open(req);
    if (!c) throw StartError(c.error().message);
    file_ = std::move(*c);
    const double rate = cfg.rate_hz > 0 ? cfg.rate_hz : (file_->fps() > 0 ? file_->fps() : 30.0);
    period_ns_ = seconds_to_ns(1.0 / rate);
    log().info("playing {} at {:g} Hz{}", file_->describe(), rate,
               cfg.file.loop ? ", looping" : "");
  } else {
    CaptureRequest req{cfg.device.target, false,       cfg.width,
                       cfg.height,        cfg.rate_hz, cfg.device.api};
    auto c = Capture::open(req);
    if (!c) throw StartError(c.error().message);
    log().info("capturing from {}", (*c)->describe());
    device_ = std::make_unique<DeviceReader>(req, cfg.device.reopen_period_s, std::move(*c));
  }
  out_ = ctx.participant().writer<msg::ColorImage>(kTopic, dds::Qos::video());
  report(ctx, true);
}

void CameraGatewayNode::activate(Context& ctx) {
  next_tick_ns_ = mono_now_ns();
  last_frame_mono_ns_ = mono_now_ns();
  if (device_) ctx.set_status(msg::STATUS_STALE, "no frame from the camera yet");
}

StepResult CameraGatewayNode::step(Context& ctx) {
  StepResult r = StepResult::running;
  if (cfg_.source == "pattern") {
    r = step_pattern(ctx);
  } else if (cfg_.source == "file") {
    r = step_file(ctx);
  } else {
    r = step_device(ctx);
  }
  if (cfg_.max_frames > 0 && published_ >= static_cast<uint64_t>(cfg_.max_frames))
    r = StepResult::done;
  report(ctx, r == StepResult::done);
  return r;
}

void CameraGatewayNode::deactivate(Context& ctx) { report(ctx, true); }

bool CameraGatewayNode::wait_tick() {
  const int64_t now = mono_now_ns();
  if (now < next_tick_ns_) {
    sleep_ns(std::min<int64_t>(next_tick_ns_ - now, 50'000'000));
    if (mono_now_ns() < next_tick_ns_) return false;
  }
  next_tick_ns_ += period_ns_;
  if (next_tick_ns_ < mono_now_ns())
    next_tick_ns_ = mono_now_ns() + period_ns_;  // after a stall: no burst
  return true;
}

void CameraGatewayNode::set_intrinsics(int w, int h) {
  if (w == intr_w_ && h == intr_h_) return;
  intr_w_ = w;
  intr_h_ = h;
  PinholeIntrinsics k = intrinsics_from_hfov(w, h, cfg_.fov_deg);
  if (cfg_.fx > 0) k.fx = cfg_.fx;
  k.fy = cfg_.fy > 0 ? cfg_.fy : k.fx;
  if (cfg_.cx > 0) k.cx = cfg_.cx;
  if (cfg_.cy > 0) k.cy = cfg_.cy;
  auto& in = msg_.intrinsics();
  in.width(static_cast<uint32_t>(w));
  in.height(static_cast<uint32_t>(h));
  in.fx(k.fx);
  in.fy(k.fy);
  in.cx(k.cx);
  in.cy(k.cy);
  in.distortion_model("");
  in.distortion().clear();
}

void CameraGatewayNode::publish() {
  out_->write(msg_);
  ++published_;
  last_frame_mono_ns_ = mono_now_ns();
}

void CameraGatewayNode::publish_mat(const cv::Mat& bgr, int64_t stamp_ns) {
  const cv::Mat* src = &bgr;
  if (cfg_.width > 0 && cfg_.height > 0 && (bgr.cols != cfg_.width || bgr.rows != cfg_.height)) {
    cv::resize(bgr, resized_, cv::Size(cfg_.width, cfg_.height), 0, 0, cv::INTER_AREA);
    src = &resized_;
  }
  const int w = src->cols, h = src->rows;
  const size_t row = static_cast<size_t>(w) * 3;
  msg_.width(static_cast<uint32_t>(w));
  msg_.height(static_cast<uint32_t>(h));
  msg_.step(static_cast<uint32_t>(row));
  msg_.data().resize(row * static_cast<size_t>(h));
  for (int y = 0; y < h; ++y)
    std::memcpy(msg_.data().data() + row * static_cast<size_t>(y), src->ptr(y), row);
  set_intrinsics(w, h);
  msg_.header().source_stamp_ns(stamp_ns);
  publish();
}

StepResult CameraGatewayNode::step_pattern(Context& ctx) {
  (void)ctx;
  if (!wait_tick()) return StepResult::running;
  const int64_t stamp = wall_now_ns();
  const int w = static_cast<int>(msg_.width()), h = static_cast<int>(msg_.height());
  video::MarkerPayload p{stamp, static_cast<uint32_t>(published_)};
  video::draw_test_pattern(msg_.data().data(), w, h, msg_.step(), p);
  if (cfg_.pattern_text) {
    cv::Mat m(h, w, CV_8UC3, msg_.data().data(), msg_.step());
    const double scale = h / 480.0;
    const time_t secs = static_cast<time_t>(stamp / 1'000'000'000);
    tm t{};
    gmtime_r(&secs, &t);
    char text[64];
    std::snprintf(text, sizeof text, "#%u %02d:%02d:%02d.%03d", p.frame, t.tm_hour, t.tm_min,
                  t.tm_sec, static_cast<int>((stamp / 1'000'000) % 1000));
    cv::putText(m, text, cv::Point(static_cast<int>(0.27 * w), static_cast<int>(0.22 * h)),
                cv::FONT_HERSHEY_SIMPLEX, 0.8 * scale, cv::Scalar(255, 255, 255),
                std::max(1, static_cast<int>(2 * scale)), cv::LINE_AA);
  }
  msg_.header().source_stamp_ns(stamp);
  publish();
  return StepResult::running;
}

StepResult CameraGatewayNode::step_file(Context& ctx) {
  if (file_ended_) {
    sleep_ns(50'000'000);
    if (ctx.status() != msg::STATUS_STALE)
      ctx.set_status(msg::STATUS_STALE, "end of video file (loop off)");
    return StepResult::running;
  }
  if (!wait_tick()) return StepResult::running;
  if (!file_->read(frame_)) {
    if (!cfg_.file.loop) {
      file_ended_ = true;
      log().info("end of {}", cfg_.file.path);
      return StepResult::running;
    }
    ++file_loops_;
    if (!file_->rewind() || !file_->read(frame_)) {
      ++read_errors_;
      ctx.set_status(msg::STATUS_ERROR,
                     "cannot read video file '" + cfg_.file.path + "' after rewinding");
      return StepResult::running;
    }
  }
  publish_mat(frame_, wall_now_ns());
  if (ctx.status() != msg::STATUS_OK) ctx.set_status(msg::STATUS_OK);
  return StepResult::running;
}

StepResult CameraGatewayNode::step_device(Context& ctx) {
  int64_t stamp = 0;
  if (device_->take(frame_, stamp, 100)) {
    publish_mat(frame_, stamp);
    if (ctx.status() != msg::STATUS_OK) {
      ctx.set_status(msg::STATUS_OK);
      log().info("camera frames flowing");
    }
    return StepResult::running;
  }
  const int64_t silent = mono_now_ns() - last_frame_mono_ns_;
  if (!device_->connected()) {
    if (ctx.status() != msg::STATUS_ERROR) ctx.set_status(msg::STATUS_ERROR, device_->last_error());
  } else if (silent > seconds_to_ns(cfg_.stale_timeout_s) && ctx.status() == msg::STATUS_OK) {
    ctx.set_status(msg::STATUS_STALE, "no frame from camera '" + cfg_.device.target + "' for " +
                                          std::to_string(silent / 1'000'000) + " ms");
    log().warn("camera '{}' delivers no frames", cfg_.device.target);
  }
  return StepResult::running;
}

void CameraGatewayNode::report(Context& ctx, bool force) {
  const int64_t now = mono_now_ns();
  if (!force && now < next_report_ns_) return;
  next_report_ns_ = now + kReportPeriodNs;
  ctx.set_counter("published", published_);
  ctx.set_counter("width", msg_.width());
  ctx.set_counter("height", msg_.height());
  ctx.set_counter("file_loops", file_loops_);
  ctx.set_counter("read_errors", read_errors_ + (device_ ? device_->read_errors() : 0));
  if (device_) ctx.set_counter("reopen_attempts", device_->reopens());
}

}  // namespace mimic::camera_gateway
