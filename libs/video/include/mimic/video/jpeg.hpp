#pragma once
// JPEG through libjpeg-turbo's TurboJPEG API: one encoder and one decoder handle each, reused
// for every frame. Used by video_splitter (encode) and viewer (decode). No DDS.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::video {

enum class PixelOrder { bgr, rgb, gray };

struct JpegInfo {
  int width = 0;
  int height = 0;
  int subsampling = 0;  // TJSAMP_*
};

class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  // Compresses width x height pixels (pitch bytes per row) into out (resized to the JPEG size).
  // quality 1..100; chroma 4:2:0 (grey for PixelOrder::gray); fast DCT when fast_dct.
  Expected<size_t> encode(const uint8_t* pixels, int width, int height, size_t pitch,
                          PixelOrder order, int quality, std::vector<uint8_t>& out,
                          bool fast_dct = true);

 private:
  void* handle_ = nullptr;
};

class JpegDecoder {
 public:
  JpegDecoder();
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Reads the header only: size and subsampling; an error for anything that is not a JPEG.
  Expected<JpegInfo> info(std::span<const uint8_t> jpeg);
  // Decompresses into out (width x height of the header, pitch bytes per row, 3 or 1 channels).
  // Any libjpeg warning (truncated or damaged data) is an error: a damaged frame is never shown.
  Expected<void> decode(std::span<const uint8_t> jpeg, uint8_t* out, int width, int height,
                        size_t pitch, PixelOrder order, bool fast_upsample = false);

 private:
  void* handle_ = nullptr;
};

}  // namespace mimic::video
