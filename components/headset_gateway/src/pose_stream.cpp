#include "mimic/headset_gateway/pose_stream.hpp"

#include <cmath>

namespace mimic::headset_gateway {

void PoseStream::reject(uint64_t& counter, int64_t now_mono_ns) {
  ++counter;
  last_rejected_mono_ns_ = now_mono_ns;
}

void PoseStream::count_bad_source(int64_t now_mono_ns) {
  update(now_mono_ns);
  ++c_.datagrams;
  reject(c_.bad_source, now_mono_ns);
}

std::optional<HeadSample> PoseStream::on_datagram(std::span<const uint8_t> datagram,
                                                  int64_t recv_wall_ns, int64_t recv_mono_ns) {
  update(recv_mono_ns);
  ++c_.datagrams;
  const auto packet = decode_packet(datagram);
  if (!packet) {
    switch (packet.error()) {
      case PacketError::kSize: reject(c_.bad_size, recv_mono_ns); break;
      case PacketError::kMagic: reject(c_.bad_magic, recv_mono_ns); break;
      case PacketError::kVersion: reject(c_.bad_version, recv_mono_ns); break;
      case PacketError::kHeader: reject(c_.bad_header, recv_mono_ns); break;
      case PacketError::kNonFinite: reject(c_.non_finite, recv_mono_ns); break;
    }
    return std::nullopt;
  }
  const auto& o = packet->orientation_wxyz;
  Quat q{o[0], o[1], o[2], o[3]};
  const double n = norm(q);
  if (!(n > 0) || std::fabs(n - 1.0) > opt_.unit_tolerance) {
    reject(c_.non_unit, recv_mono_ns);
    return std::nullopt;
  }

  // Sequence: accept the first packet, a fresh start after staleness, and anything ahead.
  const uint32_t seq = packet->sequence;
  if (have_last_ && !stale(recv_mono_ns)) {
    const uint32_t ahead = seq - last_seq_;  // modulo 2^32: wraps correctly
    const uint32_t behind = last_seq_ - seq;
    if (ahead == 0) {
      reject(c_.seq_duplicate, recv_mono_ns);
      return std::nullopt;
    }
    if (behind <= kReorderWindow) {
      reject(c_.seq_out_of_order, recv_mono_ns);
      return std::nullopt;
    }
    if (ahead <= kMaxForwardJump) {
      c_.seq_missing += ahead - 1;
    } else {
      ++c_.seq_restart;
    }
  }
  have_last_ = true;
  last_seq_ = seq;

  if (std::fabs(n - 1.0) > 1e-6) {
    ++c_.normalised;
    q = {q.w / n, q.x / n, q.y / n, q.z / n};
  }
  HeadSample s;
  s.orientation = to_operator(q, packet->frame);
  s.position_valid = packet->has_position;
  if (packet->has_position) {
    const auto& p = packet->position_xyz;
    s.position = to_operator(Vec3{p[0], p[1], p[2]}, packet->frame);
  }
  s.source_stamp_ns =
      opt_.use_sender_stamp && packet->timestamp_ns != 0 ? packet->timestamp_ns : recv_wall_ns;
  s.sequence = seq;
  ++c_.accepted;
  last_accepted_mono_ns_ = recv_mono_ns;
  was_stale_ = false;
  return s;
}

bool PoseStream::stale(int64_t now_mono_ns) const {
  return last_accepted_mono_ns_ == 0 ||
         now_mono_ns - last_accepted_mono_ns_ > opt_.stale_timeout_ns;
}

void PoseStream::update(int64_t now_mono_ns) {
  const bool s = stale(now_mono_ns);
  if (s && !was_stale_) ++c_.stale_events;
  was_stale_ = s;
}

}  // namespace mimic::headset_gateway
