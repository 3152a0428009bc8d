// Unit tests of the video path's logic (no DDS, no processes): the time-stamped test pattern and
// its marker, the stereo split of seed 002 (left eye = left 80 %, right eye = right 80 %), lens
// pre-distortion, JPEG encode/decode, input checks, the adaptation ladder, the viewer's frame
// checks and statistics, and the XWD screenshot reader the Xvfb test uses.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "mimic/video/image_check.hpp"
#include "mimic/video/jpeg.hpp"
#include "mimic/video/pattern.hpp"
#include "mimic/video_splitter/adaptive.hpp"
#include "mimic/video_splitter/stereo.hpp"
#include "mimic/viewer/stats.hpp"
#include "xwd.hpp"

namespace mimic {
namespace {

using video::MarkerPayload;

cv::Mat pattern(int w, int h, MarkerPayload p) {
  cv::Mat m(h, w, CV_8UC3);
  video::draw_test_pattern(m.data, w, h, m.step, p);
  return m;
}

video::ImageRef ref(const cv::Mat& m, video::ChannelOrder o = video::ChannelOrder::bgr) {
  return {m.data, m.cols, m.rows, m.step, m.channels(), o};
}

// The marker box of one eye in fractions of a side-by-side image (as the viewer computes it).
video::Box stereo_box(double f, bool right) {
  auto b = video::marker_box_in_eye(f, right);
  const double off = right ? 0.5 : 0.0;
  return {off + b.x0 / 2, off + b.x1 / 2, b.y0, b.y1};
}

std::vector<uint8_t> jpeg_of(const cv::Mat& bgr, int q) {
  video::JpegEncoder enc;
  std::vector<uint8_t> out;
  auto r = enc.encode(bgr.data, bgr.cols, bgr.rows, bgr.step, video::PixelOrder::bgr, q, out);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
  return out;
}

// ---- pattern and marker ----

TEST(PatternTest, MarkerRoundTripsAtSeveralSizes) {
  for (auto [w, h] : {std::pair{640, 480}, {1280, 720}, {320, 240}, {64, 48}}) {
    const MarkerPayload p{1'765'432'109'876'543'210LL, 123456u};
    const cv::Mat m = pattern(w, h, p);
    const auto got = video::decode_marker(ref(m));
    ASSERT_TRUE(got.has_value()) << w << "x" << h;
    EXPECT_EQ(*got, p);
  }
}

TEST(PatternTest, ZonesHaveTheirColours) {
  const cv::Mat m = pattern(640, 480, {1, 2});
  auto px = [&](double fx, double fy) {
    return m.at<cv::Vec3b>(static_cast<int>(fy * 480), static_cast<int>(fx * 640));
  };
  EXPECT_EQ(px(0.1, 0.5), cv::Vec3b(video::kLeftColor.b, video::kLeftColor.g, video::kLeftColor.r));
  EXPECT_EQ(px(0.9, 0.5),
            cv::Vec3b(video::kRightColor.b, video::kRightColor.g, video::kRightColor.r));
  EXPECT_EQ(px(0.5, 0.05),
            cv::Vec3b(video::kMiddleColor.b, video::kMiddleColor.g, video::kMiddleColor.r));
}

TEST(PatternTest, DamagedOrMissingMarkerIsNotDecoded) {
  cv::Mat m = pattern(640, 480, {42, 7});
  // Invert one cell: the CRC no longer matches.
  const int x0 = static_cast<int>(0.25 * 640), y0 = static_cast<int>(0.30 * 480);
  cv::Mat cell = m(cv::Rect(x0, y0, 20, 27));
  cv::bitwise_not(cell, cell);
  EXPECT_FALSE(video::decode_marker(ref(m)).has_value());
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_FALSE(video::decode_marker(ref(grey)).has_value());
  const cv::Mat black(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(video::decode_marker(ref(black)).has_value());
  const cv::Mat tiny(8, 8, CV_8UC3, cv::Scalar(255, 255, 255));
  EXPECT_FALSE(video::decode_marker(ref(tiny)).has_value());
  EXPECT_FALSE(video::decode_marker(video::ImageRef{}).has_value());
}

TEST(PatternTest, MarkerLiesInsideBothEyes) {
  const auto l = video::marker_box_in_eye(0.8, false), r = video::marker_box_in_eye(0.8, true);
  EXPECT_NEAR(l.x0, 0.3125, 1e-12);
  EXPECT_NEAR(l.x1, 0.9375, 1e-12);
  EXPECT_NEAR(r.x0, 0.0625, 1e-12);
  EXPECT_NEAR(r.x1, 0.6875, 1e-12);
}

TEST(PatternTest, Crc16MatchesTheCcittFalseCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(video::crc16(reinterpret_cast<const uint8_t*>(s), 9), 0x29B1);
}

// ---- stereo split ----

// A frame whose pixel (x, y) stores x in two channels, so the column an eye shows can be read back.
cv::Mat column_coded(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x)
      m.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uint8_t>(x & 0xff), static_cast<uint8_t>(x >> 8), 0);
  }
  return m;
}
int column_at(const cv::Mat& m, int x, int y) {
  const auto v = m.at<cv::Vec3b>(y, x);
  return v[0] + 256 * v[1];
}

