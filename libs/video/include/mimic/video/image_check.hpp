#pragma once
// Validation of an uncompressed image received from the network (ColorImage fields): a frame is
// used only when its encoding is known and width, height, step and data length agree.
#include <cstddef>
#include <cstdint>
#include <string>

namespace mimic::video {

enum class ImageFault { none, bad_encoding, bad_size };

struct ImageCheck {
  ImageFault fault = ImageFault::none;
  std::string reason;  // for logs and Health.last_error
  int channels = 0;    // 3 (bgr8, rgb8) or 1 (mono8)
  bool rgb = false;    // channel order rgb (else bgr)
  explicit operator bool() const { return fault == ImageFault::none; }
};

inline constexpr uint32_t kMaxImageSide = 8192;

// encoding bgr8 | rgb8 | mono8; 1 <= width, height <= kMaxImageSide; step >= width * channels;
// data_size == step * height.
ImageCheck check_raw_image(uint32_t width, uint32_t height, uint32_t step,
                           const std::string& encoding, size_t data_size);

}  // namespace mimic::video
