// libFuzzer: any bytes through the headset datagram validation. Accepted samples must be unit
// quaternions with finite components.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "mimic/headset_gateway/pose_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mimic::headset_gateway;
  static PoseStream stream{PoseStreamOptions{}};
  static int64_t t = 1'000'000'000;
  t += 1'000'000;
  const auto s = stream.on_datagram(std::span<const uint8_t>(data, size), t, t);
  if (s) {
    const double n = norm(s->orientation);
    if (!std::isfinite(n) || std::fabs(n - 1.0) > 2e-6) std::abort();
    if (!std::isfinite(s->position.x + s->position.y + s->position.z)) std::abort();
  }
  return 0;
}
