// libFuzzer target: untrusted bytes into the MVN parser and decoder (build preset "fuzz").
// Each input is used twice: as one datagram (parse_datagram + Decoder::feed), and as a stream of
// datagrams, each prefixed by a 2-byte big-endian length, fed to one Decoder with a clock that
// advances 1 ms per datagram, so split-sample reassembly, the pending table, timeouts and the
// sample-counter windows all see hostile input. Invariants of the output are checked too.
#include <cstddef>
#include <cstdint>

#include "mimic/mvn_gateway/decoder.hpp"

namespace {
using namespace mimic::mvn_gateway;

void check(const Decoder& d, Decoder::Result r) {
  if (r.outcome != Decoder::Outcome::pose) return;
  const PoseSample& p = d.pose();
  const size_t n = p.segments.size() + p.props.size() + p.fingers.size();
  if (p.segments.empty() || p.segments.size() > kBodySegments || p.props.size() > kMaxProps ||
      (p.fingers.size() != 0 && p.fingers.size() != kFingerSegments) || n > 67) {
    __builtin_trap();
  }
  int32_t prev = 0;
  for (const auto* v : {&p.segments, &p.props, &p.fingers}) {
    for (const auto& s : *v) {
      if (s.id <= prev || s.id > static_cast<int32_t>(n)) __builtin_trap();  // unique, in range
      prev = s.id;
    }
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Datagram dg;
  (void)parse_datagram(data, size, Limits{}, dg);

  DecoderConfig cfg;
  cfg.max_pending = 8;
  cfg.max_pending_bytes = 1 << 16;
  cfg.reassembly_timeout_ns = 5'000'000;
  Decoder dec(cfg);
  check(dec, dec.feed(data, size, 0, 0));
  size_t pos = 0;
  int64_t t = 0;
  while (pos + 2 <= size) {
    size_t n = static_cast<size_t>((data[pos] << 8) | data[pos + 1]);
    pos += 2;
    if (n > size - pos) n = size - pos;
    t += 1'000'000;
    check(dec, dec.feed(data + pos, n, t, t));
    pos += n;
  }
  const auto& c = dec.counters();
  if (c.samples + c.messages > c.datagrams) __builtin_trap();
  return 0;
}
