#include "mimic/mvn_gateway/decoder.hpp"

#include <algorithm>

namespace mimic::mvn_gateway {

namespace {
constexpr int64_t kMaxForwardJump = 1 << 20;  // a larger jump ahead is a restart, not a gap

bool is_pose(uint8_t type) {
  return type == static_cast<uint8_t>(MessageType::quaternion_pose) ||
         type == static_cast<uint8_t>(MessageType::euler_pose);
}
}  // namespace

uint64_t DecoderCounters::dropped_total() const {
  uint64_t n = 0;
  for (uint64_t d : dropped) n += d;
  return n;
}

const char* to_string(Decoder::Outcome o) {
  switch (o) {
    case Decoder::Outcome::pose: return "pose";
    case Decoder::Outcome::message: return "message";
    case Decoder::Outcome::partial: return "partial";
    case Decoder::Outcome::skipped: return "skipped";
    case Decoder::Outcome::duplicate: return "duplicate";
    case Decoder::Outcome::late: return "late";
    case Decoder::Outcome::dropped: return "dropped";
  }
  return "unknown";
}

// ---- sample-counter window ------------------------------------------------------------------

Decoder::Sequence::Verdict Decoder::Sequence::observe(uint32_t c, uint32_t restart_threshold,
                                                      DecoderCounters& counters) {
  auto reset = [&] {
    init_ = true;
    first_ = newest_ = c;
    window_ = 1;
  };
  if (!init_) {
    reset();
    return Verdict::next;
  }
  const int64_t diff = static_cast<int32_t>(c - newest_);  // wrap-around safe
  if (diff > 0) {
    if (diff > kMaxForwardJump) {
      reset();
      ++counters.restarts;
      return Verdict::restart;
    }
    counters.gaps += static_cast<uint64_t>(diff - 1);
    window_ = diff >= 64 ? 1 : (window_ << diff) | 1;
    newest_ = c;
    return Verdict::next;
  }
  if (diff == 0) {
    ++counters.duplicates;
    return Verdict::duplicate;
  }
  const int64_t back = -diff;
  if (back > static_cast<int64_t>(restart_threshold)) {
    reset();
    ++counters.restarts;
    return Verdict::restart;
  }
  if (back < 64) {
    const uint64_t bit = uint64_t{1} << back;
    if ((window_ & bit) != 0) {
      ++counters.duplicates;
      return Verdict::duplicate;
    }
    window_ |= bit;
    // a counter after the first one that was skipped: it was counted as a gap, now it arrived
    if (static_cast<int32_t>(c - first_) > 0 && counters.gaps > 0) --counters.gaps;
  }
  ++counters.out_of_order;
  return Verdict::late;
}

bool Decoder::Sequence::seen(uint32_t c) const {
  if (!init_) return false;
  const int64_t back = -static_cast<int64_t>(static_cast<int32_t>(c - newest_));
  if (back < 0 || back >= 64) return false;
  return (window_ & (uint64_t{1} << back)) != 0;
}

// ---- decoder --------------------------------------------------------------------------------

Decoder::Decoder(DecoderConfig cfg) : cfg_(cfg) {
  if (cfg_.max_pending == 0) cfg_.max_pending = 1;
  pending_.resize(cfg_.max_pending);
  characters_.resize(256);
}

Decoder::Result Decoder::drop(DropReason r) {
  ++counters_.dropped[static_cast<size_t>(r)];
  return {Outcome::dropped, r};
}

const CharacterState* Decoder::character(uint8_t id) const { return characters_[id].get(); }

std::vector<uint8_t> Decoder::characters() const {
  std::vector<uint8_t> out;
  for (size_t i = 0; i < characters_.size(); ++i) {
    if (characters_[i]) out.push_back(static_cast<uint8_t>(i));
  }
  return out;
}

size_t Decoder::pending() const {
  return static_cast<size_t>(
      std::count_if(pending_.begin(), pending_.end(), [](const Pending& p) { return p.active; }));
}

CharacterState& Decoder::state(uint8_t id) {
  auto& s = characters_[id];
  if (!s) {
    s = std::make_unique<CharacterState>();
    s->seen = true;
  }
  return *s;
}

Decoder::Sequence& Decoder::sequence(uint8_t character, uint8_t type) {
  return sequences_[static_cast<uint16_t>((character << 8) | type)];
}

Decoder::Result Decoder::feed(const uint8_t* data, size_t size, int64_t wall_ns, int64_t mono_ns) {
  ++counters_.datagrams;
  expire(mono_ns);
  auto h = parse_header(data, size, cfg_.limits);
  if (!h) return drop(h.error());
  if (!is_supported(h->type)) {
    ++counters_.unknown_type;
    return {Outcome::skipped, DropReason::too_short};
  }
  const uint8_t* payload = data + kHeaderSize;
  if (h->datagram_counter ==
      kLastDatagramBit) {  // the usual case: the whole sample in one datagram
    if (auto r = parse_payload(*h, h->item_count, payload, h->payload_size, cfg_.limits, scratch_);
        !r) {
      return drop(r.error());
    }
    if (is_pose(h->type) && h->item_count != h->pose_items())
      return drop(DropReason::item_count_mismatch);
    return complete(*h, scratch_, wall_ns, mono_ns, 1);
  }
  return add_part(*h, payload, wall_ns, mono_ns);
}

void Decoder::expire(int64_t mono_ns) {
  for (auto& p : pending_) {
    if (p.active && mono_ns - p.first_mono_ns > cfg_.reassembly_timeout_ns) {
      ++counters_.dropped[static_cast<size_t>(DropReason::incomplete)];
      release(p);
    }
  }
}

void Decoder::release(Pending& p) {
  pending_bytes_ -= p.bytes;
  p.active = false;
  p.have.fill(false);
  p.count = 0;
  p.bytes = 0;
  p.last_index = -1;
  p.parts.clear();
}

Decoder::Pending* Decoder::find_pending(const Header& h) {
  for (auto& p : pending_) {
    if (p.active && p.first.character_id == h.character_id && p.first.type == h.type &&
        p.first.sample_counter == h.sample_counter) {
      return &p;
    }
  }
  return nullptr;
}

Decoder::Pending* Decoder::new_pending(const Header& h, int64_t mono_ns) {
  Pending* slot = nullptr;
  for (auto& p : pending_) {
    if (!p.active) {
      slot = &p;
      break;
    }
  }
  if (slot == nullptr) {  // table full: the oldest unfinished sample goes
    slot = &*std::min_element(
        pending_.begin(), pending_.end(),
        [](const Pending& a, const Pending& b) { return a.first_mono_ns < b.first_mono_ns; });
    ++counters_.dropped[static_cast<size_t>(DropReason::too_many_pending)];
    release(*slot);
  }
  slot->active = true;
  slot->first = h;
  slot->first_mono_ns = mono_ns;
  return slot;
}

Decoder::Result Decoder::add_part(const Header& h, const uint8_t* payload, int64_t wall_ns,
                                  int64_t mono_ns) {
  // A part of a sample that already completed: a duplicate, never a new sample.
  if (sequence(h.character_id, h.type).seen(h.sample_counter))
    return drop(DropReason::duplicate_datagram);
  // Itemised parts are validated on their own before they are kept.
  if (item_size(h.type) != 0) {
    if (auto r = parse_payload(h, h.item_count, payload, h.payload_size, cfg_.limits, scratch_);
        !r) {
      return drop(r.error());
    }
  }
  Pending* p = find_pending(h);
  if (p == nullptr) {
    p = new_pending(h, mono_ns);
  } else if (p->first.time_code_ms != h.time_code_ms ||
             p->first.body_segment_count != h.body_segment_count ||
             p->first.prop_count != h.prop_count ||
             p->first.finger_segment_count != h.finger_segment_count) {
    release(*p);
    return drop(DropReason::inconsistent_parts);
  }
  const uint8_t idx = h.index();
  if (p->have[idx]) return drop(DropReason::duplicate_datagram);
  if (h.last()) {
    bool later_part = false;
    for (size_t j = idx + 1u; j < p->have.size(); ++j) later_part |= p->have[j];
    if ((p->last_index >= 0 && p->last_index != idx) || later_part) {
      release(*p);
      return drop(DropReason::bad_datagram_counter);
    }
    p->last_index = idx;
  } else if (p->last_index >= 0 && idx > p->last_index) {
    release(*p);
    return drop(DropReason::bad_datagram_counter);
  }
  // Bound the memory held by unfinished samples: evict the oldest others first.
  while (pending_bytes_ + h.payload_size > cfg_.max_pending_bytes) {
    Pending* oldest = nullptr;
    for (auto& q : pending_) {
      if (q.active && &q != p && (oldest == nullptr || q.first_mono_ns < oldest->first_mono_ns))
        oldest = &q;
    }
    if (oldest == nullptr) break;
    ++counters_.dropped[static_cast<size_t>(DropReason::too_many_pending)];
    release(*oldest);
  }
  Part part;
  part.index = idx;
  part.items = h.item_count;
  part.bytes.assign(payload, payload + h.payload_size);
  p->parts.push_back(std::move(part));
  p->have[idx] = true;
  ++p->count;
  p->bytes += h.payload_size;
  pending_bytes_ += h.payload_size;
  if (p->last_index < 0 || p->count != static_cast<size_t>(p->last_index) + 1)
    return {Outcome::partial, DropReason::too_short};

  // All parts are here: join them in index order and validate the whole sample.
  std::sort(p->parts.begin(), p->parts.end(),
            [](const Part& a, const Part& b) { return a.index < b.index; });
  joined_.clear();
  size_t items = 0;
  for (const auto& q : p->parts) {
    joined_.insert(joined_.end(), q.bytes.begin(), q.bytes.end());
    items += q.items;
  }
  Header whole = p->first;
  whole.datagram_counter = kLastDatagramBit;
  const auto datagrams = static_cast<uint8_t>(p->count);
  release(*p);
  if (auto r = parse_payload(whole, items, joined_.data(), joined_.size(), cfg_.limits, scratch_);
      !r) {
    return drop(r.error());
  }
  if (is_pose(whole.type) && items != whole.pose_items())
    return drop(DropReason::item_count_mismatch);
  return complete(whole, scratch_, wall_ns, mono_ns, datagrams);
}

Decoder::Result Decoder::complete(const Header& h, const Payload& payload, int64_t wall_ns,
                                  int64_t mono_ns, uint8_t datagrams) {
  const auto verdict =
      sequence(h.character_id, h.type).observe(h.sample_counter, cfg_.restart_threshold, counters_);
  if (verdict == Sequence::Verdict::duplicate) return {Outcome::duplicate, DropReason::too_short};
  if (verdict == Sequence::Verdict::late) return {Outcome::late, DropReason::too_short};
  if (datagrams > 1) ++counters_.split_samples;
  CharacterState& cs = state(h.character_id);
  if (h.type != static_cast<uint8_t>(MessageType::quaternion_pose)) {
    Payload& last = cs.last[h.type];
    last = payload;
    if (h.type == static_cast<uint8_t>(MessageType::meta_data)) {
      if (const std::string* name = payload.meta_data.find("name")) cs.name = *name;
    }
    ++counters_.messages;
    return {Outcome::message, DropReason::too_short};
  }
  pose_.character_id = h.character_id;
  pose_.sample_counter = h.sample_counter;
  pose_.time_code_ms = h.time_code_ms;
  pose_.receive_stamp_ns = wall_ns;
  pose_.datagrams = datagrams;
  pose_.segments.clear();
  pose_.props.clear();
  pose_.fingers.clear();
  const auto body = static_cast<int32_t>(h.body_segments());
  const int32_t props_end = body + h.prop_count;
  for (const auto& s : payload.quaternion) {
    if (s.id <= body) {
      pose_.segments.push_back(s);
    } else if (s.id <= props_end) {
      pose_.props.push_back(s);
    } else {
      pose_.fingers.push_back(s);
    }
  }
  auto by_id = [](const SegmentQuat& a, const SegmentQuat& b) { return a.id < b.id; };
  std::sort(pose_.segments.begin(), pose_.segments.end(), by_id);
  std::sort(pose_.props.begin(), pose_.props.end(), by_id);
  std::sort(pose_.fingers.begin(), pose_.fingers.end(), by_id);
  ++counters_.samples;
  ++cs.samples;
  cs.last_sample_mono_ns = mono_ns;
  cs.last_sample_counter = h.sample_counter;
  return {Outcome::pose, DropReason::too_short};
}

}  // namespace mimic::mvn_gateway
