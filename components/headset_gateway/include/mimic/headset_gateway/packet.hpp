#pragma once
// The headset pose datagram (docs/devices.md, "Headset UDP packet"): for headsets whose SDK runs
// on another machine (a Quest app, a phone), one UDP datagram per pose sample.
//
//   offset size  field
//   0      4     magic "MIMH" (0x4D 0x49 0x4D 0x48)
//   4      1     version = 1
//   5      1     flags: bit 0 = position present; other bits must be 0
//   6      1     frame of the payload: 0 operator, 1 openxr, 2 unity (frames.hpp)
//   7      1     reserved = 0
//   8      4     sequence, uint32 (+1 per sample, wraps)
//   12     8     timestamp_ns, int64: sender CLOCK_REALTIME capture time (0 = unknown)
//   20     16    orientation w, x, y, z: float32, unit quaternion
//   36     12    position x, y, z: float32 metres (only when flags bit 0 is set)
//
// All fields little endian. Size is exactly 36 bytes (no position) or 48 (with position).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <tl/expected.hpp>

#include "mimic/headset_gateway/frames.hpp"

namespace mimic::headset_gateway {

inline constexpr std::array<uint8_t, 4> kPacketMagic{'M', 'I', 'M', 'H'};
inline constexpr uint8_t kPacketVersion = 1;
inline constexpr uint8_t kFlagPosition = 0x01;
inline constexpr size_t kPacketSize = 36;
inline constexpr size_t kPacketSizeWithPosition = 48;

struct Packet {
  uint32_t sequence = 0;
  int64_t timestamp_ns = 0;
  SourceFrame frame = SourceFrame::operator_;
  std::array<float, 4> orientation_wxyz{1, 0, 0, 0};
  bool has_position = false;
  std::array<float, 3> position_xyz{0, 0, 0};
};

// Why a datagram was rejected; each has its own health counter.
enum class PacketError {
  kSize,       // not 36/48 bytes, or the size disagrees with the position flag
  kMagic,      // not a mimic headset datagram
  kVersion,    // a version this gateway does not speak
  kHeader,     // unknown flag bits, unknown frame, reserved byte not 0
  kNonFinite,  // NaN or infinity in the orientation or position
};

const char* to_string(PacketError e);

// Strict decoder: any deviation from the layout above is an error (never a partial packet).
tl::expected<Packet, PacketError> decode_packet(std::span<const uint8_t> datagram);

// Encoder for senders and tests (position bytes only when has_position).
std::vector<uint8_t> encode_packet(const Packet& p);

}  // namespace mimic::headset_gateway
