#pragma once
// The clock offset to the other host from probe round trips against a `mimic pong` there,
// NTP-style (docs/latency.md, "Clock offset"): the arithmetic only; the probes are sent by the
// subcommand. No DDS.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace mimic::latency {

// One answered probe.
struct OffsetSample {
  double rtt_ns;     // round trip on this host's monotonic clock
  double offset_ns;  // remote clock - local clock, exact when both legs take equally long
};
// t1 = probe sent (local wall clock), t2 = the pong's publish stamp of its reply (remote wall
// clock), t4 = reply taken (local wall clock): offset = t2 - (t1 + t4) / 2, wrong by at most
// RTT / 2.
OffsetSample offset_sample(int64_t t1_ns, double t2_ns, int64_t t4_ns, int64_t rtt_ns);

struct OffsetEstimate {
  bool ok = false;
  int sent = 0, answered = 0;
  double offset_ns = NAN;       // remote clock - local clock
  double uncertainty_ns = NAN;  // min RTT / 2: the true offset lies within offset +- this
  double rtt_min_ns = NAN, rtt_p50_ns = NAN;
  double spread_ns = NAN;  // max - min offset among the kept samples
  int64_t at_mono_ns = 0;
};
// The estimate from the answered probes of `sent`: the keep_fraction of them with the smallest
// round trip (at least one) are kept and the offset is their median; the uncertainty is the
// largest kept round trip / 2. Not ok when no probe was answered.
OffsetEstimate estimate_offset(std::vector<OffsetSample> got, int sent, double keep_fraction,
                               int64_t at_mono_ns);
// {"measured": false, "probes", "answered"} or, measured, also the figures in microseconds.
nlohmann::json to_json(const OffsetEstimate& e);

// The offset a run uses: the start's, or with an end measurement the mean of both, the
// uncertainty widened by half their difference, and the drift between them. NaN: not measured.
struct ClockCorrection {
  double offset_ns = NAN, uncertainty_ns = NAN, drift_us_per_s = NAN;
  bool measured() const { return std::isfinite(offset_ns); }
};
ClockCorrection combine_offsets(const OffsetEstimate& start, const OffsetEstimate& end);

}  // namespace mimic::latency