TEST(StereoTest, LeftEyeShowsTheLeft80PercentAndRightEyeTheRight80Percent) {
  const int w = 320, h = 40;
  video::StereoOptions o;
  o.eye_width = 256;  // 80 % of 320: one source pixel per eye pixel
  o.eye_height = h;
  o.interpolation = cv::INTER_NEAREST;
  video::StereoComposer sut(o);
  cv::Mat out;
  sut.compose(column_coded(w, h), 1.0, out);
  ASSERT_EQ(out.cols, 512);
  ASSERT_EQ(out.rows, h);
  for (int x = 0; x < 256; ++x) {
    EXPECT_EQ(column_at(out, x, h / 2), x) << "left eye column " << x;
    EXPECT_EQ(column_at(out, 256 + x, h / 2), 64 + x) << "right eye column " << x;
  }
}

TEST(StereoTest, EyeRectanglesAndOutputSizes) {
  video::StereoOptions o;
  video::StereoComposer sut(o);
  EXPECT_EQ(sut.eye_source_rect({1280, 720}, false), cv::Rect(0, 0, 1024, 720));
  EXPECT_EQ(sut.eye_source_rect({1280, 720}, true), cv::Rect(256, 0, 1024, 720));
  EXPECT_EQ(sut.output_size(1.0), cv::Size(1280, 720));
  EXPECT_EQ(sut.output_size(0.5), cv::Size(640, 360));
  EXPECT_EQ(sut.output_size(0.75), cv::Size(960, 540));
  EXPECT_EQ(sut.output_size(0.001), cv::Size(32, 16));  // never below 16 per eye
  o.side_by_side = false;
  video::StereoComposer mono(o);
  EXPECT_EQ(mono.output_size(1.0), cv::Size(640, 720));
  cv::Mat out;
  mono.compose(column_coded(320, 40), 1.0, out);
  EXPECT_EQ(out.size(), cv::Size(640, 720));
}

TEST(StereoTest, ResizesEachEyeToTheConfiguredSizeKeepingItsContent) {
  const cv::Mat src = pattern(1280, 720, {99, 5});
  video::StereoOptions o;  // eyes 640x720 from 1024x720 crops
  video::StereoComposer sut(o);
  cv::Mat out;
  sut.compose(src, 1.0, out);
  ASSERT_EQ(out.size(), cv::Size(1280, 720));
  for (bool right : {false, true}) {
    const auto got = video::decode_marker(ref(out), stereo_box(0.8, right));
    ASSERT_TRUE(got.has_value()) << (right ? "right" : "left");
    EXPECT_EQ(got->frame, 5u);
  }
  // Left eye: red at its left quarter; right eye: blue at its right quarter.
  EXPECT_GT(out.at<cv::Vec3b>(700, 40)[2], 200);
  EXPECT_LT(out.at<cv::Vec3b>(700, 40)[0], 80);
  EXPECT_GT(out.at<cv::Vec3b>(700, 1240)[0], 200);
  EXPECT_LT(out.at<cv::Vec3b>(700, 1240)[2], 80);
}

