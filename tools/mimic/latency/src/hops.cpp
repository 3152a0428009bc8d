#include "mimic/latency/hops.hpp"
#include "mimic/core/clock.hpp"

#include <cstdarg>
#include <cstdio>

#include "mimic/latency/stages.hpp"
#include "mimic/latency/summary.hpp"

namespace mimic::latency {
namespace {

__attribute__((format(printf, 1, 2))) std::string formatted(const char* f, ...) {
  va_list a;
  va_start(a, f);
  va_list b;
  va_copy(b, a);
  const int n = std::vsnprintf(nullptr, 0, f, a);
  va_end(a);
  std::string s(n > 0 ? static_cast<size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(s.data(), s.size() + 1, f, b);
  va_end(b);
  return s;
}

}  // namespace

void StageSamples::add(int64_t source_ns, int64_t stamp_ns, size_t max_sources) {
  ++samples;
  if (!first.accept(source_ns)) return;
  if (sources.size() >= max_sources) {
    ++overflow;
    return;
  }
  stamp_by_source.emplace(source_ns, stamp_ns);
  sources.push_back(source_ns);
}

std::vector<Hop> compute_hops(const std::vector<StageSamples>& stages, const HopOptions& o) {
  std::vector<Hop> hops;
  auto host_of_source = [&](const std::string& path) {
    return path == "control" ? o.control_source_host : o.video_source_host;
  };
  auto to_local = [&](int64_t stamp, const std::string& host) {
    return static_cast<double>(stamp) - (o.corrected && host != o.local_host ? o.offset_ns : 0.0);
  };
  auto fill = [&](Hop& h) {
    const std::string src_host = host_of_source(h.path);
    const StageSamples& b = stages[static_cast<size_t>(h.to)];
    h.to_host = b.host;
    h.from_host = h.from < 0 ? src_host : stages[static_cast<size_t>(h.from)].host;
    h.crosses = h.from_host != h.to_host;
    h.corrected = h.crosses && o.corrected;
    // the source stamps of the path: of the source itself, or of the earlier stage
    const std::vector<int64_t>& src =
        h.from < 0 ? b.sources : stages[static_cast<size_t>(h.from)].sources;
    int64_t t0 = 0;
    for (const auto& s : stages)
      if (kStages[s.def].path == h.path && !s.sources.empty() &&
          (t0 == 0 || s.sources.front() < t0))
        t0 = s.sources.front();
    const int64_t skip_until = t0 + seconds_to_ns(o.skip_s);
    const int64_t last_b = b.first.last();
    for (const int64_t source : src) {
      if (source < skip_until) continue;
      double from;
      if (h.from < 0) {
        from = to_local(source, src_host);
      } else {
        from =
            to_local(stages[static_cast<size_t>(h.from)].stamp_by_source.at(source), h.from_host);
      }
      const auto it = b.stamp_by_source.find(source);
      if (it == b.stamp_by_source.end()) {
        if (source < last_b) ++h.unmatched;  // newer ones may still have been on their way
        continue;
      }
      const double lat = (to_local(it->second, b.host) - from) / 1e6;
      if (lat < 0) ++h.negative;
      h.ms.push_back(lat);
      h.t_s.push_back(ns_to_seconds(source - t0));
    }
  };
  for (const char* path : {"control", "video"}) {
    std::vector<int> idx;
    for (size_t i = 0; i < stages.size(); ++i)
      if (std::string(kStages[stages[i].def].path) == path) idx.push_back(static_cast<int>(i));
    if (idx.empty()) continue;
    const std::string src_name = std::string(path) == "control" ? "source" : "capture";
    int prev = -1;
    for (int i : idx) {
      Hop h;
      h.path = path;
      h.kind = "hop";
      h.from = prev;
      h.to = i;
      h.name =
          (prev < 0 ? src_name : std::string(kStages[stages[static_cast<size_t>(prev)].def].name)) +
          " -> " + kStages[stages[static_cast<size_t>(i)].def].name;
      fill(h);
      hops.push_back(std::move(h));
      prev = i;
    }
    if (idx.size() < 2) continue;
    std::vector<int> ends{idx.back()};
    for (int i : idx)  // the safety-filtered command, the figure the one-host goal is about
      if (std::string(kStages[stages[static_cast<size_t>(i)].def].name) == "joint_command" &&
          i != idx.back())
        ends.insert(ends.begin(), i);
    for (int e : ends) {
      Hop h;
      h.path = path;
      h.kind = "end_to_end";
      h.from = -1;
      h.to = e;
      h.name = src_name + " -> " + kStages[stages[static_cast<size_t>(e)].def].name;
      fill(h);
      hops.push_back(std::move(h));
    }
  }
  return hops;
}

std::string hop_table(const std::vector<Hop>& hops) {
  std::string t = formatted("%-9s %-34s %7s %9s %9s %9s %9s %9s  %s\n", "path", "hop (ms)", "count",
                            "unmatch", "p50", "p90", "p99", "max", "hosts");
  for (const auto& h : hops) {
    const Summary s = summarize(h.ms);
    std::string hosts = h.from_host + (h.crosses ? " -> " + h.to_host : "");
    if (h.crosses) hosts += h.corrected ? " (offset corrected)" : " (NOT corrected)";
    t += formatted("%-9s %-34s %7zu %9llu %s %s %s %s  %s\n", h.path.c_str(),
                   ((h.kind == "end_to_end" ? "= " : "") + h.name).c_str(), s.count,
                   static_cast<unsigned long long>(h.unmatched), fmt_ms(s.p50, 9).c_str(),
                   fmt_ms(s.p90, 9).c_str(), fmt_ms(s.p99, 9).c_str(), fmt_ms(s.max, 9).c_str(),
                   hosts.c_str());
  }
  return t;
}

nlohmann::json to_json(const Hop& h) {
  return {{"name", h.name},
          {"path", h.path},
          {"kind", h.kind},
          {"from_host", h.from_host},
          {"to_host", h.to_host},
          {"crosses_hosts", h.crosses},
          {"offset_corrected", h.corrected},
          {"matched", h.ms.size()},
          {"unmatched", h.unmatched},
          {"negative", h.negative},
          {"latency_ms", to_json(summarize(h.ms))},
          {"cdf_ms", quantiles(h.ms)}};
}

}  // namespace mimic::latency
