// camera_gateway, video_splitter and viewer as real processes over DDS, observed through a probe
// participant (robot/camera, operator/stereo_view, mimic/health), exit codes and the viewer's
// statistics file. The viewer runs headless here (the window is video_xvfb_test's subject).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "mimic/video/jpeg.hpp"
#include "mimic/video/pattern.hpp"
#include "video_test_support.hpp"

namespace mimic::video_test {
namespace {

constexpr const char* kVtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("mimic_video_" + std::to_string(getpid()) + "_" + name))
      .string();
}

std::optional<nlohmann::json> read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) return std::nullopt;
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Decodes a side-by-side stereo frame and reads the marker from both eyes.
struct DecodedStereo {
  std::optional<video::MarkerPayload> left, right;
};
DecodedStereo decode_stereo(const msg::CompressedImage& m) {
  DecodedStereo out;
  video::JpegDecoder dec;
  std::vector<uint8_t> rgb(static_cast<size_t>(m.width()) * m.height() * 3);
  if (!dec.decode(m.data(), rgb.data(), static_cast<int>(m.width()), static_cast<int>(m.height()),
                  m.width() * 3u, video::PixelOrder::rgb)) {
    return out;
  }
  const video::ImageRef img{
      rgb.data(), static_cast<int>(m.width()), static_cast<int>(m.height()), m.width() * 3u,
      3,          video::ChannelOrder::rgb};
  for (bool right : {false, true}) {
    auto b = video::marker_box_in_eye(0.8, right);
    const double off = right ? 0.5 : 0.0;
    (right ? out.right : out.left) =
        video::decode_marker(img, {off + b.x0 / 2, off + b.x1 / 2, b.y0, b.y1});
  }
  return out;
}

// A CompressedImage holding the JPEG of a test pattern of w x h (one "stereo" frame).
msg::CompressedImage pattern_jpeg(int w, int h, uint32_t frame, int64_t stamp) {
  cv::Mat m(h, w, CV_8UC3);
  video::draw_test_pattern(m.data, w, h, m.step, {stamp, frame});
  msg::CompressedImage c;
  video::JpegEncoder enc;
  (void)enc.encode(m.data, w, h, m.step, video::PixelOrder::bgr, 80, c.data());
  c.width(static_cast<uint32_t>(w));
  c.height(static_cast<uint32_t>(h));
  c.format("jpeg");
  c.layout("mono");
  c.quality(80);
  c.header().source_stamp_ns(stamp);
  return c;
}

msg::ColorImage color_image(uint32_t w, uint32_t h, uint32_t step, const std::string& enc,
                            size_t bytes) {
  msg::ColorImage c;
  c.width(w);
  c.height(h);
  c.step(step);
  c.encoding(enc);
  c.data().assign(bytes, 90);
  c.header().source_stamp_ns(wall_now_ns());
  return c;
}

void expect_clean_exit(test::Process& p, const char* what) {
  p.signal(SIGTERM);
  const auto code = p.wait(milliseconds(3000));
  ASSERT_TRUE(code.has_value()) << what << " did not exit within 3 s of SIGTERM";
  EXPECT_EQ(*code, 0) << what << ":\n" << p.output();
}

bool running(test::Process& p) { return !p.wait(milliseconds(0)).has_value(); }

// ---- the pipeline ----