TEST(StereoTest, PredistortionWithZeroCoefficientsIsAPlainResize) {
  const cv::Mat src = pattern(640, 480, {1, 1});
  video::StereoOptions a;
  a.eye_width = 320;
  a.eye_height = 360;
  video::StereoOptions b = a;
  b.predistort = true;
  b.k1 = 0;
  b.k2 = 0;
  cv::Mat oa, ob, diff;
  video::StereoComposer(a).compose(src, 1.0, oa);
  video::StereoComposer(b).compose(src, 1.0, ob);
  cv::absdiff(oa, ob, diff);
  const cv::Scalar mean = cv::mean(diff);
  EXPECT_LT(mean[0] + mean[1] + mean[2], 6.0);
}

TEST(StereoTest, BarrelPredistortionKeepsTheCentreAndBlanksTheCorners) {
  cv::Mat src(480, 640, CV_8UC3, cv::Scalar(200, 200, 200));
  video::StereoOptions o;
  o.eye_width = 320;
  o.eye_height = 360;
  o.predistort = true;
  o.k1 = 0.22;
  o.k2 = 0.24;
  video::StereoComposer sut(o);
  cv::Mat out;
  sut.compose(src, 1.0, out);
  ASSERT_EQ(out.size(), cv::Size(640, 360));
  EXPECT_EQ(out.at<cv::Vec3b>(180, 160), cv::Vec3b(200, 200, 200));  // left eye centre
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));  // corner samples outside the frame
  EXPECT_EQ(out.at<cv::Vec3b>(359, 639), cv::Vec3b(0, 0, 0));
  // Changing the frame size rebuilds the maps (no stale table).
  cv::Mat src2(720, 1280, CV_8UC3, cv::Scalar(10, 20, 30));
  sut.compose(src2, 0.5, out);
  EXPECT_EQ(out.size(), cv::Size(320, 180));
  EXPECT_EQ(out.at<cv::Vec3b>(90, 80), cv::Vec3b(10, 20, 30));
}

TEST(StereoTest, ValidateRejectsBadOptions) {
  video::StereoOptions o;
  EXPECT_TRUE(video::validate(o).has_value());
  o.eye_fraction = 0.3;
  EXPECT_FALSE(video::validate(o).has_value());
  o = {};
  o.k1 = std::nan("");
  EXPECT_FALSE(video::validate(o).has_value());
  o = {};
  o.eye_width = 8;
  EXPECT_FALSE(video::validate(o).has_value());
}

// ---- JPEG ----

TEST(JpegTest, RoundTripKeepsTheImage) {
  const cv::Mat src = pattern(640, 480, {77, 3});
  const auto jpeg = jpeg_of(src, 90);
  ASSERT_GT(jpeg.size(), 100u);
  video::JpegDecoder dec;
  const auto info = dec.info(jpeg);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->width, 640);
  EXPECT_EQ(info->height, 480);
  cv::Mat back(480, 640, CV_8UC3);
  ASSERT_TRUE(dec.decode(jpeg, back.data, 640, 480, back.step, video::PixelOrder::bgr).has_value());
  cv::Mat diff;
  cv::absdiff(src, back, diff);
  const cv::Scalar mean = cv::mean(diff);
  EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3, 3.0);
  EXPECT_EQ(video::decode_marker(ref(back))->frame, 3u);
}

TEST(JpegTest, MarkerSurvivesLowQualityAndHalfSize) {
  const cv::Mat src = pattern(1280, 720, {1'700'000'000'000'000'000LL, 4242});
  video::StereoOptions o;
  video::StereoComposer sut(o);
  cv::Mat stereo;
  sut.compose(src, 0.5, stereo);  // the smallest adaptive size: eyes 320x360
  const auto jpeg = jpeg_of(stereo, 30);
  video::JpegDecoder dec;
  cv::Mat rgb(stereo.rows, stereo.cols, CV_8UC3);
  ASSERT_TRUE(
      dec.decode(jpeg, rgb.data, rgb.cols, rgb.rows, rgb.step, video::PixelOrder::rgb).has_value());
  for (bool right : {false, true}) {
    const auto got =
        video::decode_marker(ref(rgb, video::ChannelOrder::rgb), stereo_box(0.8, right));
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->stamp_ns, 1'700'000'000'000'000'000LL);
    EXPECT_EQ(got->frame, 4242u);
  }
}

