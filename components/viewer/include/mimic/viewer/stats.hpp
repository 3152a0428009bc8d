#pragma once
// Viewer statistics and frame checks: pure logic, no DDS, no SDL.
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mimic/video/jpeg.hpp"

namespace mimic::viewer {

struct Summary {
  uint64_t count = 0;
  double min = 0, p50 = 0, p90 = 0, p99 = 0, max = 0, mean = 0;  // in the unit of the samples
};

// Collects samples (e.g. latency in microseconds) and summarises them. Keeps at most `cap`
// samples (then the oldest half is thinned out); a long run is still summarised from all.
class SampleSet {
 public:
  explicit SampleSet(size_t cap = 4'000'000) : cap_(cap) {}
  void add(double v);
  Summary summary() const;
  size_t size() const { return v_.size(); }
  void clear() { v_.clear(); }

 private:
  size_t cap_;
  std::vector<double> v_;
};

// The newest n samples (rolling figures for the overlay and Health).
class Window {
 public:
  explicit Window(size_t n) : n_(n) {}
  void add(double v);
  Summary summary() const;
  void clear() { v_.clear(); }

 private:
  size_t n_;
  std::deque<double> v_;
};

// Events per second over the last `span_ns`.
class RateMeter {
 public:
  explicit RateMeter(int64_t span_ns = 1'000'000'000) : span_ns_(span_ns) {}
  void tick(int64_t now_ns);
  double rate(int64_t now_ns);

 private:
  int64_t span_ns_;
  std::deque<int64_t> t_;
};

enum class FrameFault { none, bad_format, bad_size, corrupt };
const char* to_string(FrameFault f);

struct FrameCheckLimits {
  uint32_t max_width = 8192;
  uint32_t max_height = 8192;
  size_t max_bytes = 64u << 20;
};

struct DecodeResult {
  FrameFault fault = FrameFault::none;
  std::string reason;
  int width = 0, height = 0;
  explicit operator bool() const { return fault == FrameFault::none; }
};

// Checks a CompressedImage's fields and decodes it into `scratch` (RGB, width * 3 bytes per row):
// format must be "jpeg", width/height within limits and equal to the JPEG's own, the data a
// complete, undamaged JPEG. On failure scratch may hold a partial image: decode into a scratch
// buffer and swap it with the last good frame only on success.
DecodeResult decode_frame(const std::string& format, uint32_t width, uint32_t height,
                          std::span<const uint8_t> data, video::JpegDecoder& dec,
                          std::vector<uint8_t>& scratch, const FrameCheckLimits& lim = {});

// Writes text to path atomically (temp file + rename); false on failure.
bool write_file_atomically(const std::string& path, const std::string& text);

}  // namespace mimic::viewer
