#pragma once
// A reader of X Window Dump files (`xwd -root`), for screenshots in tests. The format: a header
// of 25 big-endian CARD32 fields (XWDFileHeader), the window name (to header_size), ncolors
// 12-byte colour entries, then the pixels as a ZPixmap in the header's byte order. Only
// TrueColor ZPixmaps of 24 or 32 bits per pixel are read (what Xvfb -screen 0 WxHx24 makes).
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

namespace mimic::test {

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
};

struct Screenshot {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * 3 bytes per row
  Rgb8 at(int x, int y) const {
    const size_t i =
        (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

namespace detail {
inline uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
inline int shift_of(uint32_t mask) {
  int s = 0;
  while (mask != 0 && (mask & 1u) == 0) {
    mask >>= 1;
    ++s;
  }
  return s;
}
}  // namespace detail

// Parses XWD bytes; nullopt (with *error set) when the file is not a supported XWD.
inline std::optional<Screenshot> parse_xwd(const std::vector<uint8_t>& d,
                                           std::string* error = nullptr) {
  auto bad = [&](const std::string& e) -> std::optional<Screenshot> {
    if (error != nullptr) *error = e;
    return std::nullopt;
  };
  if (d.size() < 100) return bad("shorter than an XWD header");
  uint32_t h[25];
  for (int i = 0; i < 25; ++i) h[i] = detail::be32(d.data() + 4 * i);
  const uint32_t header_size = h[0], version = h[1], format = h[2], width = h[4], height = h[5];
  const uint32_t byte_order = h[7], bpp = h[11], bpl = h[12], visual = h[13];
  const uint32_t rmask = h[14], gmask = h[15], bmask = h[16], ncolors = h[19];
  if (version != 7) return bad("XWD version " + std::to_string(version) + " (expected 7)");
  if (format != 2) return bad("not a ZPixmap");
  if (bpp != 32 && bpp != 24) return bad("bits per pixel " + std::to_string(bpp));
  if (visual != 4 && visual != 5) return bad("not a TrueColor/DirectColor visual");
  if (width == 0 || height == 0 || width > 16384 || height > 16384) return bad("bad size");
  const uint64_t offset = uint64_t{header_size} + uint64_t{ncolors} * 12;
  if (offset + uint64_t{bpl} * height > d.size()) return bad("truncated pixel data");
  if (uint64_t{bpl} < uint64_t{width} * (bpp / 8)) return bad("bytes per line too small");
  Screenshot s;
  s.width = static_cast<int>(width);
  s.height = static_cast<int>(height);
  s.rgb.resize(static_cast<size_t>(width) * height * 3);
  const int rs = detail::shift_of(rmask), gs = detail::shift_of(gmask),
            bs = detail::shift_of(bmask);
  const uint32_t bytes = bpp / 8;
  for (uint32_t y = 0; y < height; ++y) {
    const uint8_t* row = d.data() + offset + uint64_t{bpl} * y;
    for (uint32_t x = 0; x < width; ++x) {
      const uint8_t* p = row + x * bytes;
      uint32_t v = 0;
      for (uint32_t k = 0; k < bytes; ++k) {
        const uint32_t byte = byte_order == 0 ? p[k] : p[bytes - 1 - k];  // 0 = LSBFirst
        v |= byte << (8 * k);
      }
      uint8_t* o = s.rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
      o[0] = static_cast<uint8_t>((v & rmask) >> rs);
      o[1] = static_cast<uint8_t>((v & gmask) >> gs);
      o[2] = static_cast<uint8_t>((v & bmask) >> bs);
    }
  }
  return s;
}

inline std::optional<Screenshot> read_xwd(const std::string& path, std::string* error = nullptr) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    if (error != nullptr) *error = "cannot open " + path;
    return std::nullopt;
  }
  std::vector<uint8_t> d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_xwd(d, error);
}

}  // namespace mimic::test