TEST(JpegTest, EncoderRejectsBadArguments) {
  video::JpegEncoder enc;
  std::vector<uint8_t> out;
  const cv::Mat src(16, 16, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_FALSE(enc.encode(src.data, 16, 16, src.step, video::PixelOrder::bgr, 0, out).has_value());
  EXPECT_FALSE(
      enc.encode(src.data, 16, 16, src.step, video::PixelOrder::bgr, 101, out).has_value());
  EXPECT_FALSE(enc.encode(nullptr, 16, 16, 48, video::PixelOrder::bgr, 80, out).has_value());
  EXPECT_FALSE(enc.encode(src.data, 0, 16, src.step, video::PixelOrder::bgr, 80, out).has_value());
  const cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(9));
  EXPECT_TRUE(
      enc.encode(grey.data, 16, 16, grey.step, video::PixelOrder::gray, 80, out).has_value());
}

TEST(JpegTest, DecoderRejectsGarbageAndTruncatedData) {
  video::JpegDecoder dec;
  std::vector<uint8_t> junk(5000);
  std::mt19937 rng(3);
  for (auto& b : junk) b = static_cast<uint8_t>(rng());
  EXPECT_FALSE(dec.info(junk).has_value());
  EXPECT_FALSE(dec.info(std::span<const uint8_t>()).has_value());
  auto jpeg = jpeg_of(pattern(640, 480, {5, 5}), 80);
  std::vector<uint8_t> cut(jpeg.begin(), jpeg.begin() + static_cast<long>(jpeg.size() / 2));
  ASSERT_TRUE(dec.info(cut).has_value()) << "the header survives the cut";
  std::vector<uint8_t> out(640 * 480 * 3);
  EXPECT_FALSE(dec.decode(cut, out.data(), 640, 480, 640 * 3, video::PixelOrder::rgb).has_value());
}

// ---- input checks ----

TEST(ImageCheckTest, AcceptsConsistentImagesAndNamesWhatIsWrong) {
  EXPECT_TRUE(video::check_raw_image(640, 480, 1920, "bgr8", 1920 * 480));
  EXPECT_TRUE(video::check_raw_image(640, 480, 1920, "rgb8", 1920 * 480).rgb);
  EXPECT_EQ(video::check_raw_image(640, 480, 640, "mono8", 640 * 480).channels, 1);
  EXPECT_TRUE(video::check_raw_image(640, 480, 2048, "bgr8", 2048 * 480)) << "padded rows";

  auto c = video::check_raw_image(640, 480, 1920, "bgr8", 1920 * 480 - 1);
  EXPECT_EQ(c.fault, video::ImageFault::bad_size);
  EXPECT_NE(c.reason.find("data length"), std::string::npos) << c.reason;
  EXPECT_EQ(video::check_raw_image(640, 480, 1000, "bgr8", 1000 * 480).fault,
            video::ImageFault::bad_size);
  EXPECT_EQ(video::check_raw_image(0, 480, 0, "bgr8", 0).fault, video::ImageFault::bad_size);
  EXPECT_EQ(video::check_raw_image(9000, 10, 27000, "bgr8", 270000).fault,
            video::ImageFault::bad_size);
  EXPECT_EQ(video::check_raw_image(640, 480, 1920, "yuv422", 1920 * 480).fault,
            video::ImageFault::bad_encoding);
  // step * height does not overflow
  EXPECT_EQ(video::check_raw_image(8000, 8000, 0xFFFFFFFFu, "bgr8", 100).fault,
            video::ImageFault::bad_size);
}

// ---- adaptation ----

constexpr int64_t kS = 1'000'000'000;