TEST(VideoPipelineTest, PatternFlowsCameraToSplitterToViewerWithStampsAndIntrinsics) {
  Probe probe(test::domain_for(), unique_namespace("pipe"));
  auto camera_in = probe.participant->reader<msg::ColorImage>("robot/camera", dds::Qos::video());
  auto stereo_in =
      probe.participant->reader<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  const std::string stats = temp_path("pipeline.json");
  std::filesystem::remove(stats);

  test::Process viewer(
      probe.args(VIEWER_EXE, {"--set", "display.mode=headless", "--set", "stats_file=" + stats,
                              "--set", "stats_skip_s=0.3", "--set", "duration_s=1.5"}),
      {}, true);
  // The splitter on the other vendor: the pipeline does not care which DDS each stage uses.
  test::Process splitter(probe.args(VIDEO_SPLITTER_EXE, {}, "cyclone"), {}, true);
  test::Process camera(
      probe.args(CAMERA_GATEWAY_EXE, {"--set", "width=640", "--set", "height=480"}), {}, true);

  // robot/camera: bgr8 640x480 with intrinsics from the 60.97 degree default field of view, and
  // the capture stamp in the header equal to the one in the pixels.
  const auto cam = wait_sample<msg::ColorImage>(
      *camera_in, [](const auto&) { return true; }, milliseconds(10000));
  ASSERT_TRUE(cam.has_value()) << camera.output();
  EXPECT_EQ(cam->width(), 640u);
  EXPECT_EQ(cam->height(), 480u);
  EXPECT_EQ(cam->step(), 1920u);
  EXPECT_EQ(cam->encoding(), "bgr8");
  EXPECT_EQ(cam->data().size(), 1920u * 480u);
  EXPECT_EQ(cam->header().frame_id(), "camera");
  EXPECT_NEAR(cam->intrinsics().fx(), 320.0 / std::tan(60.97 * M_PI / 360.0), 1e-6);
  EXPECT_DOUBLE_EQ(cam->intrinsics().fy(), cam->intrinsics().fx());
  EXPECT_DOUBLE_EQ(cam->intrinsics().cx(), 320.0);
  EXPECT_DOUBLE_EQ(cam->intrinsics().cy(), 240.0);
  EXPECT_EQ(cam->intrinsics().width(), 640u);
  EXPECT_LT(std::llabs(cam->header().source_stamp_ns() - wall_now_ns()), 10'000'000'000LL);
  const auto px =
      video::decode_marker({cam->data().data(), 640, 480, 1920, 3, video::ChannelOrder::bgr});
  ASSERT_TRUE(px.has_value());
  EXPECT_EQ(px->stamp_ns, cam->header().source_stamp_ns());

  // operator/stereo_view: side by side 2 x 640x720 JPEG, source stamp copied through, and both
  // eyes show the marker of that very capture.
  const auto st = wait_sample<msg::CompressedImage>(
      *stereo_in, [](const auto&) { return true; }, milliseconds(10000));
  ASSERT_TRUE(st.has_value()) << splitter.output();
  EXPECT_EQ(st->width(), 1280u);
  EXPECT_EQ(st->height(), 720u);
  EXPECT_EQ(st->format(), "jpeg");
  EXPECT_EQ(st->layout(), "side_by_side");
  EXPECT_EQ(st->quality(), 80u);
  const auto eyes = decode_stereo(*st);
  ASSERT_TRUE(eyes.left.has_value());
  ASSERT_TRUE(eyes.right.has_value());
  EXPECT_EQ(eyes.left->stamp_ns, st->header().source_stamp_ns());
  EXPECT_EQ(*eyes.left, *eyes.right);

  // The viewer measures for 1.5 s after a 0.3 s warm-up, exits by itself and writes its figures.
  const auto code = viewer.wait(milliseconds(15000));
  ASSERT_TRUE(code.has_value()) << viewer.output();
  EXPECT_EQ(*code, 0) << viewer.output();
  const auto j = read_json(stats);
  ASSERT_TRUE(j.has_value()) << "no statistics file " << stats << "\n" << viewer.output();
  EXPECT_TRUE((*j)["measured"].get<bool>());
  EXPECT_GT((*j)["frames_decoded"].get<uint64_t>(), 10u);
  EXPECT_GT((*j)["latency_ms"]["count"].get<uint64_t>(), 10u);
  EXPECT_GT((*j)["latency_ms"]["p50"].get<double>(), 0.0);
  EXPECT_GT((*j)["marker"]["decoded"].get<uint64_t>(), 10u);
  EXPECT_EQ((*j)["marker"]["stamp_mismatch"].get<uint64_t>(), 0u);
  EXPECT_EQ((*j)["marker"]["eye_mismatch"].get<uint64_t>(), 0u);
  EXPECT_GT((*j)["marker"]["delivered_fraction"].get<double>(), 0.0);
  EXPECT_EQ((*j)["last_frame"]["width"].get<int>(), 1280);
  std::filesystem::remove(stats);

  const auto sh = probe.wait_health(
      "video_splitter", [](const msg::Health& h) { return counter0(h, "frames_out") > 10; },
      milliseconds(5000));
  ASSERT_TRUE(sh.has_value()) << probe.last_of("video_splitter");
  EXPECT_EQ(sh->status(), msg::STATUS_OK) << sh->last_error();
  expect_clean_exit(splitter, "video_splitter");
  expect_clean_exit(camera, "camera_gateway");
}

// ---- camera_gateway ----

TEST(CameraGatewayTest, PlaysAVideoFileResizedAndLooping) {
  if (access(kVtest, R_OK) != 0) GTEST_SKIP() << kVtest << " missing (Debian package opencv-doc)";
  Probe probe(test::domain_for(), unique_namespace("file"));
  auto camera_in = probe.participant->reader<msg::ColorImage>("robot/camera", dds::Qos::video());
  test::Process camera(probe.args(CAMERA_GATEWAY_EXE, {"--set", "source=file", "--set",
                                                       std::string("file.path=") + kVtest, "--set",
                                                       "width=320", "--set", "height=240", "--set",
                                                       "rate_hz=60", "--set", "fov_deg=90"}),
                       {}, true);
  const auto m = wait_sample<msg::ColorImage>(
      *camera_in, [](const auto&) { return true; }, milliseconds(10000));
  ASSERT_TRUE(m.has_value()) << camera.output();
  EXPECT_EQ(m->width(), 320u);
  EXPECT_EQ(m->height(), 240u);
  EXPECT_EQ(m->data().size(), 320u * 240u * 3u);
  EXPECT_NEAR(m->intrinsics().fx(), 160.0, 1e-6) << "90 degrees: fx = half the width";
  // Not the test pattern: a real scene.
  EXPECT_FALSE(
      video::decode_marker({m->data().data(), 320, 240, 960, 3, video::ChannelOrder::bgr}));
  const auto h = probe.wait_health(
      "camera_gateway", [](const msg::Health& x) { return counter0(x, "published") >= 20; },
      milliseconds(10000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("camera_gateway");
  EXPECT_EQ(h->status(), msg::STATUS_OK) << h->last_error();
  expect_clean_exit(camera, "camera_gateway");
}

// A "device" that delivers a few frames and then stops, as an unplugged camera does: here a short
// MJPEG clip opened through the device path (OpenCV's VideoCapture opens both the same way).
TEST(CameraGatewayTest, CameraThatStopsDeliveringIsReportedAsAnErrorAndReopened) {
  const std::string clip = temp_path("clip.avi");
  {
    cv::VideoWriter w(clip, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened()) << "cannot write " << clip;
    // long enough that the node takes some of each opening's frames: the device thread reads a file
    // as fast as it decodes (a real camera paces it) and keeps only the newest frame
    for (int i = 0; i < 300; ++i)
      w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i % 13 * 20, 100, 200)));
  }
  Probe probe(test::domain_for(), unique_namespace("unplug"));
  auto camera_in = probe.participant->reader<msg::ColorImage>("robot/camera", dds::Qos::video());
  test::Process camera(
      probe.args(CAMERA_GATEWAY_EXE, {"--set", "source=device", "--set", "device.target=" + clip,
                                      "--set", "device.reopen_period_s=1"}),
      {}, true);
  auto h = probe.wait_health(
      "camera_gateway", [](const msg::Health& x) { return x.status() == msg::STATUS_ERROR; },
      milliseconds(10000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("camera_gateway") << "\n" << camera.output();
  EXPECT_NE(h->last_error().find("stopped delivering frames"), std::string::npos)
      << h->last_error();
  EXPECT_TRUE(running(camera));
  // Reopened: frames again, and the counters tell the story.
  const uint64_t published_at_error = counter0(*h, "published");
  h = probe.wait_health(
      "camera_gateway",
      [&](const msg::Health& x) {
        return counter0(x, "reopen_attempts") >= 1 && counter0(x, "read_errors") >= 2 &&
               counter0(x, "published") > published_at_error;
      },
      milliseconds(10000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("camera_gateway");
  const auto m = wait_sample<msg::ColorImage>(
      *camera_in, [](const auto&) { return true; }, milliseconds(5000));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->width(), 64u);
  expect_clean_exit(camera, "camera_gateway");
  std::filesystem::remove(clip);
}

TEST(CameraGatewayTest, MissingCameraOrFileFailsAtStartWithAClearMessage) {
  Probe probe(test::domain_for(), unique_namespace("missing"));
  {
    test::Process camera(probe.args(CAMERA_GATEWAY_EXE, {"--set", "source=device", "--set",
                                                         "device.target=/dev/video_mimic_missing",
                                                         "--set", "device.api=v4l2"}),
                         {}, true);
    const auto code = camera.wait(milliseconds(10000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 3) << camera.output();
    EXPECT_NE(camera.output().find("cannot open camera '/dev/video_mimic_missing'"),
              std::string::npos)
        << camera.output();
  }
  {
    test::Process camera(probe.args(CAMERA_GATEWAY_EXE, {"--set", "source=file", "--set",
                                                         "file.path=/nonexistent.avi"}),
                         {}, true);
    const auto code = camera.wait(milliseconds(10000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 3) << camera.output();
    EXPECT_NE(camera.output().find("cannot open video file '/nonexistent.avi'"), std::string::npos)
        << camera.output();
  }
}

TEST(VideoConfigTest, BadValuesAreRejectedNamingTheKey) {
  struct Case {
    const char* exe;
    std::vector<std::string> args;
    int code;
    const char* text;
  };
  const std::vector<Case> cases{
      {CAMERA_GATEWAY_EXE, {"--set", "source=pattern", "--set", "rate_hz=0"}, 2, "rate_hz"},
      {CAMERA_GATEWAY_EXE, {"--set", "source=webcam"}, 2, "source"},
      {VIDEO_SPLITTER_EXE, {"--set", "eye_fraction=0.3"}, 2, "eye_fraction"},
      {VIDEO_SPLITTER_EXE, {"--set", "jpeg.quality=0"}, 2, "jpeg.quality"},
      {VIDEO_SPLITTER_EXE,
       {"--set", "adaptive.loss_low=0.5", "--set", "adaptive.loss_high=0.1"},
       2,
       "loss_low"},
      {VIEWER_EXE, {"--set", "display.mode=3d"}, 2, "display.mode"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> argv{c.exe};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    argv.insert(argv.end(), {"--set", "dds.domain_id=" + std::to_string(test::domain_for())});
    test::Process p(argv, {}, true);
    const auto code = p.wait(milliseconds(10000));
    ASSERT_TRUE(code.has_value()) << c.exe;
    EXPECT_EQ(*code, c.code) << c.exe << " " << c.args[1] << "\n" << p.output();
    EXPECT_NE(p.output().find(c.text), std::string::npos) << p.output();
  }
}

TEST(ViewerTest, WindowWithoutADisplayFailsAtStartAndSaysSo) {
  Probe probe(test::domain_for(), unique_namespace("nodisplay"));
  test::Process viewer(probe.args(VIEWER_EXE, {"--set", "display.mode=window"}),
                       {"DISPLAY=", "WAYLAND_DISPLAY="}, true);
  const auto code = viewer.wait(milliseconds(10000));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 3) << viewer.output();
  EXPECT_NE(viewer.output().find("cannot open a display"), std::string::npos) << viewer.output();
}

// ---- bad input ----

TEST(SplitterBadInputTest, RejectsInconsistentFramesCountsThemAndKeepsWorking) {
  Probe probe(test::domain_for(), unique_namespace("splitbad"));
  auto camera_out = probe.participant->writer<msg::ColorImage>("robot/camera", dds::Qos::video());
  auto stereo_in =
      probe.participant->reader<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  test::Process splitter(probe.args(VIDEO_SPLITTER_EXE, {"--set", "stale_timeout_s=0.5"}), {},
                         true);

  // Before any frame: stale, saying why.
  auto h = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return x.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(10000));
  ASSERT_TRUE(h.has_value()) << splitter.output();
  EXPECT_EQ(h->status(), msg::STATUS_STALE);
  EXPECT_NE(h->last_error().find("no camera frame yet"), std::string::npos) << h->last_error();

  const std::vector<msg::ColorImage> bad{
      color_image(64, 48, 192, "bgr8", 192 * 48 - 1),  // data length != step * height
      color_image(64, 48, 100, "bgr8", 100 * 48),      // step < width * 3
      color_image(0, 48, 0, "bgr8", 0),                // empty
      color_image(9000, 2, 27000, "bgr8", 54000),      // too wide
      color_image(64, 48, 128, "yuyv", 128 * 48),      // unknown encoding
  };
  size_t i = 0;
  h = probe.wait_health(
      "video_splitter",
      [](const msg::Health& x) {
        return counter0(x, "bad_size") >= 4 && counter0(x, "bad_encoding") >= 1;
      },
      milliseconds(10000),
      [&] {
        auto m = bad[i++ % bad.size()];
        camera_out->write(m);
        std::this_thread::sleep_for(milliseconds(15));
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");
  EXPECT_EQ(counter0(*h, "frames_out"), 0u);
  EXPECT_TRUE(running(splitter)) << splitter.output();
  // Only bad frames so far: still stale, and the reason names the rejection.
  h = probe.wait_health(
      "video_splitter",
      [](const msg::Health& x) { return x.last_error().find("rejected") != std::string::npos; },
      milliseconds(5000),
      [&] {
        auto m = bad[0];
        camera_out->write(m);
        std::this_thread::sleep_for(milliseconds(15));
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");
  EXPECT_NE(h->last_error().find("data length"), std::string::npos) << h->last_error();

  // Good frames (mono8 and rgb8 too) are processed afterwards.
  const std::vector<msg::ColorImage> good{color_image(320, 240, 960, "bgr8", 960 * 240),
                                          color_image(320, 240, 320, "mono8", 320 * 240),
                                          color_image(320, 240, 1024, "rgb8", 1024 * 240)};
  size_t g = 0;
  std::optional<msg::CompressedImage> got;
  const int64_t deadline = mono_now_ns() + 10'000'000'000LL;
  while (!got && mono_now_ns() < deadline) {
    auto m = good[g++ % good.size()];
    camera_out->write(m);
    got = wait_sample<msg::CompressedImage>(
        *stereo_in, [](const auto&) { return true; }, milliseconds(30));
  }
  ASSERT_TRUE(got.has_value()) << probe.last_of("video_splitter");
  EXPECT_EQ(got->width(), 1280u);
  h = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return counter0(x, "frames_out") >= 3; },
      milliseconds(5000),
      [&] {
        auto m = good[g++ % good.size()];
        camera_out->write(m);
        std::this_thread::sleep_for(milliseconds(15));
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");

  // The camera goes quiet: stale again.
  h = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return x.status() == msg::STATUS_STALE; },
      milliseconds(5000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");
  EXPECT_NE(h->last_error().find("no valid camera frame"), std::string::npos) << h->last_error();
  EXPECT_GE(counter0(*h, "stale_events"), 1u);
  expect_clean_exit(splitter, "video_splitter");
}

// operator/view_presented: one FramePresented per good frame, carrying the frame's stamps (for
// `mimic latency`); presented_topic "" publishes nothing.
TEST(ViewerPresentedTest, EveryGoodFrameIsReportedWithItsStampsAndTheTopicCanBeOff) {
  Probe probe(test::domain_for(), unique_namespace("presented"));
  auto stereo_out =
      probe.participant->writer<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  const dds::Qos deep{"presented_test", dds::Qos::Reliability::best_effort,
                      dds::Qos::Durability::volatile_, 64};
  auto presented_in =
      probe.participant->reader<msg::FramePresented>("operator/view_presented", deep);
  test::Process viewer(probe.args(VIEWER_EXE, {"--set", "display.mode=headless"}), {}, true);
  test::Process viewer_off(probe.args(VIEWER_EXE, {"--set", "display.mode=headless", "--set",
                                                   "name=viewer_off", "--set", "presented_topic="}),
                           {}, true);
  std::map<int64_t, std::pair<int64_t, uint64_t>> sent;  // source stamp -> (publish stamp, seq)
  std::optional<msg::FramePresented> got;
  uint32_t n = 0;
  const int64_t deadline = mono_now_ns() + 10'000'000'000LL;
  while (!got && mono_now_ns() < deadline) {
    const int64_t stamp = wall_now_ns();
    auto m = pattern_jpeg(320, 240, n++, stamp);
    stereo_out->write(m);
    sent[stamp] = {m.header().publish_stamp_ns(), m.header().seq()};
    got = wait_sample<msg::FramePresented>(
        *presented_in, [](const auto&) { return true; }, milliseconds(40));
  }
  ASSERT_TRUE(got.has_value()) << viewer.output();
  const auto it = sent.find(got->header().source_stamp_ns());
  ASSERT_NE(it, sent.end()) << "source stamp not one of the frames sent";
  EXPECT_EQ(got->frame_publish_stamp_ns(), it->second.first);
  EXPECT_EQ(got->frame_seq(), it->second.second);
  EXPECT_EQ(got->marker_stamp_ns(), got->header().source_stamp_ns());  // read from the pixels
  EXPECT_FALSE(got->on_screen());
  EXPECT_GE(got->decoded_ns(), got->received_ns());
  EXPECT_EQ(got->presented_ns(), got->decoded_ns());  // headless: presented = decoded
  EXPECT_GE(got->received_ns(), got->frame_publish_stamp_ns());
  // a damaged frame is not presented, so not reported
  auto bad = pattern_jpeg(320, 240, n++, wall_now_ns());
  bad.data().resize(bad.data().size() / 2);
  const int64_t bad_stamp = bad.header().source_stamp_ns();
  stereo_out->write(bad);
  const auto after = wait_sample<msg::FramePresented>(
      *presented_in, [&](const auto& f) { return f.header().source_stamp_ns() == bad_stamp; },
      milliseconds(500));
  EXPECT_FALSE(after.has_value());
  // the second viewer decodes the same frames but has no writer on the topic
  const auto off_health = probe.wait_health(
      "viewer",
      [](const msg::Health& h) {
        return h.instance() == "viewer_off" && counter0(h, "frames_decoded") > 0;
      },
      milliseconds(10000),
      [&] {
        auto m = pattern_jpeg(320, 240, n++, wall_now_ns());
        stereo_out->write(m);
        std::this_thread::sleep_for(milliseconds(20));
      });
  ASSERT_TRUE(off_health.has_value()) << viewer_off.output();
  EXPECT_EQ(presented_in->matched_writers(), 1u);
  expect_clean_exit(viewer, "viewer");
  expect_clean_exit(viewer_off, "viewer");
}

TEST(ViewerBadInputTest,
     CorruptAndMissizedFramesAreCountedTheLastGoodFrameStaysAndTheStreamGoesStale) {
  Probe probe(test::domain_for(), unique_namespace("viewbad"));
  auto stereo_out =
      probe.participant->writer<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  const std::string stats = temp_path("viewbad.json");
  std::filesystem::remove(stats);
  test::Process viewer(
      probe.args(VIEWER_EXE, {"--set", "display.mode=headless", "--set", "stale_timeout_s=0.5",
                              "--set", "stats_file=" + stats}),
      {}, true);
  uint32_t n = 0;
  auto send_good = [&] {
    auto m = pattern_jpeg(320, 240, n++, wall_now_ns());
    stereo_out->write(m);
    std::this_thread::sleep_for(milliseconds(15));
  };
  auto h = probe.wait_health(
      "viewer",
      [](const msg::Health& x) {
        return counter0(x, "frames_decoded") >= 3 && x.status() == msg::STATUS_OK;
      },
      milliseconds(10000), send_good);
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer") << "\n" << viewer.output();
  EXPECT_EQ(counter0(*h, "width"), 320u);

  // Damaged frames of every kind.
  const auto good = pattern_jpeg(640, 480, 1000, wall_now_ns());
  std::vector<msg::CompressedImage> bad;
  {
    auto m = good;  // random bytes
    std::mt19937 rng(5);
    for (auto& b : m.data()) b = static_cast<uint8_t>(rng());
    bad.push_back(m);
  }
  {
    auto m = good;  // truncated
    m.data().resize(m.data().size() / 2);
    bad.push_back(m);
  }
  {
    auto m = good;  // damaged entropy-coded data
    for (size_t i = m.data().size() / 3; i < m.data().size() / 3 + 200; ++i) m.data()[i] = 0xFF;
    bad.push_back(m);
  }
  {
    auto m = good;  // size in the message != size of the JPEG
    m.width(800);
    bad.push_back(m);
  }
  {
    auto m = good;  // empty
    m.data().clear();
    bad.push_back(m);
  }
  {
    auto m = good;  // not JPEG
    m.format("png");
    bad.push_back(m);
  }
  size_t i = 0;
  h = probe.wait_health(
      "viewer",
      [](const msg::Health& x) {
        return counter0(x, "frames_corrupt") >= 3 && counter0(x, "frames_bad_size") >= 2 &&
               counter0(x, "frames_bad_format") >= 1;
      },
      milliseconds(10000),
      [&] {
        auto m = bad[i++ % bad.size()];
        stereo_out->write(m);
        std::this_thread::sleep_for(milliseconds(15));
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer");
  EXPECT_TRUE(running(viewer)) << viewer.output();
  EXPECT_EQ(counter0(*h, "width"), 320u)
      << "the last good frame (320x240) is kept, not the 640x480 damaged ones";
  // Only damaged frames: the stream is stale and says why.
  h = probe.wait_health(
      "viewer", [](const msg::Health& x) { return x.status() == msg::STATUS_STALE; },
      milliseconds(5000),
      [&] {
        auto m = bad[0];
        stereo_out->write(m);
        std::this_thread::sleep_for(milliseconds(15));
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer");
  EXPECT_NE(h->last_error().find("stream stale"), std::string::npos) << h->last_error();
  EXPECT_NE(h->last_error().find("corrupt JPEG"), std::string::npos) << h->last_error();
  EXPECT_GE(counter0(*h, "stale_events"), 1u);

  // Good frames again: fresh.
  h = probe.wait_health(
      "viewer", [](const msg::Health& x) { return x.status() == msg::STATUS_OK; },
      milliseconds(5000), send_good);
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer");
  expect_clean_exit(viewer, "viewer");
  const auto j = read_json(stats);
  ASSERT_TRUE(j.has_value());
  EXPECT_GE((*j)["totals"]["corrupt"].get<uint64_t>(), 3u);
  EXPECT_GE((*j)["totals"]["bad_size"].get<uint64_t>(), 2u);
  EXPECT_GE((*j)["totals"]["stale_events"].get<uint64_t>(), 1u);
  EXPECT_EQ((*j)["last_frame"]["width"].get<int>(), 320);
  std::filesystem::remove(stats);
}

// ---- a camera that disappears ----

TEST(CameraVanishesTest, SplitterAndViewerReportStaleKeepRunningAndRecover) {
  Probe probe(test::domain_for(), unique_namespace("vanish"));
  test::Process viewer(
      probe.args(VIEWER_EXE, {"--set", "display.mode=headless", "--set", "stale_timeout_s=0.5"}),
      {}, true);
  test::Process splitter(probe.args(VIDEO_SPLITTER_EXE, {"--set", "stale_timeout_s=0.5"}), {},
                         true);
  // Cyclone for the camera: SIGKILL leaves no shared-memory segments behind.
  auto camera = std::make_unique<test::Process>(
      probe.args(CAMERA_GATEWAY_EXE, {"--set", "width=320", "--set", "height=240"}, "cyclone"),
      std::vector<std::string>{}, true);
  auto h = probe.wait_health(
      "viewer",
      [](const msg::Health& x) {
        return x.status() == msg::STATUS_OK && counter0(x, "frames_decoded") > 5;
      },
      milliseconds(15000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer") << "\n" << camera->output();
  const uint64_t decoded_before = counter0(*h, "frames_decoded");

  camera->signal(SIGKILL);
  ASSERT_TRUE(camera->wait(milliseconds(3000)).has_value());
  h = probe.wait_health(
      "viewer", [](const msg::Health& x) { return x.status() == msg::STATUS_STALE; },
      milliseconds(5000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer");
  EXPECT_NE(h->last_error().find("stream stale"), std::string::npos) << h->last_error();
  EXPECT_NE(h->last_error().find("showing the last good frame"), std::string::npos)
      << h->last_error();
  EXPECT_EQ(counter0(*h, "width"), 1280u);
  const auto s = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return x.status() == msg::STATUS_STALE; },
      milliseconds(5000));
  ASSERT_TRUE(s.has_value()) << probe.last_of("video_splitter");
  EXPECT_NE(s->last_error().find("no valid camera frame"), std::string::npos) << s->last_error();
  EXPECT_TRUE(running(viewer));
  EXPECT_TRUE(running(splitter));

  // The camera comes back: frames flow again.
  camera = std::make_unique<test::Process>(
      probe.args(CAMERA_GATEWAY_EXE, {"--set", "width=320", "--set", "height=240"}, "cyclone"),
      std::vector<std::string>{}, true);
  h = probe.wait_health(
      "viewer",
      [&](const msg::Health& x) {
        return x.status() == msg::STATUS_OK && counter0(x, "frames_decoded") > decoded_before + 5;
      },
      milliseconds(15000));
  ASSERT_TRUE(h.has_value()) << probe.last_of("viewer");
  expect_clean_exit(*camera, "camera_gateway");
  expect_clean_exit(splitter, "video_splitter");
  expect_clean_exit(viewer, "viewer");
}

// ---- adaptation through the viewer's Health ----

TEST(AdaptationTest, SplitterLowersQualityWhenAViewerReportsLossAndRecoversWhenItStops) {
  Probe probe(test::domain_for(), unique_namespace("adapt"));
  auto stereo_in =
      probe.participant->reader<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  auto health_out =
      probe.participant->writer<msg::Health>("mimic/health", dds::Qos::state_latched());
  test::Process splitter(
      probe.args(VIDEO_SPLITTER_EXE,
                 {"--set", "adaptive.hold_s=0.2", "--set", "adaptive.recover_s=0.5", "--set",
                  "adaptive.retry_s=60", "--set", "adaptive.min_frames=30"}),
      {}, true);
  test::Process camera(
      probe.args(CAMERA_GATEWAY_EXE, {"--set", "width=320", "--set", "height=240"}), {}, true);
  ASSERT_TRUE(wait_sample<msg::CompressedImage>(
      *stereo_in, [](const auto& m) { return m.quality() == 80; }, milliseconds(10000)))
      << splitter.output();

  // A "viewer" whose loss falls as the splitter steps down (size-dependent loss), 30 frames per
  // report.
  msg::Health fake;
  fake.node_name("viewer");
  fake.instance("fake_viewer");
  fake.host("probe");
  fake.pid(4242);
  fake.state(msg::LIFECYCLE_ACTIVE);
  uint64_t rx = 0, lost = 0;
  auto report = [&](uint64_t drx, uint64_t dlost) {
    rx += drx;
    lost += dlost;
    fake.counters().clear();
    msg::Counter a, b;
    a.name("frames_received");
    a.value(rx);
    b.name("frames_lost");
    b.value(lost);
    fake.counters().push_back(a);
    fake.counters().push_back(b);
    health_out->write(fake);
    std::this_thread::sleep_for(milliseconds(100));
  };
  uint64_t pct = 60;
  auto h = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return counter0(x, "adapt_level") >= 2; },
      milliseconds(10000),
      [&] {
        report(100 - pct, pct);
        pct = std::max<uint64_t>(pct - 3, 20);
      });
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");
  EXPECT_LT(counter0(*h, "quality"), 80u);
  EXPECT_GE(counter0(*h, "viewer_loss_permille"), 150u);
  h = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return x.status() == msg::STATUS_DEGRADED; },
      milliseconds(5000), [&] { report(19, 1); });  // 5 %: between the thresholds
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");
  EXPECT_NE(h->last_error().find("adapted to viewer loss"), std::string::npos) << h->last_error();
  // The published frames say which quality they were encoded with.
  ASSERT_TRUE(wait_sample<msg::CompressedImage>(
      *stereo_in, [](const auto& m) { return m.quality() < 80; }, milliseconds(5000)));

  // No more loss: back to the configured quality.
  h = probe.wait_health(
      "video_splitter", [](const msg::Health& x) { return counter0(x, "adapt_level") == 0; },
      milliseconds(15000), [&] { report(30, 0); });
  ASSERT_TRUE(h.has_value()) << probe.last_of("video_splitter");
  EXPECT_EQ(counter0(*h, "quality"), 80u);
  EXPECT_GE(counter0(*h, "adapt_steps_up"), 2u);
  expect_clean_exit(camera, "camera_gateway");
  expect_clean_exit(splitter, "video_splitter");
}

}  // namespace
}  // namespace mimic::video_test
