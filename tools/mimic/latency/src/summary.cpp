#include "mimic/latency/summary.hpp"

#include <algorithm>
#include <cstdio>

#include "mimic/latency/counting.hpp"

namespace mimic::latency {

using nlohmann::json;

Summary summarize(const std::vector<double>& v) {
  Summary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.p50 = percentile(sorted, 50);
  s.p90 = percentile(sorted, 90);
  s.p99 = percentile(sorted, 99);
  double sum = 0;
  for (double x : sorted) sum += x;
  s.mean = sum / static_cast<double>(sorted.size());
  return s;
}

std::vector<double> quantiles(std::vector<double> v) {
  std::vector<double> q;
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  for (int p = 0; p <= 100; ++p) q.push_back(percentile(v, p));
  return q;
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json to_json(const Summary& s) {
  return {{"count", s.count},  {"min", num(s.min)}, {"p50", num(s.p50)},  {"p90", num(s.p90)},
          {"p99", num(s.p99)}, {"max", num(s.max)}, {"mean", num(s.mean)}};
}

double jnum(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return NAN;
  return j[key].get<double>();
}

std::string fmt_ms(double v, int w) {
  char b[64];
  if (!std::isfinite(v))
    std::snprintf(b, sizeof b, "%*s", w, "-");
  else
    std::snprintf(b, sizeof b, "%*.3f", w, v);
  return b;
}

std::string fmt_us(double v) {
  char b[64];
  if (!std::isfinite(v)) return "-";
  std::snprintf(b, sizeof b, "%+.1f", v);
  return b;
}

std::string fmt_1f(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string fmt_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace mimic::latency