TEST(AdaptiveTest, LadderLowersQualityThenSizeThenRate) {
  video::AdaptiveOptions o;
  video::AdaptiveController sut(o, 80);
  const auto& l = sut.ladder();
  ASSERT_EQ(l.size(), 10u);  // 80, 70, 60, 50, 40, then 0.75, 0.5625, 0.5, then /2, /3
  EXPECT_EQ(l[0], (video::StreamSetting{80, 1.0, 1}));
  EXPECT_EQ(l[4], (video::StreamSetting{40, 1.0, 1}));
  EXPECT_DOUBLE_EQ(l[5].scale, 0.75);
  EXPECT_DOUBLE_EQ(l[7].scale, 0.5);
  EXPECT_EQ(l[8].rate_divisor, 2);
  EXPECT_EQ(l[9].rate_divisor, 3);
  o.enabled = false;
  EXPECT_EQ(video::AdaptiveController(o, 80).levels(), 1);
}

TEST(AdaptiveTest, StepsDownWhileStepsHelpOncePerHoldAndBackUpAfterRecovery) {
  video::AdaptiveOptions o;
  o.min_frames = 10;
  o.hold_s = 1.5;
  o.recover_s = 5;
  video::AdaptiveController sut(o, 80);
  uint64_t rx = 0, lost = 0;
  int64_t t = 100 * kS;
  auto report = [&](uint64_t drx, uint64_t dlost) {
    rx += drx;
    lost += dlost;
    sut.on_report("v", rx, lost, t);
    t += kS;
  };
  report(0, 0);    // baseline
  report(18, 12);  // 40 % loss: down
  EXPECT_EQ(sut.level(), 1);
  EXPECT_NEAR(sut.last_loss(), 0.4, 1e-9);
  report(20, 10);  // 1 s later: held
  EXPECT_EQ(sut.level(), 1);
  report(21, 9);  // 2 s after the step, 30 %: the step helped, still too high: down again
  EXPECT_EQ(sut.level(), 2);
  report(29, 1);  // 3.3 %: the step helped; between the thresholds: hold
  EXPECT_EQ(sut.level(), 2);
  for (int i = 0; i < 5; ++i) report(30, 0);  // 5 reports of no loss = 4 s: not yet
  EXPECT_EQ(sut.level(), 2);
  report(30, 0);  // 5 s of no loss
  EXPECT_EQ(sut.level(), 1);
  EXPECT_EQ(sut.steps_down(), 2u);
  EXPECT_EQ(sut.steps_up(), 1u);
  EXPECT_EQ(sut.steps_undone(), 0u);
}

TEST(AdaptiveTest, UndoesAStepThatDidNotLowerTheLossAndRetriesItLater) {
  video::AdaptiveOptions o;
  o.min_frames = 10;
  o.hold_s = 1.5;
  o.retry_s = 10;
  video::AdaptiveController sut(o, 80);
  uint64_t rx = 0, lost = 0;
  int64_t t = 100 * kS;
  auto report = [&](uint64_t drx, uint64_t dlost) {
    rx += drx;
    lost += dlost;
    sut.on_report("v", rx, lost, t);
    t += kS;
  };
  report(0, 0);
  report(24, 6);  // 20 %: down
  EXPECT_EQ(sut.level(), 1);
  report(24, 6);  // held
  report(24, 6);  // still 20 % after the step: random loss, the step did not help -> undone
  EXPECT_EQ(sut.level(), 0);
  EXPECT_EQ(sut.steps_undone(), 1u);
  for (int i = 0; i < 8; ++i) report(24, 6);  // blocked for retry_s
  EXPECT_EQ(sut.level(), 0);
  report(24, 6);
  report(24, 6);  // 10 s after the undo: tried again
  EXPECT_EQ(sut.level(), 1);
  EXPECT_EQ(sut.steps_down(), 2u);
}

