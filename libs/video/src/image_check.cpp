#include "mimic/video/image_check.hpp"

namespace mimic::video {

ImageCheck check_raw_image(uint32_t width, uint32_t height, uint32_t step,
                           const std::string& encoding, size_t data_size) {
  ImageCheck c;
  if (encoding == "bgr8") {
    c.channels = 3;
  } else if (encoding == "rgb8") {
    c.channels = 3;
    c.rgb = true;
  } else if (encoding == "mono8") {
    c.channels = 1;
  } else {
    c.fault = ImageFault::bad_encoding;
    c.reason = "unsupported encoding '" + encoding + "' (expected bgr8, rgb8 or mono8)";
    return c;
  }
  const std::string dims = std::to_string(width) + "x" + std::to_string(height);
  if (width == 0 || height == 0 || width > kMaxImageSide || height > kMaxImageSide) {
    c.fault = ImageFault::bad_size;
    c.reason = "image size " + dims + " outside 1.." + std::to_string(kMaxImageSide);
    return c;
  }
  const uint64_t min_step = static_cast<uint64_t>(width) * static_cast<uint64_t>(c.channels);
  if (step < min_step) {
    c.fault = ImageFault::bad_size;
    c.reason = "step " + std::to_string(step) +
               " < width * channels = " + std::to_string(min_step) + " (" + dims + " " + encoding +
               ")";
    return c;
  }
  const uint64_t need = static_cast<uint64_t>(step) * height;
  if (data_size != need) {
    c.fault = ImageFault::bad_size;
    c.reason = "data length " + std::to_string(data_size) +
               " != step * height = " + std::to_string(need) + " (" + dims + ", step " +
               std::to_string(step) + ")";
    return c;
  }
  return c;
}

}  // namespace mimic::video
