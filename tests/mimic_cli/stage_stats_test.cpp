// The bounded storage of `mimic monitor` (tools/mimic/src): LogHistogram against exact nearest-rank
// percentiles (percentile() on the full vector, what the monitor reported before), and the
// min/max decimation of its plot traces.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "decimated_trace.hpp"
#include "stage_stats.hpp"

namespace mimic::cli {
namespace {

const std::vector<double> kPs{0, 0.1, 1, 5, 10, 25, 50, 75, 90, 95, 99, 99.9, 100};

// Every percentile of h within the documented error of the exact nearest-rank one of v.
void expect_matches(const LogHistogram& h, const std::vector<double>& v, const char* what) {
  ASSERT_EQ(h.count(), v.size()) << what;
  for (double p : kPs) {
    const double exact = percentile(v, p), got = h.percentile(p);
    EXPECT_LE(std::abs(got - exact), exact * h.relative_error() + h.resolution() + 1e-12)
        << what << ": p" << p << " exact " << exact << " histogram " << got;
  }
  EXPECT_EQ(h.min(), *std::min_element(v.begin(), v.end())) << what;
  EXPECT_EQ(h.max(), *std::max_element(v.begin(), v.end())) << what;
  EXPECT_EQ(h.percentile(0), h.min()) << what;
  EXPECT_EQ(h.percentile(100), h.max()) << what;
}

TEST(LogHistogram, StatedErrorAndSize) {
  const LogHistogram h;
  EXPECT_DOUBLE_EQ(h.relative_error(), 1.0 / 256);  // <= 1 %
  EXPECT_DOUBLE_EQ(h.resolution(), 1e-3);           // 1 ns in us
  EXPECT_GE(h.highest(), 1e8);                      // >= 100 s in us
  EXPECT_LT(h.bucket_count(), 5000u);               // < 40 KB, whatever the run length
  EXPECT_TRUE(h.empty());
  EXPECT_TRUE(std::isnan(h.percentile(50)));
  EXPECT_TRUE(std::isnan(h.min()));
  EXPECT_TRUE(std::isnan(h.max()));
}

TEST(LogHistogram, RandomDataMatchesExactNearestRank) {
  std::mt19937_64 rng(42);
  {  // log-uniform over 11 decades: 1 ns .. 100 s
    std::uniform_real_distribution<double> e(-3, 8);
    LogHistogram h;
    std::vector<double> v;
    for (int i = 0; i < 200000; ++i) v.push_back(std::pow(10.0, e(rng)));
    for (double x : v) EXPECT_TRUE(h.add(x));
    expect_matches(h, v, "log-uniform");
  }
  {  // a latency-like distribution: 800 us + exponential tail, from integer ns as the monitor does
    std::exponential_distribution<double> tail(1.0 / 300e3);
    LogHistogram h;
    std::vector<double> v;
    for (int i = 0; i < 200000; ++i) {
      const auto ns = static_cast<int64_t>(800e3 + tail(rng));
      v.push_back(static_cast<double>(ns) * 1e-3);
      h.add(v.back());
    }
    expect_matches(h, v, "latency-like");
  }
  {  // few samples: every rank matters
    std::uniform_real_distribution<double> u(0, 5000);
    for (int n = 1; n < 40; ++n) {
      LogHistogram h;
      std::vector<double> v;
      for (int i = 0; i < n; ++i) v.push_back(u(rng));
      for (double x : v) h.add(x);
      expect_matches(h, v, "small n");
    }
  }
}

TEST(LogHistogram, AdversarialData) {
  {  // all equal: exact (clamped to min == max)
    LogHistogram h;
    std::vector<double> v(10000, 1234.567);
    for (double x : v) h.add(x);
    for (double p : kPs) EXPECT_EQ(h.percentile(p), 1234.567);
  }
  {  // zeros, and zeros among others
    LogHistogram h;
    std::vector<double> v(1000, 0.0);
    for (double x : v) h.add(x);
    EXPECT_EQ(h.percentile(50), 0.0);
    EXPECT_EQ(h.max(), 0.0);
    for (int i = 0; i < 10; ++i) v.push_back(7.0), h.add(7.0);
    expect_matches(h, v, "zeros");
    EXPECT_TRUE(h.add(-0.0));  // -0 counts as 0
    EXPECT_EQ(std::signbit(h.min()), false);
  }
  {  // huge range: 0, the resolution, bucket edges (powers of two), up to exactly `highest`
    LogHistogram h;
    std::vector<double> v{0.0, 1e-3, 2e-3, h.highest()};
    for (int e = 0; e < 39; ++e)
      v.push_back(std::ldexp(1e-3, e)), v.push_back(std::ldexp(1e-3, e) * 1.999);
    for (double x : v) h.add(x);
    expect_matches(h, v, "huge range");
    EXPECT_EQ(h.overflow(), 0u);
  }
  {  // bimodal, sorted ascending and descending: the rank boundary falls between the modes
    for (bool descending : {false, true}) {
      LogHistogram h;
      std::vector<double> v;
      for (int i = 0; i < 5000; ++i) v.push_back(i < 2500 ? 1.0 : 1e6);
      if (descending) std::reverse(v.begin(), v.end());
      for (double x : v) h.add(x);
      expect_matches(h, v, "bimodal");
    }
  }
}

TEST(LogHistogram, ValuesOverTheTopAreClampedAndCounted) {
  LogHistogram h;
  std::vector<double> v(90, 100.0);
  for (int i = 0; i < 10; ++i) v.push_back(1e12 + i);  // 11.6 days, over the 1000 s top
  for (double x : v) EXPECT_TRUE(h.add(x));
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.overflow(), 10u);
  EXPECT_EQ(h.max(), 1e12 + 9);               // exact
  EXPECT_EQ(h.percentile(99), h.highest());   // reported as the top (a lower bound)
  EXPECT_NEAR(h.percentile(50), 100.0, 0.5);  // the rest unaffected
  EXPECT_EQ(h.percentile(100), 1e12 + 9);
  LogHistogram only_over;
  only_over.add(5e9);
  only_over.add(6e9);
  only_over.add(7e9);
  EXPECT_EQ(only_over.percentile(50), 5e9);  // the top clamped into [min, max]
  EXPECT_GE(only_over.percentile(50), only_over.min());
}

TEST(LogHistogram, NanInfAndNegativeAreRejected) {
  LogHistogram h;
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), -1e-9, -5.0})
    EXPECT_FALSE(h.add(bad));
  EXPECT_EQ(h.rejected(), 5u);
  EXPECT_EQ(h.count(), 0u);
  EXPECT_TRUE(std::isnan(h.percentile(50)));
  h.add(3.0);
  EXPECT_EQ(h.count(), 1u);
  EXPECT_EQ(h.percentile(50), 3.0);
  EXPECT_EQ(h.percentile(250), 3.0);          // p over 100 is 100
  EXPECT_TRUE(std::isnan(h.percentile(-1)));  // bad p: NaN
  EXPECT_TRUE(std::isnan(h.percentile(std::nan(""))));
}

