#pragma once
// The time-stamped test pattern (docs/video.md): a frame whose pixels carry its capture stamp and
// frame number as a grid of black/white cells, with different content on the left and right
// parts so that a screenshot can tell which part of the frame each eye of the stereo view shows.
//
//   x fraction:  0 ........ 0.2 ....................... 0.8 ........ 1
//                | red zone |  grey zone with the marker |  blue zone |
//
// The marker (16 x 7 cells, 112 bits: stamp_ns 64, frame 32, CRC-16 16) sits in
// x 0.25..0.75, y 0.30..0.70: inside the overlap of both eyes for any eye fraction >= 0.75, so
// either eye of a side-by-side view can be decoded. No OpenCV: plain pixel buffers.
#include <cstddef>
#include <cstdint>
#include <optional>

namespace mimic::video {

struct MarkerPayload {
  int64_t stamp_ns = 0;  // CLOCK_REALTIME capture stamp
  uint32_t frame = 0;    // frame number, from 0
  bool operator==(const MarkerPayload&) const = default;
};

// A rectangle in fractions of an image's width and height.
struct Box {
  double x0, x1, y0, y1;
};

inline constexpr double kLeftZoneEnd = 0.2;     // red zone: x in [0, 0.2)
inline constexpr double kRightZoneStart = 0.8;  // blue zone: x in [0.8, 1]
inline constexpr Box kMarkerBox{0.25, 0.75, 0.30, 0.70};
inline constexpr int kMarkerCols = 16;
inline constexpr int kMarkerRows = 7;
inline constexpr int kMarkerBits = kMarkerCols * kMarkerRows;  // 112

// Colours of the zones, RGB.
struct Rgb {
  uint8_t r, g, b;
};
inline constexpr Rgb kLeftColor{220, 40, 40};      // red
inline constexpr Rgb kRightColor{40, 40, 220};     // blue
inline constexpr Rgb kMiddleColor{110, 110, 110};  // grey

enum class ChannelOrder { bgr, rgb };

// A view of 8-bit interleaved pixels (3 channels; or 1 = grey, then order is ignored).
struct ImageRef {
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  size_t step = 0;  // bytes per row
  int channels = 3;
  ChannelOrder order = ChannelOrder::bgr;
};

// Draws the whole pattern into a bgr8 buffer of width x height (step bytes per row).
void draw_test_pattern(uint8_t* bgr, int width, int height, size_t step,
                       const MarkerPayload& payload);

// Reads the marker inside `box` (fractions of img) from cell centres; nullopt when the image is
// too small, or the CRC does not match (not the pattern, damaged, or too distorted).
std::optional<MarkerPayload> decode_marker(const ImageRef& img, const Box& box = kMarkerBox);

// Where the marker lies in one eye of a stereo view whose eyes show `eye_fraction` of the source
// width: the left eye x in [0, f], the right eye x in [1 - f, 1].
Box marker_box_in_eye(double eye_fraction, bool right_eye);

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF).
uint16_t crc16(const uint8_t* data, size_t n);

}  // namespace mimic::video
