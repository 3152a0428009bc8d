#include "mimic/mvn_gateway/encoder.hpp"

#include <algorithm>
#include <cstring>

namespace mimic::mvn_gateway {

namespace {
constexpr size_t kMaxUdpPayload = 65507;
constexpr size_t kQuatItem = 32;
}  // namespace

void encode_header(uint8_t type, const SampleHeader& h, uint8_t datagram_counter,
                   uint8_t item_count, uint16_t payload_size, uint8_t* out) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::memcpy(out, "MXTP", 4);
  out[4] = static_cast<uint8_t>(kHex[type >> 4]);
  out[5] = static_cast<uint8_t>(kHex[type & 0xF]);
  be::put_u32(out + 6, h.sample_counter);
  out[10] = datagram_counter;
  out[11] = item_count;
  be::put_u32(out + 12, h.time_code_ms);
  out[16] = h.character_id;
  out[17] = h.body_segment_count;
  out[18] = h.prop_count;
  out[19] = h.finger_segment_count;
  be::put_u16(out + 20, 0);
  be::put_u16(out + 22, payload_size);
}

bool encode_quaternion_pose(const SampleHeader& h, const std::vector<SegmentQuat>& items,
                            size_t max_datagram_bytes, std::vector<std::vector<uint8_t>>& out) {
  const size_t max_bytes = std::clamp(max_datagram_bytes, kMinDatagramBytes, kMaxUdpPayload);
  // at most 255 items per datagram (the item count is one byte)
  const size_t per = std::min<size_t>((max_bytes - kHeaderSize) / kQuatItem, 255);
  const size_t n = items.empty() ? 1 : (items.size() + per - 1) / per;
  if (n > 128) return false;
  out.resize(n);
  for (size_t d = 0; d < n; ++d) {
    const size_t first = d * per;
    const size_t count = std::min(per, items.size() - std::min(items.size(), first));
    auto& buf = out[d];
    buf.resize(kHeaderSize + count * kQuatItem);
    const auto counter = static_cast<uint8_t>(d | (d + 1 == n ? kLastDatagramBit : 0));
    encode_header(static_cast<uint8_t>(MessageType::quaternion_pose), h, counter,
                  static_cast<uint8_t>(count), static_cast<uint16_t>(count * kQuatItem),
                  buf.data());
    uint8_t* p = buf.data() + kHeaderSize;
    for (size_t i = first; i < first + count; ++i, p += kQuatItem) {
      const auto& s = items[i];
      be::put_u32(p, static_cast<uint32_t>(s.id));
      for (size_t k = 0; k < 3; ++k) be::put_f32(p + 4 + 4 * k, s.position[k]);
      for (size_t k = 0; k < 4; ++k) be::put_f32(p + 16 + 4 * k, s.orientation[k]);
    }
  }
  return true;
}

}  // namespace mimic::mvn_gateway
