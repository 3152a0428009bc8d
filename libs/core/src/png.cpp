#include "mimic/core/png.hpp"

#include <png.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <string>

namespace mimic::png {
namespace {

// libpng reports fatal errors through this callback, which must not return: it throws, and the
// owner of the png_struct (below) destroys it while the exception unwinds.
struct PngFailure {
  std::string message;
};
[[noreturn]] void on_error(png_structp, png_const_charp msg) {
  throw PngFailure{msg ? msg : "libpng error"};
}
void on_warning(png_structp, png_const_charp) {
}  // e.g. "iCCP: known incorrect sRGB profile": harmless

struct Writer {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~Writer() { png_destroy_write_struct(&png, &info); }
};
struct Reader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~Reader() { png_destroy_read_struct(&png, &info, nullptr); }
};

struct Source {
  const uint8_t* data;
  size_t size, pos;
};

int color_type_of(int channels) {
  switch (channels) {
    case 1: return PNG_COLOR_TYPE_GRAY;
    case 2: return PNG_COLOR_TYPE_GRAY_ALPHA;
    case 3: return PNG_COLOR_TYPE_RGB;
    case 4: return PNG_COLOR_TYPE_RGBA;
    default: return -1;
  }
}

}  // namespace

Expected<std::vector<uint8_t>> encode(const ImageView& v, int compression) {
  const int color = color_type_of(v.channels);
  if (color < 0) return fail("PNG: " + std::to_string(v.channels) + " channels (1 to 4 supported)");
  if (v.bit_depth != 8 && v.bit_depth != 16)
    return fail("PNG: bit depth " + std::to_string(v.bit_depth) + " (8 or 16)");
  if (v.width <= 0 || v.height <= 0 || v.data == nullptr) return fail("PNG: empty image");
  const size_t row = static_cast<size_t>(v.width) * static_cast<size_t>(v.channels) *
                     static_cast<size_t>(v.bit_depth / 8);
  if (v.stride < row)
    return fail("PNG: row stride " + std::to_string(v.stride) + " < " + std::to_string(row) +
                " bytes");
  if (compression < 0 || compression > 9) return fail("PNG: compression level must be 0..9");
  std::vector<uint8_t> out;
  try {
    Writer w;
    w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
    if (w.png == nullptr) return fail("PNG: out of memory");
    w.info = png_create_info_struct(w.png);
    if (w.info == nullptr) return fail("PNG: out of memory");
    png_set_write_fn(
        w.png, &out,
        [](png_structp p, png_bytep d, size_t n) {
          auto* o = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p));
          o->insert(o->end(), d, d + n);
        },
        nullptr);
    png_set_compression_level(w.png, compression);
    png_set_IHDR(w.png, w.info, static_cast<png_uint_32>(v.width),
                 static_cast<png_uint_32>(v.height), v.bit_depth, color, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(w.png, w.info);
    if (v.bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(w.png);
    for (int y = 0; y < v.height; ++y)
      png_write_row(w.png, const_cast<png_bytep>(v.data + static_cast<size_t>(y) * v.stride));
    png_write_end(w.png, nullptr);
  } catch (const PngFailure& e) {
    return fail("PNG encoding failed: " + e.message);
  }
  return out;
}

Expected<void> write_file(const std::filesystem::path& path, const ImageView& image,
                          int compression) {
  auto bytes = encode(image, compression);
  if (!bytes) return fail("'" + path.string() + "': " + bytes.error().message);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return fail("cannot write '" + path.string() + "'");
  f.write(reinterpret_cast<const char*>(bytes->data()),
          static_cast<std::streamsize>(bytes->size()));
  if (!f) return fail("cannot write '" + path.string() + "'");
  return {};
}

Expected<Image> decode(const uint8_t* bytes, size_t size, size_t max_pixels) {
  if (bytes == nullptr || size < 8 || png_sig_cmp(bytes, 0, 8) != 0) return fail("not a PNG file");
  Image img;
  try {
    Reader r;
    r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
    if (r.png == nullptr) return fail("PNG: out of memory");
    r.info = png_create_info_struct(r.png);
    if (r.info == nullptr) return fail("PNG: out of memory");
    Source src{bytes, size, 0};
    png_set_read_fn(r.png, &src, [](png_structp p, png_bytep d, size_t n) {
      auto* s = static_cast<Source*>(png_get_io_ptr(p));
      if (n > s->size - s->pos) png_error(p, "truncated file");
      std::memcpy(d, s->data + s->pos, n);
      s->pos += n;
    });
    png_set_user_limits(r.png, 1u << 20, 1u << 20);
    png_read_info(r.png, r.info);
    png_uint_32 w = 0, h = 0;
    int depth = 0, color = 0;
    png_get_IHDR(r.png, r.info, &w, &h, &depth, &color, nullptr, nullptr, nullptr);
    if (static_cast<uint64_t>(w) * h > max_pixels)
      return fail("PNG of " + std::to_string(w) + " x " + std::to_string(h) + " pixels (limit " +
                  std::to_string(max_pixels) + ")");
    if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
    if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(r.png);
    if (png_get_valid(r.png, r.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(r.png);
    if (depth == 16 && std::endian::native == std::endian::little) png_set_swap(r.png);
    png_set_interlace_handling(r.png);
    png_read_update_info(r.png, r.info);
    img.width = static_cast<int>(w);
    img.height = static_cast<int>(h);
    img.channels = png_get_channels(r.png, r.info);
    img.bit_depth = png_get_bit_depth(r.png, r.info);
    const size_t row = png_get_rowbytes(r.png, r.info);
    if (row != img.stride()) return fail("PNG: unexpected row size " + std::to_string(row));
    img.pixels.resize(row * h);
    std::vector<png_bytep> rows(h);
    for (png_uint_32 y = 0; y < h; ++y) rows[y] = img.pixels.data() + static_cast<size_t>(y) * row;
    png_read_image(r.png, rows.data());
    png_read_end(r.png, nullptr);
  } catch (const PngFailure& e) {
    return fail("PNG cannot be decoded: " + e.message);
  }
  return img;
}

Expected<Image> read_file(const std::filesystem::path& path, size_t max_pixels) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail("cannot open '" + path.string() + "'");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto img = decode(bytes.data(), bytes.size(), max_pixels);
  if (!img) return fail("'" + path.string() + "': " + img.error().message);
  return img;
}

}  // namespace mimic::png
