#pragma once
// Validation of a stream of headset datagrams (packet.hpp): decoding, quaternion norm, sequence
// numbers and staleness. Pure logic: bytes and clock readings in, operator-frame samples and
// counters out.
#include <cstdint>
#include <optional>
#include <span>

#include "mimic/headset_gateway/frames.hpp"
#include "mimic/headset_gateway/packet.hpp"

namespace mimic::headset_gateway {

struct PoseStreamOptions {
  // A quaternion whose norm is within 1 +- unit_tolerance is normalised; further off it is dropped.
  double unit_tolerance = 0.01;
  // No accepted sample for this long: the stream is stale.
  int64_t stale_timeout_ns = 500'000'000;
  // Use the packet's timestamp_ns as source stamp (needs synchronised clocks); otherwise the
  // receive time. A packet without timestamp (0) always gets the receive time.
  bool use_sender_stamp = false;
};

// A sequence number this far behind the last accepted one is a late (reordered) packet and
// dropped; further behind, or more than kMaxForwardJump ahead, the sender has restarted and the
// stream resynchronises on it.
inline constexpr uint32_t kReorderWindow = 64;
inline constexpr uint32_t kMaxForwardJump = 1024;

struct PoseStreamCounters {
  uint64_t datagrams = 0;  // every datagram offered
  uint64_t accepted = 0;   // valid samples
  uint64_t bad_size = 0;
  uint64_t bad_magic = 0;
  uint64_t bad_version = 0;
  uint64_t bad_header = 0;
  uint64_t non_finite = 0;
  uint64_t non_unit = 0;          // norm outside tolerance (or zero): dropped
  uint64_t normalised = 0;        // norm within tolerance but not 1: accepted after normalising
  uint64_t bad_source = 0;        // sender address not allowed (counted by the caller)
  uint64_t seq_missing = 0;       // sequence numbers skipped (lost or never sent)
  uint64_t seq_duplicate = 0;     // same sequence as the last accepted one: dropped
  uint64_t seq_out_of_order = 0;  // behind the last accepted one: dropped
  uint64_t seq_restart = 0;       // sender restarted (large jump): resynchronised
  uint64_t stale_events = 0;      // transitions from fresh to stale
  uint64_t dropped() const {
    return bad_size + bad_magic + bad_version + bad_header + non_finite + non_unit + bad_source +
           seq_duplicate + seq_out_of_order;
  }
};

struct HeadSample {
  Quat orientation;  // operator frame, unit norm
  bool position_valid = false;
  Vec3 position;  // operator frame, metres
  int64_t source_stamp_ns = 0;
  uint32_t sequence = 0;
};

class PoseStream {
 public:
  explicit PoseStream(PoseStreamOptions options) : opt_(options) {}

  // One datagram received at recv_wall_ns (CLOCK_REALTIME) / recv_mono_ns (CLOCK_MONOTONIC).
  // Returns the validated sample in the operator frame, or nullopt (the reason is counted).
  std::optional<HeadSample> on_datagram(std::span<const uint8_t> datagram, int64_t recv_wall_ns,
                                        int64_t recv_mono_ns);
  // The caller rejected a datagram because of its sender address.
  void count_bad_source(int64_t now_mono_ns);

  // True when no sample was accepted within stale_timeout (or none ever was).
  bool stale(int64_t now_mono_ns) const;
  // Call periodically: counts fresh -> stale transitions.
  void update(int64_t now_mono_ns);
  // Monotonic time of the last rejected datagram (0 = never).
  int64_t last_rejected_mono_ns() const { return last_rejected_mono_ns_; }
  int64_t last_accepted_mono_ns() const { return last_accepted_mono_ns_; }
  const PoseStreamCounters& counters() const { return c_; }

 private:
  void reject(uint64_t& counter, int64_t now_mono_ns);
  PoseStreamOptions opt_;
  PoseStreamCounters c_;
  bool have_last_ = false;
  uint32_t last_seq_ = 0;
  int64_t last_accepted_mono_ns_ = 0;
  int64_t last_rejected_mono_ns_ = 0;
  bool was_stale_ = true;
};

}  // namespace mimic::headset_gateway