TEST(AdaptiveTest, IgnoresThinEvidenceAndRestartsAndTakesTheWorstViewer) {
  video::AdaptiveOptions o;
  o.min_frames = 10;
  video::AdaptiveController sut(o, 80);
  sut.on_report("a", 100, 0, 1 * kS);
  sut.on_report("a", 103, 2, 2 * kS);  // 5 frames < min_frames: no decision yet
  EXPECT_EQ(sut.level(), 0);
  sut.on_report("a", 10, 0, 3 * kS);  // counters went back: the viewer restarted, new baseline
  EXPECT_EQ(sut.level(), 0);
  sut.on_report("b", 0, 0, 3 * kS);
  sut.on_report("a", 40, 0, 4 * kS);  // a: no loss
  sut.on_report("b", 25, 5, 4 * kS);  // b: 16.7 %
  EXPECT_EQ(sut.level(), 1);
  EXPECT_NEAR(sut.last_loss(), 5.0 / 30.0, 1e-9);
  sut.expire(20 * kS);  // both silent for > 5 s: forgotten
  sut.on_report("a", 100, 0, 21 * kS);
  EXPECT_EQ(sut.level(), 1) << "a first report after expiry only sets the baseline";
}

TEST(AdaptiveTest, DecidesOnWindowsOfAtLeastMinFrames) {
  video::AdaptiveOptions o;  // min_frames 90
  video::AdaptiveController sut(o, 80);
  sut.on_report("v", 0, 0, 0);
  sut.on_report("v", 24, 6, 1 * kS);  // 30 frames at 20 %: not enough evidence yet
  sut.on_report("v", 48, 12, 2 * kS);
  EXPECT_EQ(sut.level(), 0);
  sut.on_report("v", 72, 18, 3 * kS);  // 90 frames: decide
  EXPECT_EQ(sut.level(), 1);
}

TEST(AdaptiveTest, NeverStepsBeyondTheLadder) {
  video::AdaptiveOptions o;
  o.min_frames = 10;
  o.hold_s = 0;
  video::AdaptiveController sut(o, 80);
  uint64_t rx = 0, lost = 0;
  sut.on_report("v", 0, 0, 0);
  for (int i = 1; i < 16; ++i) {  // loss falls with every step, but stays above loss_high
    const auto l = static_cast<uint64_t>(90.0 * std::pow(0.9, i));
    rx += 100 - l;
    lost += l;
    sut.on_report("v", rx, lost, i * kS);
  }
  EXPECT_EQ(sut.level(), sut.levels() - 1);
  EXPECT_EQ(sut.current().rate_divisor, 3);
  EXPECT_EQ(sut.current().quality, 40);
}

// ---- viewer frame checks and statistics ----

TEST(ViewerFrameTest, DecodesGoodFramesAndClassifiesBadOnes) {
  video::JpegDecoder dec;
  std::vector<uint8_t> scratch;
  const auto jpeg = jpeg_of(pattern(640, 360, {9, 9}), 80);
  auto r = viewer::decode_frame("jpeg", 640, 360, jpeg, dec, scratch);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_EQ(scratch.size(), 640u * 360u * 3u);
  EXPECT_EQ(viewer::decode_frame("png", 640, 360, jpeg, dec, scratch).fault,
            viewer::FrameFault::bad_format);
  EXPECT_EQ(viewer::decode_frame("jpeg", 641, 360, jpeg, dec, scratch).fault,
            viewer::FrameFault::bad_size);
  EXPECT_EQ(viewer::decode_frame("jpeg", 0, 360, jpeg, dec, scratch).fault,
            viewer::FrameFault::bad_size);
  EXPECT_EQ(viewer::decode_frame("jpeg", 100000, 360, jpeg, dec, scratch).fault,
            viewer::FrameFault::bad_size);
  EXPECT_EQ(viewer::decode_frame("jpeg", 640, 360, {}, dec, scratch).fault,
            viewer::FrameFault::bad_size);
  std::vector<uint8_t> junk(jpeg.size());
  std::mt19937 rng(11);
  for (auto& b : junk) b = static_cast<uint8_t>(rng());
  EXPECT_EQ(viewer::decode_frame("jpeg", 640, 360, junk, dec, scratch).fault,
            viewer::FrameFault::corrupt);
  std::vector<uint8_t> cut(jpeg.begin(), jpeg.begin() + static_cast<long>(jpeg.size() * 2 / 3));
  EXPECT_EQ(viewer::decode_frame("jpeg", 640, 360, cut, dec, scratch).fault,
            viewer::FrameFault::corrupt);
  // Damage in the entropy-coded data (header intact).
  std::vector<uint8_t> hit = jpeg;
  for (size_t i = hit.size() / 2; i < hit.size() / 2 + 64; ++i) hit[i] = 0xFF;
  const auto d = viewer::decode_frame("jpeg", 640, 360, hit, dec, scratch);
  EXPECT_EQ(d.fault, viewer::FrameFault::corrupt) << d.reason;
}