// --- DecimatedTrace -----------------------------------------------------------------------------

double lerp_at(const std::vector<double>& t, const std::vector<double>& v, double x) {
  auto it = std::upper_bound(t.begin(), t.end(), x);
  if (it == t.begin()) return v.front();
  if (it == t.end()) return v.back();
  const size_t i = static_cast<size_t>(it - t.begin());
  return v[i - 1] + (v[i] - v[i - 1]) * (x - t[i - 1]) / (t[i] - t[i - 1]);
}

TEST(DecimatedTrace, ShortTracesAreKeptAsTheyAre) {
  DecimatedTrace d(4096);
  EXPECT_TRUE(d.points().first.empty());
  std::vector<double> t, v;
  for (int i = 0; i + 1 < static_cast<int>(d.max_bins()); ++i) {
    t.push_back(0.01 * i);
    v.push_back(std::sin(0.1 * i));
    d.add(t.back(), v.back());
  }
  const auto [pt, pv] = d.points();
  EXPECT_EQ(pt, t);
  EXPECT_EQ(pv, v);
}

TEST(DecimatedTrace, BoundedFirstLastAndExtremesKeptShapeFollowed) {
  for (size_t cap : {16, 1000, 4096}) {
    DecimatedTrace d(cap);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 0.001);
    const int n = 1'000'000;
    double lo = INFINITY, hi = -INFINITY, t_lo = 0, t_hi = 0, first_v = 0, last_v = 0;
    for (int i = 0; i < n; ++i) {
      const double t = 0.002 * i;  // 2 ms steps: 2000 s
      double v = std::sin(2 * M_PI * t / 200) + noise(rng);
      if (i == 123457) v = 5.0;   // a one-sample spike
      if (i == 765431) v = -4.0;  // and a dip
      if (v < lo) lo = v, t_lo = t;
      if (v > hi) hi = v, t_hi = t;
      if (i == 0) first_v = v;
      last_v = v;
      d.add(t, v);
      if (i % 50000 == 0) {
        ASSERT_LE(d.points().first.size(), cap) << "cap " << cap << " at " << i;
      }
    }
    const auto [pt, pv] = d.points();
    ASSERT_LE(pt.size(), cap);
    ASSERT_EQ(pt.size(), pv.size());
    EXPECT_EQ(pt.front(), 0.0);
    EXPECT_EQ(pt.back(), 0.002 * (n - 1));
    EXPECT_EQ(pv.front(), first_v);
    EXPECT_EQ(pv.back(), last_v);
    EXPECT_TRUE(std::is_sorted(pt.begin(), pt.end()));
    const auto imin = std::min_element(pv.begin(), pv.end()) - pv.begin();
    const auto imax = std::max_element(pv.begin(), pv.end()) - pv.begin();
    EXPECT_EQ(pv[imin], lo);
    EXPECT_EQ(pt[imin], t_lo);
    EXPECT_EQ(pv[imax], hi);
    EXPECT_EQ(pt[imax], t_hi);
    if (cap ==
        4096) {  // the whole run's shape: the polyline follows the sine within a bin's motion
      EXPECT_GT(pt.size(), 1000u);
      double worst = 0;
      for (double x = 1; x < 1999; x += 0.37)
        if (std::abs(x - t_lo) > 2 && std::abs(x - t_hi) > 2)
          worst = std::max(worst, std::abs(lerp_at(pt, pv, x) - std::sin(2 * M_PI * x / 200)));
      EXPECT_LT(worst, 0.05);
    }
  }
}

