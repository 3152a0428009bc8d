#include "mimic/video/jpeg.hpp"

#include <turbojpeg.h>

#include <string>

namespace mimic::video {
namespace {

int tj_format(PixelOrder o) {
  switch (o) {
    case PixelOrder::bgr: return TJPF_BGR;
    case PixelOrder::rgb: return TJPF_RGB;
    case PixelOrder::gray: return TJPF_GRAY;
  }
  return TJPF_BGR;
}

std::string tj_error(void* h) { return tjGetErrorStr2(static_cast<tjhandle>(h)); }

}  // namespace

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {}
JpegEncoder::~JpegEncoder() {
  if (handle_ != nullptr) tjDestroy(static_cast<tjhandle>(handle_));
}

Expected<size_t> JpegEncoder::encode(const uint8_t* pixels, int width, int height, size_t pitch,
                                     PixelOrder order, int quality, std::vector<uint8_t>& out,
                                     bool fast_dct) {
  if (handle_ == nullptr) return fail("TurboJPEG: cannot create a compressor");
  if (pixels == nullptr || width <= 0 || height <= 0) return fail("JPEG encode: empty image");
  if (quality < 1 || quality > 100)
    return fail("JPEG encode: quality " + std::to_string(quality) + " outside 1..100");
  const int samp = order == PixelOrder::gray ? TJSAMP_GRAY : TJSAMP_420;
  const unsigned long bound = tjBufSize(width, height, samp);
  if (bound == static_cast<unsigned long>(-1)) return fail("JPEG encode: image too large");
  out.resize(bound);
  unsigned char* buf = out.data();
  unsigned long size = bound;
  const int flags = TJFLAG_NOREALLOC | (fast_dct ? TJFLAG_FASTDCT : 0);
  if (tjCompress2(static_cast<tjhandle>(handle_), pixels, width, static_cast<int>(pitch), height,
                  tj_format(order), &buf, &size, samp, quality, flags) != 0) {
    return fail("JPEG encode: " + tj_error(handle_));
  }
  out.resize(size);
  return static_cast<size_t>(size);
}

JpegDecoder::JpegDecoder() : handle_(tjInitDecompress()) {}
JpegDecoder::~JpegDecoder() {
  if (handle_ != nullptr) tjDestroy(static_cast<tjhandle>(handle_));
}

Expected<JpegInfo> JpegDecoder::info(std::span<const uint8_t> jpeg) {
  if (handle_ == nullptr) return fail("TurboJPEG: cannot create a decompressor");
  if (jpeg.size() < 4) return fail("not a JPEG: " + std::to_string(jpeg.size()) + " bytes");
  JpegInfo i;
  int colorspace = 0;
  if (tjDecompressHeader3(static_cast<tjhandle>(handle_), jpeg.data(),
                          static_cast<unsigned long>(jpeg.size()), &i.width, &i.height,
                          &i.subsampling, &colorspace) != 0) {
    return fail("bad JPEG header: " + tj_error(handle_));
  }
  if (i.width <= 0 || i.height <= 0) return fail("bad JPEG header: empty image");
  return i;
}

Expected<void> JpegDecoder::decode(std::span<const uint8_t> jpeg, uint8_t* out, int width,
                                   int height, size_t pitch, PixelOrder order, bool fast_upsample) {
  if (handle_ == nullptr) return fail("TurboJPEG: cannot create a decompressor");
  const int flags =
      TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS | (fast_upsample ? TJFLAG_FASTUPSAMPLE : 0);
  if (tjDecompress2(static_cast<tjhandle>(handle_), jpeg.data(),
                    static_cast<unsigned long>(jpeg.size()), out, width, static_cast<int>(pitch),
                    height, tj_format(order), flags) != 0) {
    return fail("corrupt JPEG: " + tj_error(handle_));
  }
  return {};
}

}  // namespace mimic::video
