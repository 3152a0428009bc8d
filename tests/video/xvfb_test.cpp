// camera_gateway (test pattern) -> video_splitter -> viewer (SDL2 window, full screen on display
// 0) as separate processes under an Xvfb server the test starts and kills; the screen is read
// back with `xwd -root` and checked: the left eye shows the left 80 % of the pattern (red zone at
// its left quarter, no blue), the right eye the right 80 % (blue at its right quarter, no red),
// both eyes carry the marker of the same capture, the overlay is drawn; after the camera is
// killed and damaged frames arrive, the last good frame stays on screen under a stale banner.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>

#include "domain.hpp"
#include "eventually.hpp"
#include "mimic/video/pattern.hpp"
#include "video_test_support.hpp"
#include "xwd.hpp"

namespace mimic::video_test {
namespace {

constexpr int kW = 1280, kH = 720;  // screen = stereo frame (2 eyes of 640x720): one pixel each

bool is_red(const test::Rgb8& p) { return p.r > 170 && p.g < 90 && p.b < 90; }
bool is_blue(const test::Rgb8& p) { return p.b > 170 && p.r < 90 && p.g < 90; }
bool is_grey(const test::Rgb8& p) {
  return std::abs(p.r - p.g) < 25 && std::abs(p.g - p.b) < 25 && p.r > 70 && p.r < 150;
}

std::optional<test::Screenshot> screenshot(const std::string& display, std::string* err) {
  const std::string xwd = find_on_path("xwd");
  const std::string file = (std::filesystem::temp_directory_path() /
                            ("mimic_video_shot_" + std::to_string(getpid()) + ".xwd"))
                               .string();
  test::Process p({xwd, "-root", "-display", display, "-silent", "-out", file}, {}, true);
  const auto code = p.wait(milliseconds(10000));
  if (!code || *code != 0) {
    *err = "xwd failed: " + p.output();
    return std::nullopt;
  }
  auto s = test::read_xwd(file, err);
  std::filesystem::remove(file);
  return s;
}

// Screenshots until `ready` holds for one (the viewer draws asynchronously to the X server);
// returns the last screenshot taken, nullopt only if xwd failed.
std::optional<test::Screenshot> screenshot_when(
    const std::string& display, const std::function<bool(const test::Screenshot&)>& ready,
    milliseconds timeout, std::string* err) {
  std::optional<test::Screenshot> shot;
  test::eventually(
      [&] {
        shot = screenshot(display, err);
        return !shot || ready(*shot);
      },
      timeout, milliseconds(50));
  return shot;
}

std::optional<video::MarkerPayload> eye_marker(const test::Screenshot& s, bool right) {
  const video::ImageRef img{s.rgb.data(),
                            s.width,
                            s.height,
                            static_cast<size_t>(s.width) * 3,
                            3,
                            video::ChannelOrder::rgb};
  const auto b = video::marker_box_in_eye(0.8, right);
  const double off = right ? 0.5 : 0.0;
  return video::decode_marker(img, {off + b.x0 / 2, off + b.x1 / 2, b.y0, b.y1});
}

// The first x in [from, to) where pred fails, scanning a row.
int first_not(const test::Screenshot& s, int y, int from, int to, bool (*pred)(const test::Rgb8&)) {
  for (int x = from; x < to; ++x) {
    if (!pred(s.at(x, y))) return x;
  }
  return to;
}

// Checks that the screen shows the two eyes of the pattern; returns the marker of the left eye.
std::optional<video::MarkerPayload> check_eyes(const test::Screenshot& s) {
  EXPECT_EQ(s.width, kW);
  EXPECT_EQ(s.height, kH);
  if (s.width != kW || s.height != kH) return std::nullopt;
  const int eye = kW / 2;
  for (int y : {static_cast<int>(0.92 * kH), static_cast<int>(0.97 * kH)}) {
    // Left eye = source x 0..80 %: the red zone (source 0..20 %) is its first quarter.
    const int red_end = first_not(s, y, 0, eye, is_red);
    EXPECT_NEAR(red_end, eye / 4, 4)
        << "left eye: red zone should end at 25 % of the eye (row " << y << ")";
    const int grey_end = first_not(s, y, red_end + 3, eye, is_grey);
    EXPECT_EQ(grey_end, eye) << "left eye: grey after the red zone up to its right edge, no blue";
    // Right eye = source x 20..100 %: grey, then the blue zone (source 80..100 %) as its last
    // quarter.
    const int right_grey_end = first_not(s, y, eye, kW, is_grey);
    EXPECT_NEAR(right_grey_end, eye + 3 * eye / 4, 4)
        << "right eye: blue zone should start at 75 % of the eye";
    EXPECT_EQ(first_not(s, y, right_grey_end + 3, kW, is_blue), kW)
        << "right eye: blue up to its right edge";
    int red_in_right = 0, blue_in_left = 0;
    for (int x = 0; x < eye; ++x) blue_in_left += is_blue(s.at(x, y)) ? 1 : 0;
    for (int x = eye; x < kW; ++x) red_in_right += is_red(s.at(x, y)) ? 1 : 0;
    EXPECT_EQ(blue_in_left, 0) << "the left eye must not show the right edge of the frame";
    EXPECT_EQ(red_in_right, 0) << "the right eye must not show the left edge of the frame";
  }
  const auto left = eye_marker(s, false), right = eye_marker(s, true);
  EXPECT_TRUE(left.has_value()) << "left eye marker unreadable";
  EXPECT_TRUE(right.has_value()) << "right eye marker unreadable";
  if (left && right) {
    EXPECT_EQ(*left, *right) << "both eyes show the same capture";
  }
  return left;
}

// Pixels of the overlay box (top-left) that are text: bright white, or the stale banner's red.
int overlay_pixels(const test::Screenshot& s, bool red_text) {
  int n = 0;
  for (int y = 10; y < 32; ++y) {
    for (int x = 10; x < 150; ++x) {
      const auto p = s.at(x, y);
      n += red_text ? (p.r > 200 && p.g > 40 && p.g < 140 && p.b > 40 && p.b < 140)
                    : (p.r > 180 && p.g > 180 && p.b > 180);
    }
  }
  return n;
}

TEST(VideoXvfbTest, EachEyeShowsItsPartOfThePatternAndTheLastGoodFrameStaysWhenTheCameraDies) {
  if (Xvfb::binary().empty())
    GTEST_SKIP() << "Xvfb not installed (Debian package xvfb): no screenshot test";
  if (find_on_path("xwd").empty()) GTEST_SKIP() << "xwd not installed (Debian package x11-apps)";
  Xvfb x(kW, kH);
  ASSERT_TRUE(x.started()) << "Xvfb did not start: " << x.log();

  Probe probe(test::domain_for(), unique_namespace("xvfb"));
  auto stereo_out =
      probe.participant->writer<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  test::Process viewer(
      probe.args(VIEWER_EXE, {"--set", "display.mode=window", "--set", "display.fullscreen=true",
                              "--set", "display.index=0", "--set", "display.renderer=software",
                              "--set", "overlay=true", "--set", "stale_timeout_s=0.5"}),
      {"DISPLAY=" + x.display()}, true);
  test::Process splitter(
      probe.args(VIDEO_SPLITTER_EXE, {"--set", "eye_width=640", "--set", "eye_height=720"}), {},
      true);
  auto camera = std::make_unique<test::Process>(
      probe.args(CAMERA_GATEWAY_EXE,
                 {"--set", "width=1280", "--set", "height=720", "--set", "rate_hz=15"}),
      std::vector<std::string>{}, true);

  auto h = probe.wait_health(
      "viewer",
      [](const msg::Health& v) {
        return counter0(v, "frames_presented") >= 10 && v.status() == msg::STATUS_OK;
      },
      milliseconds(15000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer") << "\n" << viewer.output();
  EXPECT_EQ(counter0(*h, "width"), static_cast<uint64_t>(kW));

  // presented is not yet on the X server's screen, and the overlay is drawn at 4 Hz: both eyes'
  // markers and the overlay text are waited for, then the whole picture is checked
  std::string err;
  auto shot = screenshot_when(
      x.display(),
      [](const test::Screenshot& s) {
        return s.width == kW && s.height == kH && eye_marker(s, false) && eye_marker(s, true) &&
               overlay_pixels(s, false) > 20;
      },
      milliseconds(15000), &err);
  ASSERT_TRUE(shot.has_value()) << err;
  const auto m1 = check_eyes(*shot);
  ASSERT_TRUE(m1.has_value());
  EXPECT_LT(std::llabs(m1->stamp_ns - wall_now_ns()), 10'000'000'000LL)
      << "a capture of the last seconds";
  EXPECT_GT(overlay_pixels(*shot, false), 20) << "the latency / fps overlay is drawn";

  // The camera dies; damaged frames arrive: the last good frame stays, under a stale banner.
  camera->signal(SIGTERM);
  ASSERT_TRUE(camera->wait(milliseconds(3000)).has_value());
  msg::CompressedImage junk;
  junk.format("jpeg");
  junk.layout("side_by_side");
  junk.width(kW);
  junk.height(kH);
  junk.data().resize(20000);
  std::mt19937 rng(1);
  for (auto& b : junk.data()) b = static_cast<uint8_t>(rng());
  h = probe.wait_health(
      "viewer",
      [](const msg::Health& v) {
        return v.status() == msg::STATUS_STALE && counter0(v, "frames_corrupt") >= 3;
      },
      milliseconds(10000),
      [&] {
        stereo_out->write(junk);
        std::this_thread::sleep_for(milliseconds(30));
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer");
  // drawn with the stale transition, on screen once the X server has it: screenshots until the
  // banner
  shot = screenshot_when(
      x.display(),
      [](const test::Screenshot& s) {
        return s.width == kW && s.height == kH && overlay_pixels(s, true) > 20;
      },
      milliseconds(15000), &err);
  ASSERT_TRUE(shot.has_value()) << err;
  const auto m2 = check_eyes(*shot);
  ASSERT_TRUE(m2.has_value());
  EXPECT_GE(m2->frame, m1->frame) << "still the pattern: the last good frame";
  EXPECT_GT(overlay_pixels(*shot, true), 20) << "the red STREAM STALE banner is drawn";

  const auto code_v = [&] {
    viewer.signal(SIGTERM);
    return viewer.wait(milliseconds(3000));
  }();
  ASSERT_TRUE(code_v.has_value());
  EXPECT_EQ(*code_v, 0) << viewer.output();
  splitter.signal(SIGTERM);
  EXPECT_EQ(splitter.wait(milliseconds(3000)).value_or(-1), 0) << splitter.output();
}

}  // namespace
}  // namespace mimic::video_test