TEST(ViewerStatsTest, PercentilesWindowsAndRates) {
  viewer::SampleSet s;
  for (int i = 1; i <= 100; ++i) s.add(i);
  const auto sum = s.summary();
  EXPECT_EQ(sum.count, 100u);
  EXPECT_DOUBLE_EQ(sum.p50, 50.5);
  EXPECT_NEAR(sum.p99, 99.01, 1e-9);
  EXPECT_DOUBLE_EQ(sum.max, 100);
  EXPECT_DOUBLE_EQ(sum.mean, 50.5);
  viewer::SampleSet capped(10);
  for (int i = 0; i < 1000; ++i) capped.add(i);
  EXPECT_LE(capped.size(), 10u);
  viewer::Window w(3);
  for (int i = 0; i < 10; ++i) w.add(i);
  EXPECT_EQ(w.summary().count, 3u);
  EXPECT_DOUBLE_EQ(w.summary().min, 7);
  viewer::RateMeter r(kS);
  for (int i = 0; i < 30; ++i) r.tick(i * kS / 30);
  EXPECT_NEAR(r.rate(kS - 1), 30, 1);
  EXPECT_EQ(r.rate(10 * kS), 0);
  EXPECT_EQ(viewer::Summary{}.count, viewer::SampleSet().summary().count);
}

// ---- XWD reader ----

std::vector<uint8_t> make_xwd(int w, int h, uint32_t version = 7) {
  std::vector<uint8_t> d;
  auto put32 = [&](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) d.push_back(static_cast<uint8_t>(v >> s));
  };
  const std::string name = "xwdump";
  const uint32_t header = 100 + static_cast<uint32_t>(name.size()) + 1;
  const uint32_t f[25] = {header,
                          version,
                          2,
                          24,
                          static_cast<uint32_t>(w),
                          static_cast<uint32_t>(h),
                          0,
                          0,
                          32,
                          0,
                          32,
                          32,
                          static_cast<uint32_t>(w * 4),
                          4,
                          0xff0000,
                          0xff00,
                          0xff,
                          8,
                          256,
                          1,
                          static_cast<uint32_t>(w),
                          static_cast<uint32_t>(h),
                          0,
                          0,
                          0};
  for (uint32_t v : f) put32(v);
  d.insert(d.end(), name.begin(), name.end());
  d.push_back(0);
  for (int i = 0; i < 12; ++i) d.push_back(0);  // one colour entry
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint32_t v = (static_cast<uint32_t>(x) << 16) | (static_cast<uint32_t>(y) << 8) | 0x5a;
      for (int k = 0; k < 4; ++k) d.push_back(static_cast<uint8_t>(v >> (8 * k)));  // LSBFirst
    }
  }
  return d;
}

TEST(XwdTest, ReadsATrueColourDump) {
  std::string err;
  const auto s = test::parse_xwd(make_xwd(7, 5), &err);
  ASSERT_TRUE(s.has_value()) << err;
  EXPECT_EQ(s->width, 7);
  EXPECT_EQ(s->height, 5);
  EXPECT_EQ(s->at(6, 4).r, 6);
  EXPECT_EQ(s->at(6, 4).g, 4);
  EXPECT_EQ(s->at(6, 4).b, 0x5a);
}

TEST(XwdTest, RejectsOtherVersionsAndTruncatedFiles) {
  EXPECT_FALSE(test::parse_xwd(make_xwd(4, 4, 6)).has_value());
  auto d = make_xwd(4, 4);
  d.resize(d.size() - 1);
  EXPECT_FALSE(test::parse_xwd(d).has_value());
  EXPECT_FALSE(test::parse_xwd({}).has_value());
}

}  // namespace
}  // namespace mimic
