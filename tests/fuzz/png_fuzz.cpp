// Untrusted bytes into the PNG decoder (depth frames from disk): an error, never a crash, a hang
// or an allocation beyond the pixel limit. libpng itself is not instrumented, so the input goes in
// after the 8-byte signature (random bytes would almost never pass it): chunks are what is fuzzed.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "mimic/core/png.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> file(sizeof kSignature + size);
  std::memcpy(file.data(), kSignature, sizeof kSignature);
  if (size > 0) std::memcpy(file.data() + sizeof kSignature, data, size);
  auto img = mimic::png::decode(file.data(), file.size(), size_t{1} << 22);
  if (img && img->pixels.size() != img->stride() * static_cast<size_t>(img->height))
    __builtin_trap();
  return 0;
}
