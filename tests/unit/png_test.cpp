// mimic::png (libpng) against OpenCV's imgcodecs as an independent codec: what one writes the
// other reads, sample for sample, in every supported layout; broken and forged files are errors.
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "mimic/core/png.hpp"

namespace mimic {
namespace {

std::vector<uint8_t> random_bytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>(rng());
  return v;
}

cv::Mat opencv_decode(const std::vector<uint8_t>& png) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<uint8_t*>(png.data())),
      cv::IMREAD_UNCHANGED);
}

TEST(PngTest, RgbWithRowPaddingRoundTripsAndOpenCvReadsTheSamePixels) {
  const int w = 37, h = 23;
  const size_t stride = w * 3 + 5;  // padded rows: only w * 3 bytes of each are pixels
  const auto px = random_bytes(stride * h, 1);
  auto bytes = png::encode({px.data(), w, h, stride, 3, 8});
  ASSERT_TRUE(bytes) << bytes.error().message;
  auto img = png::decode(bytes->data(), bytes->size());
  ASSERT_TRUE(img) << img.error().message;
  EXPECT_EQ(img->width, w);
  EXPECT_EQ(img->height, h);
  EXPECT_EQ(img->channels, 3);
  EXPECT_EQ(img->bit_depth, 8);
  const cv::Mat cv_img = opencv_decode(*bytes);
  ASSERT_EQ(cv_img.type(), CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const uint8_t want = px[y * stride + x * 3 + c];
        ASSERT_EQ(img->pixels[img->stride() * y + x * 3 + c], want) << x << "," << y;
        ASSERT_EQ(cv_img.at<cv::Vec3b>(y, x)[2 - c], want) << "OpenCV is BGR";
      }
}

TEST(PngTest, SixteenBitGreyIsExactBothWaysIncludingTheByteOrder) {
  const int w = 64, h = 9;
  std::vector<uint16_t> depth(w * h);
  std::mt19937 rng(2);
  for (auto& d : depth) d = static_cast<uint16_t>(rng());
  depth[0] = 0;
  depth[1] = 65535;
  depth[2] = 256;  // 0x0100: a swapped byte order would read 1
  auto bytes = png::encode({reinterpret_cast<const uint8_t*>(depth.data()), w, h, w * 2, 1, 16});
  ASSERT_TRUE(bytes) << bytes.error().message;
  const cv::Mat cv_img = opencv_decode(*bytes);
  ASSERT_EQ(cv_img.type(), CV_16UC1);
  for (int i = 0; i < w * h; ++i) ASSERT_EQ(cv_img.at<uint16_t>(i / w, i % w), depth[i]) << i;
  // and what OpenCV writes, png::decode reads
  std::vector<uint8_t> theirs;
  ASSERT_TRUE(cv::imencode(".png", cv_img, theirs));
  auto img = png::decode(theirs.data(), theirs.size());
  ASSERT_TRUE(img) << img.error().message;
  ASSERT_EQ(img->bit_depth, 16);
  ASSERT_EQ(img->channels, 1);
  ASSERT_EQ(img->pixels.size(), depth.size() * 2);
  EXPECT_EQ(std::memcmp(img->pixels.data(), depth.data(), img->pixels.size()), 0);
}

TEST(PngTest, GreyGreyAlphaAndRgbaRoundTrip) {
  for (int channels : {1, 2, 4}) {
    for (int depth : {8, 16}) {
      const int w = 11, h = 7;
      const size_t stride = static_cast<size_t>(w * channels * depth / 8);
      const auto px = random_bytes(stride * h, static_cast<uint32_t>(channels * 100 + depth));
      auto bytes = png::encode({px.data(), w, h, stride, channels, depth}, 9);
      ASSERT_TRUE(bytes) << bytes.error().message;
      auto img = png::decode(bytes->data(), bytes->size());
      ASSERT_TRUE(img) << img.error().message;
      EXPECT_EQ(img->channels, channels);
      EXPECT_EQ(img->bit_depth, depth);
      EXPECT_EQ(img->pixels, px) << channels << " channels, " << depth << " bits";
    }
  }
}

TEST(PngTest, OneBitGreyFromOpenCvIsExpandedToEightBits) {
  cv::Mat m(5, 17, CV_8UC1, cv::Scalar(0));
  m.at<uint8_t>(2, 3) = 255;
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", m, bytes, {cv::IMWRITE_PNG_BILEVEL, 1}));
  auto img = png::decode(bytes.data(), bytes.size());
  ASSERT_TRUE(img) << img.error().message;
  ASSERT_EQ(img->bit_depth, 8);
  ASSERT_EQ(img->channels, 1);
  EXPECT_EQ(img->pixels[2 * 17 + 3], 255);
  EXPECT_EQ(img->pixels[0], 0);
}

TEST(PngTest, NonPngTruncatedCorruptAndForgedFilesAreErrorsNotCrashes) {
  const auto px = random_bytes(40 * 30 * 3, 3);
  auto good = png::encode({px.data(), 40, 30, 120, 3, 8});
  ASSERT_TRUE(good);
  const std::string text = "{\"people\": []}";
  auto r = png::decode(reinterpret_cast<const uint8_t*>(text.data()), text.size());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not a PNG"), std::string::npos) << r.error().message;
  EXPECT_FALSE(png::decode(nullptr, 0));
  for (size_t n = 0; n < good->size(); n += 7)
    EXPECT_FALSE(png::decode(good->data(), n)) << "truncated to " << n;
  auto flipped = *good;
  flipped[flipped.size() / 2] ^= 0x5a;  // inside the image data: CRC / zlib error
  r = png::decode(flipped.data(), flipped.size());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cannot be decoded"), std::string::npos) << r.error().message;
  // A forged header (valid CRC) asking for 60000 x 60000 pixels: refused before any allocation.
  auto forged = *good;
  auto put32 = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) forged[at + i] = static_cast<uint8_t>(v >> (24 - 8 * i));
  };
  put32(16, 60000);  // IHDR data starts at 16: width, height
  put32(20, 60000);
  put32(29, static_cast<uint32_t>(crc32(0, forged.data() + 12, 17)));  // CRC over "IHDR" + 13 bytes
  r = png::decode(forged.data(), forged.size());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("limit"), std::string::npos) << r.error().message;
}

TEST(PngTest, EncodeRejectsLayoutsItCannotWriteAndWriteFileNamesThePath) {
  const auto px = random_bytes(300, 4);
  EXPECT_FALSE(png::encode({px.data(), 10, 10, 30, 5, 8})) << "5 channels";
  EXPECT_FALSE(png::encode({px.data(), 10, 10, 30, 3, 12})) << "12 bits";
  EXPECT_FALSE(png::encode({px.data(), 10, 10, 29, 3, 8})) << "stride below a row";
  EXPECT_FALSE(png::encode({nullptr, 10, 10, 30, 3, 8}));
  EXPECT_FALSE(png::encode({px.data(), 0, 10, 30, 3, 8}));
  EXPECT_FALSE(png::encode({px.data(), 10, 10, 30, 3, 8}, 10)) << "compression 10";
  const auto bad = png::write_file("/nonexistent-dir/x.png", {px.data(), 10, 10, 30, 3, 8});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("/nonexistent-dir/x.png"), std::string::npos)
      << bad.error().message;
  const auto dir =
      std::filesystem::temp_directory_path() / ("mimic_png_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(png::write_file(dir / "ok.png", {px.data(), 10, 10, 30, 3, 8}));
  auto back = png::read_file(dir / "ok.png");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->pixels, px);
  EXPECT_FALSE(png::read_file(dir / "missing.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mimic
