// libFuzzer target: the OpenPose --write_json parser on arbitrary bytes. It must never crash,
// hang or leak, and whatever it accepts must have the documented shape.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "mimic/rgbd_gateway/openpose_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = mimic::rgbd_gateway::parse_openpose_json(text);
  if (r) {
    if (r->body_model != "BODY_25" && r->body_model != "COCO_18") std::abort();
    for (const auto& p : r->people) {
      const size_t n = p.body().size();
      if (n != 0 && n != 25 && n != 18) std::abort();
      if (!p.left_hand().empty() && p.left_hand().size() != 21) std::abort();
      if (!p.right_hand().empty() && p.right_hand().size() != 21) std::abort();
      for (const auto& k : p.body()) {
        if (!(k.confidence() >= 0.0f && k.confidence() <= 1.0f)) std::abort();
      }
    }
  }
  (void)mimic::rgbd_gateway::frame_index(text);
  return 0;
}
