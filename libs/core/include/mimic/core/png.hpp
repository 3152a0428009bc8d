#pragma once
// PNG files in memory and on disk (libpng): 8- or 16-bit grey, grey + alpha, RGB and RGBA.
// Used for plots (mimic monitor / latency / train) and 16-bit depth images (rgbd_gateway), so that
// no component needs OpenCV's imgcodecs (which pulls GDAL and its dependency tree into an image).
//
//   mimic::png::ImageView v{pixels.data(), width, height, width * 3, 3, 8};
//   auto bytes = mimic::png::encode(v);               // Expected<std::vector<uint8_t>>
//   auto img = mimic::png::decode(bytes->data(), bytes->size());
//
// 16-bit samples are in host byte order in memory (PNG stores them big-endian on disk). Decoding
// expands palettes and grey below 8 bits to 8 bits, keeps 16 bits as 16 bits, and never applies a
// gamma or colour-space conversion: samples come out as stored (depth in mm stays exact).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::png {

struct ImageView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  size_t stride = 0;  // bytes per row
  int channels = 0;   // 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA
  int bit_depth = 8;  // 8 or 16
};

struct Image {
  int width = 0, height = 0;
  int channels = 0;
  int bit_depth = 8;
  std::vector<uint8_t> pixels;  // rows packed: width * channels * bit_depth / 8 bytes each
  size_t stride() const {
    return static_cast<size_t>(width) * static_cast<size_t>(channels) * (bit_depth / 8);
  }
  ImageView view() const { return {pixels.data(), width, height, stride(), channels, bit_depth}; }
};

// compression: zlib level 0 (none) .. 9 (smallest).
Expected<std::vector<uint8_t>> encode(const ImageView& image, int compression = 6);
Expected<void> write_file(const std::filesystem::path& path, const ImageView& image,
                          int compression = 6);

// Fails with a reason on anything that is not a complete, valid PNG, or on an image of more than
// max_pixels pixels (a guard against a forged header asking for gigabytes).
Expected<Image> decode(const uint8_t* bytes, size_t size, size_t max_pixels = size_t{1} << 27);
Expected<Image> read_file(const std::filesystem::path& path, size_t max_pixels = size_t{1} << 27);

}  // namespace mimic::png
