#include "mimic/latency/clock_offset.hpp"
#include "mimic/core/clock.hpp"

#include <algorithm>

#include "mimic/latency/counting.hpp"

namespace mimic::latency {

OffsetSample offset_sample(int64_t t1_ns, double t2_ns, int64_t t4_ns, int64_t rtt_ns) {
  return {static_cast<double>(rtt_ns),
          t2_ns - (static_cast<double>(t1_ns) + static_cast<double>(t4_ns)) / 2};
}

OffsetEstimate estimate_offset(std::vector<OffsetSample> got, int sent, double keep_fraction,
                               int64_t at_mono_ns) {
  OffsetEstimate e;
  e.sent = sent;
  e.answered = static_cast<int>(got.size());
  e.at_mono_ns = at_mono_ns;
  if (got.empty()) return e;
  std::sort(got.begin(), got.end(),
            [](const OffsetSample& a, const OffsetSample& b) { return a.rtt_ns < b.rtt_ns; });
  std::vector<double> rtts;
  for (const auto& s : got) rtts.push_back(s.rtt_ns);
  const size_t keep = std::max<size_t>(
      1, std::min(got.size(),
                  static_cast<size_t>(std::ceil(keep_fraction * static_cast<double>(got.size())))));
  std::vector<double> offs;
  for (size_t i = 0; i < keep; ++i) offs.push_back(got[i].offset_ns);
  e.offset_ns = percentile(offs, 50);
  e.spread_ns =
      *std::max_element(offs.begin(), offs.end()) - *std::min_element(offs.begin(), offs.end());
  e.rtt_min_ns = got.front().rtt_ns;
  e.rtt_p50_ns = percentile(rtts, 50);
  // the kept samples' own bound: the worst of them is off by at most its RTT / 2
  e.uncertainty_ns = got[keep - 1].rtt_ns / 2;
  e.ok = true;
  return e;
}

nlohmann::json to_json(const OffsetEstimate& e) {
  if (!e.ok) return {{"measured", false}, {"probes", e.sent}, {"answered", e.answered}};
  return {{"measured", true},
          {"probes", e.sent},
          {"answered", e.answered},
          {"offset_us", e.offset_ns / 1e3},
          {"uncertainty_us", e.uncertainty_ns / 1e3},
          {"rtt_min_us", e.rtt_min_ns / 1e3},
          {"rtt_p50_us", e.rtt_p50_ns / 1e3},
          {"kept_spread_us", e.spread_ns / 1e3}};
}

ClockCorrection combine_offsets(const OffsetEstimate& start, const OffsetEstimate& end) {
  ClockCorrection c;
  if (!start.ok) return c;
  c.offset_ns = start.offset_ns;
  c.uncertainty_ns = start.uncertainty_ns;
  if (end.ok) {
    c.offset_ns = (start.offset_ns + end.offset_ns) / 2;
    c.uncertainty_ns = std::max(start.uncertainty_ns, end.uncertainty_ns) +
                       std::abs(end.offset_ns - start.offset_ns) / 2;
    const double dt = ns_to_seconds(end.at_mono_ns - start.at_mono_ns);
    if (dt > 0) c.drift_us_per_s = (end.offset_ns - start.offset_ns) / 1e3 / dt;
  }
  return c;
}

}  // namespace mimic::latency
