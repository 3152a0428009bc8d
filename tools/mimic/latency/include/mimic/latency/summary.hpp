#pragma once
// Summary statistics of a hop's latencies as `mimic latency` reports them, and the number
// formatting of its tables and of `mimic latency compare`. No DDS.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace mimic::latency {

struct Summary {
  size_t count = 0;
  double min = NAN, p50 = NAN, p90 = NAN, p99 = NAN, max = NAN, mean = NAN;
};

// count, min, max, mean and the nearest-rank p50 / p90 / p99 of v; count 0 and every figure NaN
// when v is empty. v holds no NaN (latencies are differences of integer stamps).
Summary summarize(const std::vector<double>& v);
// 101 nearest-rank quantiles (0 %, 1 %, ... 100 %): enough to draw the CDF again in `compare`;
// empty when v is.
std::vector<double> quantiles(std::vector<double> v);

// v as a JSON number, or null when it is not finite.
nlohmann::json num(double v);
// {"count", "min", "p50", "p90", "p99", "max", "mean"}, non-finite figures as null.
nlohmann::json to_json(const Summary& s);
// j[key] when j is an object with a number there, else NaN.
double jnum(const nlohmann::json& j, const char* key);

// "%*.3f" in width w, or "-" right-aligned in w when v is not finite.
std::string fmt_ms(double v, int w = 8);
// "%+.1f", or "-" when v is not finite.
std::string fmt_us(double v);
// "%.1f", or "-" when v is not finite.
std::string fmt_1f(double v);
// "%g".
std::string fmt_num(double v);

}  // namespace mimic::latency
