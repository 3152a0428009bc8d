#include "mimic/latency/compare.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mimic/latency/summary.hpp"

namespace mimic::latency {

using nlohmann::json;

Expected<Run> make_run(json summary, const std::string& file,
                       const std::optional<std::string>& label) {
  const json& j = summary;
  if (!j.is_object() || !j.contains("hops") || !j["hops"].is_array())
    return fail("inputs: '" + file + "' is not a `mimic latency` summary (no \"hops\" array)");
  for (const auto& h : j["hops"])
    if (!h.is_object() || !h.contains("name") || !h["name"].is_string() ||
        !h.contains("latency_ms") || !h["latency_ms"].is_object())
      return fail("inputs: '" + file + "': a hop without \"name\" / \"latency_ms\"");
  Run r;
  r.file = file;
  r.label = label ? *label
                  : (j.contains("label") && j["label"].is_string()
                         ? j["label"].get<std::string>()
                         : std::filesystem::path(file).stem().string());
  r.summary = std::move(summary);
  return r;
}

Expected<std::vector<Run>> load_runs(const std::vector<std::string>& inputs,
                                     const std::vector<std::string>& labels) {
  if (inputs.empty())
    return fail("inputs: no summary file given (mimic latency compare a.json b.json ...)");
  if (!labels.empty() && labels.size() != inputs.size())
    return fail("labels: " + std::to_string(labels.size()) + " labels for " +
                std::to_string(inputs.size()) + " inputs");
  std::vector<Run> runs;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const auto& f = inputs[i];
    std::ifstream in(f);
    if (!in) return fail("inputs: cannot read '" + f + "'");
    json j;
    try {
      j = json::parse(in);
    } catch (const std::exception& e) {
      return fail("inputs: '" + f + "' is not valid JSON (" + e.what() + ")");
    }
    auto r = make_run(std::move(j), f,
                      labels.empty() ? std::nullopt : std::optional<std::string>(labels[i]));
    if (!r) return tl::unexpected(r.error());
    runs.push_back(std::move(*r));
  }
  return runs;
}

const json* find_hop(const Run& r, const std::string& name) {
  for (const auto& h : r.summary["hops"])
    if (h["name"] == name) return &h;
  return nullptr;
}

Comparison compare(const std::vector<Run>& runs) {
  Comparison out;
  // hop names in first-seen order
  for (const auto& r : runs)
    for (const auto& h : r.summary["hops"]) {
      const std::string n = h["name"].get<std::string>();
      const std::string k = h.value("kind", std::string("hop"));
      if (std::find_if(out.hops.begin(), out.hops.end(),
                       [&](const HopName& x) { return x.name == n; }) == out.hops.end())
        out.hops.push_back({n, k});
    }
  std::ostringstream txt, md;
  txt << "== latency comparison, ms: p50 / p90 / p99 / max (count)\n";
  auto cell = [&](const Run& r, const std::string& name) -> std::string {
    const json* h = find_hop(r, name);
    if (!h) return "-";
    const json& l = (*h)["latency_ms"];
    if (!l.contains("count") || !l["count"].is_number() || l["count"].get<double>() == 0)
      return "no data";
    char b[160];
    std::snprintf(b, sizeof b, "%.2f / %.2f / %.2f / %.2f (%.0f)", jnum(l, "p50"), jnum(l, "p90"),
                  jnum(l, "p99"), jnum(l, "max"), jnum(l, "count"));
    return b;
  };
  // runs
  md << "| run | note | duration s | clock offset us | +- us | min RTT us | ddsperf RTT p50 / "
        "p99 us |\n|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    const json& j = r.summary;
    const json c = j.value("clock", json::object());
    const json d = j.value("ddsperf", json::object());
    const json st = c.value("start", json::object());
    char b[512];
    std::string dd = d.value("ran", false)
                         ? fmt_1f(jnum(d.value("rtt_us", json::object()), "p50")) + " / " +
                               fmt_1f(jnum(d.value("rtt_us", json::object()), "p99"))
                         : "n/a (" + d.value("note", std::string("not run")) + ")";
    std::snprintf(b, sizeof b, "| %s | %s | %.1f | %s | %s | %s | %s |\n", r.label.c_str(),
                  j.value("note", std::string()).c_str(), jnum(j, "duration_s"),
                  fmt_us(jnum(c, "offset_us")).c_str(), fmt_1f(jnum(c, "uncertainty_us")).c_str(),
                  fmt_1f(jnum(st, "rtt_min_us")).c_str(), dd.c_str());
    md << b;
    txt << "run " << r.label << " (" << r.file << "): " << j.value("note", std::string())
        << "\n  clock offset "
        << (c.value("measured", false) ? fmt_us(jnum(c, "offset_us")) + " us +- " +
                                             fmt_1f(jnum(c, "uncertainty_us")) + " us"
                                       : "not measured")
        << "; ddsperf " << dd << "\n";
  }
  for (const char* kind : {"hop", "end_to_end"}) {
    const bool per_hop = std::string(kind) == "hop";
    md << "\n**" << (per_hop ? "Per hop" : "End to end")
       << "** (ms: p50 / p90 / p99 / max (count))\n\n| " << (per_hop ? "hop" : "path") << " |";
    for (const auto& r : runs) md << " " << r.label << " |";
    md << "\n|---|";
    for (size_t i = 0; i < runs.size(); ++i) md << "---|";
    md << "\n";
    txt << "\n" << (per_hop ? "per hop" : "end to end") << "\n";
    char b[64];
    std::snprintf(b, sizeof b, "%-30s", "");
    txt << b;
    for (const auto& r : runs) {
      std::snprintf(b, sizeof b, " | %-38s", r.label.substr(0, 38).c_str());
      txt << b;
    }
    txt << "\n";
    for (const auto& [n, k] : out.hops) {
      if (k != kind) continue;
      md << "| " << n << " |";
      std::snprintf(b, sizeof b, "%-30s", n.substr(0, 30).c_str());
      txt << b;
      for (const auto& r : runs) {
        const std::string c = cell(r, n);
        md << " " << c << " |";
        std::snprintf(b, sizeof b, " | %-38s", c.c_str());
        txt << b;
      }
      md << "\n";
      txt << "\n";
    }
  }
  out.text = txt.str();
  out.markdown = md.str();
  return out;
}

}  // namespace mimic::latency
