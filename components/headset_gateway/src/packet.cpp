#include "mimic/headset_gateway/packet.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace mimic::headset_gateway {
namespace {

uint32_t load_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}
uint64_t load_u64(const uint8_t* p) {
  return static_cast<uint64_t>(load_u32(p)) | static_cast<uint64_t>(load_u32(p + 4)) << 32;
}
float load_f32(const uint8_t* p) { return std::bit_cast<float>(load_u32(p)); }

void store_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void store_u64(std::vector<uint8_t>& out, uint64_t v) {
  store_u32(out, static_cast<uint32_t>(v));
  store_u32(out, static_cast<uint32_t>(v >> 32));
}
void store_f32(std::vector<uint8_t>& out, float v) { store_u32(out, std::bit_cast<uint32_t>(v)); }

}  // namespace

const char* to_string(PacketError e) {
  switch (e) {
    case PacketError::kSize: return "size";
    case PacketError::kMagic: return "magic";
    case PacketError::kVersion: return "version";
    case PacketError::kHeader: return "header";
    case PacketError::kNonFinite: return "non_finite";
  }
  return "?";
}

tl::expected<Packet, PacketError> decode_packet(std::span<const uint8_t> d) {
  using tl::unexpected;
  if (d.size() < 8) return unexpected(PacketError::kSize);
  if (std::memcmp(d.data(), kPacketMagic.data(), kPacketMagic.size()) != 0) {
    return unexpected(PacketError::kMagic);
  }
  if (d[4] != kPacketVersion) return unexpected(PacketError::kVersion);
  const uint8_t flags = d[5];
  const bool has_position = (flags & kFlagPosition) != 0;
  if (d.size() != (has_position ? kPacketSizeWithPosition : kPacketSize)) {
    return unexpected(PacketError::kSize);
  }
  if ((flags & ~kFlagPosition) != 0 || d[6] > static_cast<uint8_t>(SourceFrame::unity) ||
      d[7] != 0) {
    return unexpected(PacketError::kHeader);
  }
  Packet p;
  p.frame = static_cast<SourceFrame>(d[6]);
  p.sequence = load_u32(&d[8]);
  p.timestamp_ns = static_cast<int64_t>(load_u64(&d[12]));
  for (size_t i = 0; i < 4; ++i) p.orientation_wxyz[i] = load_f32(&d[20 + 4 * i]);
  p.has_position = has_position;
  if (has_position) {
    for (size_t i = 0; i < 3; ++i) p.position_xyz[i] = load_f32(&d[36 + 4 * i]);
  }
  for (float v : p.orientation_wxyz) {
    if (!std::isfinite(v)) return unexpected(PacketError::kNonFinite);
  }
  for (float v : p.position_xyz) {
    if (!std::isfinite(v)) return unexpected(PacketError::kNonFinite);
  }
  return p;
}

std::vector<uint8_t> encode_packet(const Packet& p) {
  std::vector<uint8_t> out;
  out.reserve(kPacketSizeWithPosition);
  out.insert(out.end(), kPacketMagic.begin(), kPacketMagic.end());
  out.push_back(kPacketVersion);
  out.push_back(p.has_position ? kFlagPosition : 0);
  out.push_back(static_cast<uint8_t>(p.frame));
  out.push_back(0);
  store_u32(out, p.sequence);
  store_u64(out, static_cast<uint64_t>(p.timestamp_ns));
  for (float v : p.orientation_wxyz) store_f32(out, v);
  if (p.has_position) {
    for (float v : p.position_xyz) store_f32(out, v);
  }
  return out;
}

}  // namespace mimic::headset_gateway
