// Benchmarks of the video path on one core (docs/video.md): split + resize + encode of one frame
// (the splitter's work per frame), JPEG decode (the viewer's), the marker read. They print
// figures and never assert on time.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "mimic/video/jpeg.hpp"
#include "mimic/video/pattern.hpp"
#include "mimic/video_splitter/stereo.hpp"

namespace {

using namespace mimic;

// A camera-like frame: the test pattern with noise, so JPEG sizes resemble a real scene's more
// than a flat pattern's would.
cv::Mat camera_frame(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  video::draw_test_pattern(m.data, w, h, m.step, {1'700'000'000'000'000'000LL, 1});
  cv::Mat noise(h, w, CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
  cv::add(m, noise, m);
  return m;
}

void split_resize_encode(benchmark::State& state, int src_w, int src_h, int eye_w, int eye_h,
                         int quality, bool predistort) {
  cv::setNumThreads(0);  // one core: everything on this thread
  const cv::Mat src = camera_frame(src_w, src_h);
  video::StereoOptions o;
  o.eye_width = eye_w;
  o.eye_height = eye_h;
  o.predistort = predistort;
  video::StereoComposer composer(o);
  video::JpegEncoder enc;
  cv::Mat stereo;
  std::vector<uint8_t> jpeg;
  size_t bytes = 0;
  for (auto _ : state) {
    composer.compose(src, 1.0, stereo);
    auto r = enc.encode(stereo.data, stereo.cols, stereo.rows, stereo.step, video::PixelOrder::bgr,
                        quality, jpeg);
    bytes = r.value_or(0);
    benchmark::DoNotOptimize(jpeg.data());
  }
  state.counters["jpeg_KB"] = static_cast<double>(bytes) / 1024.0;
  state.counters["out_px"] = static_cast<double>(stereo.cols * stereo.rows);
}

void BM_SplitResizeEncode_720p(benchmark::State& s) {
  split_resize_encode(s, 1280, 720, 640, 720, 80, false);
}
void BM_SplitResizeEncode_720p_q60(benchmark::State& s) {
  split_resize_encode(s, 1280, 720, 640, 720, 60, false);
}
void BM_SplitResizeEncode_720p_predistort(benchmark::State& s) {
  split_resize_encode(s, 1280, 720, 640, 720, 80, true);
}
void BM_SplitResizeEncode_720p_eyes960x1080(benchmark::State& s) {
  split_resize_encode(s, 1280, 720, 960, 1080, 80, false);
}
void BM_SplitResizeEncode_480p(benchmark::State& s) {
  split_resize_encode(s, 640, 480, 640, 720, 80, false);
}
BENCHMARK(BM_SplitResizeEncode_720p)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SplitResizeEncode_720p_q60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SplitResizeEncode_720p_predistort)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SplitResizeEncode_720p_eyes960x1080)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SplitResizeEncode_480p)->Unit(benchmark::kMillisecond);

void BM_SplitResizeOnly_720p(benchmark::State& state) {
  cv::setNumThreads(0);
  const cv::Mat src = camera_frame(1280, 720);
  video::StereoComposer composer(video::StereoOptions{});
  cv::Mat stereo;
  for (auto _ : state) {
    composer.compose(src, 1.0, stereo);
    benchmark::DoNotOptimize(stereo.data);
  }
}
BENCHMARK(BM_SplitResizeOnly_720p)->Unit(benchmark::kMillisecond);

void BM_Decode(benchmark::State& state, int w, int h) {
  const cv::Mat src = camera_frame(w, h);
  video::JpegEncoder enc;
  std::vector<uint8_t> jpeg;
  (void)enc.encode(src.data, w, h, src.step, video::PixelOrder::bgr, 80, jpeg);
  video::JpegDecoder dec;
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  for (auto _ : state) {
    auto r = dec.decode(jpeg, rgb.data(), w, h, static_cast<size_t>(w) * 3, video::PixelOrder::rgb);
    benchmark::DoNotOptimize(r);
  }
  state.counters["jpeg_KB"] = static_cast<double>(jpeg.size()) / 1024.0;
}
void BM_Decode_1280x720(benchmark::State& s) { BM_Decode(s, 1280, 720); }
void BM_Decode_1920x1080(benchmark::State& s) { BM_Decode(s, 1920, 1080); }
BENCHMARK(BM_Decode_1280x720)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Decode_1920x1080)->Unit(benchmark::kMillisecond);

void BM_MarkerDecode_720p(benchmark::State& state) {
  const cv::Mat src = camera_frame(1280, 720);
  const video::ImageRef img{src.data, src.cols, src.rows, src.step, 3, video::ChannelOrder::bgr};
  for (auto _ : state) benchmark::DoNotOptimize(video::decode_marker(img));
}
BENCHMARK(BM_MarkerDecode_720p)->Unit(benchmark::kMicrosecond);

void BM_PatternDraw_720p(benchmark::State& state) {
  cv::Mat m(720, 1280, CV_8UC3);
  uint32_t f = 0;
  for (auto _ : state) {
    video::draw_test_pattern(m.data, 1280, 720, m.step, {1, f++});
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_PatternDraw_720p)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
