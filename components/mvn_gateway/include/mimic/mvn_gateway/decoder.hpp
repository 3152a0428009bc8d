#pragma once
// The MVN stream decoder: validated datagrams in, complete samples out. It reassembles samples
// split over several datagrams per (character, message type, sample counter), tracks every
// character's sample counter (duplicates, gaps, out-of-order, sender restarts), and keeps the
// characters apart: a sample only ever updates its own character. Pure logic, no I/O; the caller
// passes the clocks, so tests are deterministic.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mimic/mvn_gateway/protocol.hpp"

namespace mimic::mvn_gateway {

struct DecoderConfig {
  Limits limits;
  int64_t reassembly_timeout_ns = 200'000'000;  // a split sample must complete within this
  size_t max_pending = 64;                      // split samples being reassembled at once
  size_t max_pending_bytes = 4u << 20;          // their payload bytes together
  // A sample counter this far behind a character's newest one means the sender restarted
  // (MVN restarts its counter at 0); the tracker then starts over instead of calling it late.
  uint32_t restart_threshold = 1000;
};

// Counters since construction. Health reports them one by one.
struct DecoderCounters {
  uint64_t datagrams = 0;      // fed to the decoder
  uint64_t samples = 0;        // complete, in-order quaternion pose samples (what is published)
  uint64_t messages = 0;       // complete, in-order samples of the other supported types
  uint64_t split_samples = 0;  // complete samples that arrived in more than one datagram
  uint64_t unknown_type =
      0;                    // well-formed datagrams of a type this decoder does not decode: skipped
  uint64_t duplicates = 0;  // complete samples whose counter was already seen
  uint64_t gaps = 0;        // sample counters never received (a late arrival fills its gap)
  uint64_t out_of_order = 0;  // samples older than the newest one: not emitted (newest wins)
  uint64_t restarts = 0;      // sender restarts detected (counter jumped back)
  std::array<uint64_t, kDropReasonCount> dropped{};
  uint64_t dropped_total() const;
  uint64_t dropped_of(DropReason r) const { return dropped[static_cast<size_t>(r)]; }
};

// One complete quaternion pose sample of one character.
struct PoseSample {
  uint8_t character_id = 0;
  uint32_t sample_counter = 0;
  uint32_t time_code_ms = 0;
  int64_t receive_stamp_ns = 0;       // wall clock when the datagram that completed it arrived
  uint8_t datagrams = 0;              // how many datagrams carried it
  std::vector<SegmentQuat> segments;  // body, ids 1..23, sorted by id
  std::vector<SegmentQuat> props;     // ids 24.., sorted
  std::vector<SegmentQuat> fingers;   // left hand then right hand, sorted
};

// What the decoder knows about one character.
struct CharacterState {
  bool seen = false;
  uint64_t samples = 0;             // quaternion pose samples emitted
  int64_t last_sample_mono_ns = 0;  // when the last one was emitted
  uint32_t last_sample_counter = 0;
  std::string name;  // from meta data (type 12) "name", if sent
  // The last complete, in-order payload of each supported type (index: type byte).
  std::map<uint8_t, Payload> last;
};

class Decoder {
 public:
  enum class Outcome {
    pose,       // a quaternion pose sample completed: pose() holds it
    message,    // another supported message completed (its payload: character(id)->last)
    partial,    // one part of a split sample was stored
    skipped,    // unknown type, skipped by its payload size
    duplicate,  // a complete sample that was already seen: not emitted
    late,       // a complete sample older than the newest one: not emitted
    dropped,    // invalid: see reason
  };
  struct Result {
    Outcome outcome = Outcome::dropped;
    DropReason reason = DropReason::too_short;  // meaningful only for dropped
  };

  explicit Decoder(DecoderConfig cfg = {});

  // Feeds one received datagram. wall_ns stamps the sample; mono_ns drives reassembly timeouts.
  Result feed(const uint8_t* data, size_t size, int64_t wall_ns, int64_t mono_ns);
  // Drops split samples that did not complete within the timeout (feed() calls it too).
  void expire(int64_t mono_ns);

  // The sample of the last Outcome::pose, valid until the next feed().
  const PoseSample& pose() const { return pose_; }
  const DecoderCounters& counters() const { return counters_; }
  // nullptr for a character never seen.
  const CharacterState* character(uint8_t id) const;
  // Ids of the characters seen so far, ascending.
  std::vector<uint8_t> characters() const;
  size_t pending() const;
  const DecoderConfig& config() const { return cfg_; }

 private:
  struct Part {
    uint8_t index = 0;
    uint8_t items = 0;
    std::vector<uint8_t> bytes;
  };
  struct Pending {
    bool active = false;
    Header first;  // header of the first part that arrived
    int64_t first_mono_ns = 0;
    int last_index = -1;  // index of the part flagged last, once seen
    std::array<bool, 128> have{};
    size_t count = 0;
    size_t bytes = 0;
    std::vector<Part> parts;
  };
  // Sample-counter window of one (character, type) stream.
  class Sequence {
   public:
    enum class Verdict { next, duplicate, late, restart };
    Verdict observe(uint32_t c, uint32_t restart_threshold, DecoderCounters& counters);
    bool seen(uint32_t c) const;

   private:
    bool init_ = false;
    uint32_t first_ = 0;
    uint32_t newest_ = 0;
    uint64_t window_ = 0;  // bit i: newest_ - i was received
  };

  Result drop(DropReason r);
  Result complete(const Header& h, const Payload& payload, int64_t wall_ns, int64_t mono_ns,
                  uint8_t datagrams);
  Result add_part(const Header& h, const uint8_t* payload, int64_t wall_ns, int64_t mono_ns);
  void release(Pending& p);
  Pending* find_pending(const Header& h);
  Pending* new_pending(const Header& h, int64_t mono_ns);
  Sequence& sequence(uint8_t character, uint8_t type);
  CharacterState& state(uint8_t id);

  DecoderConfig cfg_;
  DecoderCounters counters_;
  Payload scratch_;
  std::vector<uint8_t> joined_;
  PoseSample pose_;
  std::vector<Pending> pending_;
  size_t pending_bytes_ = 0;
  std::map<uint16_t, Sequence> sequences_;  // key: character << 8 | type
  std::vector<std::unique_ptr<CharacterState>> characters_;
};

const char* to_string(Decoder::Outcome o);

}  // namespace mimic::mvn_gateway
