#include "mimic/viewer/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace mimic::viewer {
namespace {

Summary summarise(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto pct = [&](double p) {
    const double idx = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<size_t>(std::floor(idx));
    const auto hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
  };
  s.count = v.size();
  s.min = v.front();
  s.max = v.back();
  s.p50 = pct(0.50);
  s.p90 = pct(0.90);
  s.p99 = pct(0.99);
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

}  // namespace

void SampleSet::add(double v) {
  if (v_.size() >= cap_) {
    // Keep every second sample: the distribution stays representative, memory stays bounded.
    size_t j = 0;
    for (size_t i = 0; i < v_.size(); i += 2) v_[j++] = v_[i];
    v_.resize(j);
  }
  v_.push_back(v);
}

Summary SampleSet::summary() const { return summarise(v_); }

void Window::add(double v) {
  v_.push_back(v);
  while (v_.size() > n_) v_.pop_front();
}

Summary Window::summary() const { return summarise(std::vector<double>(v_.begin(), v_.end())); }

void RateMeter::tick(int64_t now_ns) {
  t_.push_back(now_ns);
  while (!t_.empty() && now_ns - t_.front() > span_ns_) t_.pop_front();
}

double RateMeter::rate(int64_t now_ns) {
  while (!t_.empty() && now_ns - t_.front() > span_ns_) t_.pop_front();
  return static_cast<double>(t_.size()) * 1e9 / static_cast<double>(span_ns_);
}

const char* to_string(FrameFault f) {
  switch (f) {
    case FrameFault::none: return "ok";
    case FrameFault::bad_format: return "bad_format";
    case FrameFault::bad_size: return "bad_size";
    case FrameFault::corrupt: return "corrupt";
  }
  return "?";
}

DecodeResult decode_frame(const std::string& format, uint32_t width, uint32_t height,
                          std::span<const uint8_t> data, video::JpegDecoder& dec,
                          std::vector<uint8_t>& scratch, const FrameCheckLimits& lim) {
  DecodeResult r;
  const std::string dims = std::to_string(width) + "x" + std::to_string(height);
  if (format != "jpeg") {
    r.fault = FrameFault::bad_format;
    r.reason = "unsupported format '" + format + "' (expected jpeg)";
    return r;
  }
  if (width == 0 || height == 0 || width > lim.max_width || height > lim.max_height) {
    r.fault = FrameFault::bad_size;
    r.reason = "frame size " + dims + " outside 1.." + std::to_string(lim.max_width) + "x" +
               std::to_string(lim.max_height);
    return r;
  }
  if (data.empty() || data.size() > lim.max_bytes) {
    r.fault = FrameFault::bad_size;
    r.reason = "JPEG data of " + std::to_string(data.size()) + " bytes (" + dims + ")";
    return r;
  }
  auto info = dec.info(data);
  if (!info) {
    r.fault = FrameFault::corrupt;
    r.reason = "corrupt JPEG: " + info.error().message;
    return r;
  }
  if (static_cast<uint32_t>(info->width) != width ||
      static_cast<uint32_t>(info->height) != height) {
    r.fault = FrameFault::bad_size;
    r.reason = "message says " + dims + " but the JPEG is " + std::to_string(info->width) + "x" +
               std::to_string(info->height);
    return r;
  }
  const size_t pitch = static_cast<size_t>(width) * 3;
  scratch.resize(pitch * height);
  auto ok =
      dec.decode(data, scratch.data(), info->width, info->height, pitch, video::PixelOrder::rgb);
  if (!ok) {
    r.fault = FrameFault::corrupt;
    r.reason = ok.error().message;
    return r;
  }
  r.width = info->width;
  r.height = info->height;
  return r;
}

bool write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) return false;
    f << text;
    if (!f.good()) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace mimic::viewer
