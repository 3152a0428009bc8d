#include "mimic/video/pattern.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace mimic::video {
namespace {

constexpr int kPayloadBytes = 12;  // stamp 8 + frame 4, big endian

std::array<uint8_t, kMarkerBits / 8> pack(const MarkerPayload& p) {
  std::array<uint8_t, kMarkerBits / 8> b{};
  const auto s = static_cast<uint64_t>(p.stamp_ns);
  for (int i = 0; i < 8; ++i) b[static_cast<size_t>(i)] = static_cast<uint8_t>(s >> (56 - 8 * i));
  for (int i = 0; i < 4; ++i)
    b[static_cast<size_t>(8 + i)] = static_cast<uint8_t>(p.frame >> (24 - 8 * i));
  const uint16_t crc = crc16(b.data(), kPayloadBytes);
  b[12] = static_cast<uint8_t>(crc >> 8);
  b[13] = static_cast<uint8_t>(crc & 0xff);
  return b;
}

int to_px(double fraction, int size) {
  return std::clamp(static_cast<int>(std::lround(fraction * size)), 0, size);
}

void fill_row(uint8_t* row, int x0, int x1, Rgb c) {
  for (int x = x0; x < x1; ++x) {
    row[3 * x + 0] = c.b;
    row[3 * x + 1] = c.g;
    row[3 * x + 2] = c.r;
  }
}

}  // namespace

uint16_t crc16(const uint8_t* data, size_t n) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) {
    crc = static_cast<uint16_t>(crc ^ (data[i] << 8));
    for (int b = 0; b < 8; ++b) {
      crc = (crc & 0x8000) != 0 ? static_cast<uint16_t>((crc << 1) ^ 0x1021)
                                : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

void draw_test_pattern(uint8_t* bgr, int width, int height, size_t step,
                       const MarkerPayload& payload) {
  if (bgr == nullptr || width <= 0 || height <= 0) return;
  const int left_end = to_px(kLeftZoneEnd, width);
  const int right_start = to_px(kRightZoneStart, width);
  // Background: the three zones, row by row (first row drawn, then copied).
  fill_row(bgr, 0, left_end, kLeftColor);
  fill_row(bgr, left_end, right_start, kMiddleColor);
  fill_row(bgr, right_start, width, kRightColor);
  for (int y = 1; y < height; ++y)
    std::memcpy(bgr + static_cast<size_t>(y) * step, bgr, static_cast<size_t>(width) * 3);

  // Marker cells.
  const auto bytes = pack(payload);
  const int mx0 = to_px(kMarkerBox.x0, width), mx1 = to_px(kMarkerBox.x1, width);
  const int my0 = to_px(kMarkerBox.y0, height), my1 = to_px(kMarkerBox.y1, height);
  for (int r = 0; r < kMarkerRows; ++r) {
    const int y0 = my0 + (my1 - my0) * r / kMarkerRows;
    const int y1 = my0 + (my1 - my0) * (r + 1) / kMarkerRows;
    for (int c = 0; c < kMarkerCols; ++c) {
      const int bit = r * kMarkerCols + c;
      const bool one = ((bytes[static_cast<size_t>(bit / 8)] >> (7 - bit % 8)) & 1) != 0;
      const uint8_t v = one ? 255 : 0;
      const int x0 = mx0 + (mx1 - mx0) * c / kMarkerCols;
      const int x1 = mx0 + (mx1 - mx0) * (c + 1) / kMarkerCols;
      for (int y = y0; y < y1; ++y) {
        std::memset(bgr + static_cast<size_t>(y) * step + static_cast<size_t>(x0) * 3, v,
                    static_cast<size_t>(x1 - x0) * 3);
      }
    }
  }

  // A block that moves with the frame number (for people looking at it; not decoded).
  const int by0 = to_px(0.80, height), by1 = to_px(0.88, height);
  const int span = right_start - left_end;
  const int bw = std::max(1, span / 10);
  const int bx0 =
      left_end + static_cast<int>(static_cast<int64_t>(payload.frame % 30) * (span - bw) / 29);
  for (int y = by0; y < by1; ++y) {
    std::memset(bgr + static_cast<size_t>(y) * step + static_cast<size_t>(bx0) * 3, 235,
                static_cast<size_t>(bw) * 3);
  }
}

std::optional<MarkerPayload> decode_marker(const ImageRef& img, const Box& box) {
  if (img.data == nullptr || (img.channels != 3 && img.channels != 1)) return std::nullopt;
  const double mx0 = box.x0 * img.width, mx1 = box.x1 * img.width;
  const double my0 = box.y0 * img.height, my1 = box.y1 * img.height;
  if (mx0 < 0 || my0 < 0 || mx1 > img.width || my1 > img.height) return std::nullopt;
  const double cw = (mx1 - mx0) / kMarkerCols, ch = (my1 - my0) / kMarkerRows;
  if (cw < 2.0 || ch < 2.0) return std::nullopt;  // cells too small to read reliably
  const int ri = img.order == ChannelOrder::bgr ? 2 : 0, bi = 2 - ri;
  auto luma = [&](int x, int y) -> int {
    const uint8_t* p =
        img.data + static_cast<size_t>(y) * img.step + static_cast<size_t>(x) * img.channels;
    if (img.channels == 1) return p[0];
    return (p[ri] * 77 + p[1] * 150 + p[bi] * 29) >> 8;
  };
  std::array<uint8_t, kMarkerBits / 8> bytes{};
  for (int r = 0; r < kMarkerRows; ++r) {
    for (int c = 0; c < kMarkerCols; ++c) {
      // Mean of a 3 x 3 grid over the central half of the cell.
      int sum = 0;
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
          const double fx = mx0 + cw * (c + 0.25 + 0.25 * i);
          const double fy = my0 + ch * (r + 0.25 + 0.25 * j);
          const int x = std::clamp(static_cast<int>(fx), 0, img.width - 1);
          const int y = std::clamp(static_cast<int>(fy), 0, img.height - 1);
          sum += luma(x, y);
        }
      }
      if (sum / 9 >= 128) {
        const int bit = r * kMarkerCols + c;
        bytes[static_cast<size_t>(bit / 8)] =
            static_cast<uint8_t>(bytes[static_cast<size_t>(bit / 8)] | (1 << (7 - bit % 8)));
      }
    }
  }
  const uint16_t crc = static_cast<uint16_t>((bytes[12] << 8) | bytes[13]);
  if (crc != crc16(bytes.data(), kPayloadBytes)) return std::nullopt;
  MarkerPayload p;
  uint64_t s = 0;
  for (int i = 0; i < 8; ++i) s = (s << 8) | bytes[static_cast<size_t>(i)];
  p.stamp_ns = static_cast<int64_t>(s);
  uint32_t f = 0;
  for (int i = 0; i < 4; ++i) f = (f << 8) | bytes[static_cast<size_t>(8 + i)];
  p.frame = f;
  return p;
}

Box marker_box_in_eye(double eye_fraction, bool right_eye) {
  const double f = eye_fraction;
  const double off = right_eye ? 1.0 - f : 0.0;
  return Box{(kMarkerBox.x0 - off) / f, (kMarkerBox.x1 - off) / f, kMarkerBox.y0, kMarkerBox.y1};
}

}  // namespace mimic::video