TEST(DecimatedTrace, LastSampleKeptExactly) {
  DecimatedTrace d(64);
  for (int i = 0; i < 100001; ++i) d.add(i, i % 2 ? 1.0 : -1.0);
  d.add(100001, 0.25);  // neither a min nor a max of its bin
  const auto [pt, pv] = d.points();
  EXPECT_LE(pt.size(), 64u);
  EXPECT_EQ(pt.front(), 0.0);
  EXPECT_EQ(pv.front(), -1.0);
  EXPECT_EQ(pt.back(), 100001.0);
  EXPECT_EQ(pv.back(), 0.25);
}

TEST(DecimatedTrace, NonFiniteSamplesBreakTheLineAndStayBounded) {
  DecimatedTrace d(256);
  for (int i = 0; i < 200000; ++i)
    d.add(i, i == 99999 ? NAN : (i >= 150000 && i < 150100 ? INFINITY : 0.1 * (i % 7)));
  const auto [pt, pv] = d.points();
  EXPECT_LE(pt.size(), 256u);
  size_t nans = 0;
  double t_first_nan = -1;
  for (size_t i = 0; i < pv.size(); ++i)
    if (!std::isfinite(pv[i])) {
      if (nans++ == 0) t_first_nan = pt[i];
    }
  EXPECT_GE(nans, 1u);
  EXPECT_LE(nans, 2u);              // one per bin holding a non-finite sample
  EXPECT_EQ(t_first_nan, 99999.0);  // where the fault was
  EXPECT_EQ(*std::max_element(pv.begin(), pv.end(),
                              [](double a, double b) {
                                return (std::isfinite(a) ? a : -1) < (std::isfinite(b) ? b : -1);
                              }),
            0.1 * 6);
  // all samples non-finite: only breaks, never a crash
  DecimatedTrace all_nan(16);
  for (int i = 0; i < 10000; ++i) all_nan.add(i, NAN);
  EXPECT_LE(all_nan.points().first.size(), 16u);
}

}  // namespace
}  // namespace mimic::cli
