// mimic_latency (tools/mimic/latency) as units, without processes or DDS: the summary statistics,
// the stage list, the hop matching, the clock-offset arithmetic, and the checks of `mimic
// latency`'s configuration (the ddsperf parser and compare: latency_report_unit_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "latency_config.hpp"
#include "mimic/core/config.hpp"
#include "mimic/latency/clock_offset.hpp"
#include "mimic/latency/hops.hpp"
#include "mimic/latency/stages.hpp"
#include "mimic/latency/summary.hpp"

namespace mimic::latency {
namespace {

using nlohmann::json;

// ---- summary ------------------------------------------------------------------------------------

TEST(LatencySummary, EmptyIsCountZeroAndEveryFigureNaNWrittenAsNull) {
  const Summary s = summarize({});
  EXPECT_EQ(s.count, 0u);
  for (double v : {s.min, s.p50, s.p90, s.p99, s.max, s.mean}) EXPECT_TRUE(std::isnan(v));
  const json j = to_json(s);
  EXPECT_EQ(j["count"], 0);
  for (const char* k : {"min", "p50", "p90", "p99", "max", "mean"})
    EXPECT_TRUE(j[k].is_null()) << k;
  EXPECT_TRUE(quantiles({}).empty());
}

TEST(LatencySummary, OneElementIsEveryFigure) {
  const Summary s = summarize({2.5});
  EXPECT_EQ(s.count, 1u);
  for (double v : {s.min, s.p50, s.p90, s.p99, s.max, s.mean}) EXPECT_EQ(v, 2.5);
  const auto q = quantiles({2.5});
  ASSERT_EQ(q.size(), 101u);
  for (double v : q) EXPECT_EQ(v, 2.5);
}

TEST(LatencySummary, NearestRankOnAShuffledVector) {
  std::vector<double> v;
  for (int i = 0; i < 100; ++i) v.push_back((i * 37) % 100 + 1);  // 1..100, out of order
  const Summary s = summarize(v);
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 100);
  EXPECT_EQ(s.p50, 51);  // rank round(0.50 * 99) = 50
  EXPECT_EQ(s.p90, 90);  // rank round(0.90 * 99) = 89
  EXPECT_EQ(s.p99, 99);  // rank round(0.99 * 99) = 98
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  const json j = to_json(s);
  EXPECT_EQ(j["p90"], 90.0);
  EXPECT_EQ(j["count"], 100);
}

TEST(LatencySummary, QuantilesAreThe101PercentilesInOrder) {
  std::vector<double> v;
  for (int i = 101; i >= 1; --i) v.push_back(i);
  const auto q = quantiles(v);
  ASSERT_EQ(q.size(), 101u);
  for (int p = 0; p <= 100; ++p) EXPECT_EQ(q[static_cast<size_t>(p)], p + 1) << p;
}

TEST(LatencySummary, NonFiniteNumbersAndMissingKeys) {
  EXPECT_TRUE(num(NAN).is_null());
  EXPECT_TRUE(num(INFINITY).is_null());
  EXPECT_EQ(num(1.5), 1.5);
  const json j = {{"a", 2.0}, {"s", "x"}};
  EXPECT_EQ(jnum(j, "a"), 2.0);
  EXPECT_TRUE(std::isnan(jnum(j, "s")));
  EXPECT_TRUE(std::isnan(jnum(j, "missing")));
  EXPECT_TRUE(std::isnan(jnum(json::array({1, 2}), "a")));
  EXPECT_TRUE(std::isnan(jnum(json(nullptr), "a")));
}

TEST(LatencySummary, NumberFormatting) {
  EXPECT_EQ(fmt_ms(1.23456, 9), "    1.235");
  EXPECT_EQ(fmt_ms(NAN, 9), "        -");
  EXPECT_EQ(fmt_ms(12.0), "  12.000");
  EXPECT_EQ(fmt_us(1.26), "+1.3");
  EXPECT_EQ(fmt_us(-3.04), "-3.0");
  EXPECT_EQ(fmt_us(NAN), "-");
  EXPECT_EQ(fmt_1f(20.0), "20.0");
  EXPECT_EQ(fmt_1f(INFINITY), "-");
  EXPECT_EQ(fmt_num(10.0), "10");
  EXPECT_EQ(fmt_num(0.5), "0.5");
}

// ---- stages -------------------------------------------------------------------------------------

TEST(LatencyStages, SelectionNamesTheKeyAndTheKnownStages) {
  const auto ok = select_stages({"joint_state", "body_pose"});
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(*ok, (std::vector<bool>{true, false, false, true, false, false, false}));

  const auto empty = select_stages({});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().message,
            "stages: empty (known: body_pose, joint_target, joint_command, joint_state, camera, "
            "stereo_view, presented)");
  const auto unknown = select_stages({"body_pose", "retargeter"});
  ASSERT_FALSE(unknown);
  EXPECT_EQ(
      unknown.error().message.rfind("stages: unknown stage 'retargeter' (known: body_pose", 0), 0u)
      << unknown.error().message;
  EXPECT_EQ(stage_index("camera"), 4u);
  EXPECT_FALSE(stage_index("nope"));
}

// ---- hops ---------------------------------------------------------------------------------------

constexpr int64_t kMs = 1'000'000;

StageSamples stage(const char* name, const char* host) {
  StageSamples s;
  s.def = *stage_index(name);
  s.host = host;
  return s;
}

TEST(LatencyHops, StageKeepsTheFirstSampleOfEachSourceStampUpToItsLimit) {
  StageSamples s = stage("body_pose", "operator");
  s.add(100, 110, 2);
  s.add(100, 120, 2);  // a holding sample: counted, not kept
  s.add(90, 130, 2);   // older than the newest: counted, not kept
  s.add(200, 210, 2);
  s.add(300, 310, 2);  // past the limit: overflow
  EXPECT_EQ(s.samples, 5u);
  EXPECT_EQ(s.sources, (std::vector<int64_t>{100, 200}));
  EXPECT_EQ(s.stamp_by_source.at(100), 110);
  EXPECT_EQ(s.overflow, 1u);
  EXPECT_EQ(s.first.last(), 300);
}

// body_pose and joint_target on the operator, joint_command and joint_state on the robot whose
// clock is 5 ms ahead; three source stamps 10 ms apart.
std::vector<StageSamples> control_path() {
  std::vector<StageSamples> st{stage("body_pose", "operator"), stage("joint_target", "operator"),
                               stage("joint_command", "robot"), stage("joint_state", "robot")};
  const int64_t ahead = 5 * kMs;
  for (int64_t k = 1; k <= 3; ++k) {
    const int64_t src = k * 10 * kMs;
    st[0].add(src, src + 1 * kMs, 100);
    st[1].add(src, src + 3 * kMs, 100);
    if (k != 2) st[2].add(src, src + 6 * kMs + ahead, 100);  // source 2 never became a command
    if (k != 2) st[3].add(src, src + 10 * kMs + ahead, 100);
  }
  return st;
}

TEST(LatencyHops, MatchedBySourceStampAndCorrectedByTheOffset) {
  HopOptions o;
  o.local_host = "operator";
  o.control_source_host = "operator";
  o.video_source_host = "robot";
  o.offset_ns = 5.0 * kMs;
  o.corrected = true;
  const auto hops = compute_hops(control_path(), o);
  ASSERT_EQ(hops.size(), 6u);
  const std::vector<std::string> names{
      "source -> body_pose",          "body_pose -> joint_target", "joint_target -> joint_command",
      "joint_command -> joint_state", "source -> joint_command",   "source -> joint_state"};
  const std::vector<std::vector<double>> ms{{1, 1, 1}, {2, 2, 2}, {3, 3}, {4, 4}, {6, 6}, {10, 10}};
  for (size_t i = 0; i < hops.size(); ++i) {
    EXPECT_EQ(hops[i].name, names[i]);
    EXPECT_EQ(hops[i].kind, i < 4 ? "hop" : "end_to_end") << names[i];
    EXPECT_EQ(hops[i].path, "control");
    ASSERT_EQ(hops[i].ms.size(), ms[i].size()) << names[i];
    for (size_t k = 0; k < ms[i].size(); ++k)
      EXPECT_NEAR(hops[i].ms[k], ms[i][k], 1e-9) << names[i];
  }
  const Hop& cross = hops[2];  // joint_target (operator) -> joint_command (robot)
  EXPECT_TRUE(cross.crosses);
  EXPECT_TRUE(cross.corrected);
  EXPECT_EQ(cross.from_host, "operator");
  EXPECT_EQ(cross.to_host, "robot");
  EXPECT_EQ(cross.unmatched, 1u);  // source 2: older than the newest command, so not in flight
  EXPECT_EQ(cross.negative, 0u);
  EXPECT_FALSE(hops[3].crosses);
  ASSERT_EQ(hops[1].t_s.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(hops[1].t_s[k], 0.01 * static_cast<double>(k), 1e-12);

  const std::string table = hop_table(hops);
  EXPECT_EQ(table.rfind("path      hop (ms)", 0), 0u) << table;
  EXPECT_NE(table.find("= source -> joint_state"), std::string::npos) << table;
  EXPECT_NE(table.find("operator -> robot (offset corrected)"), std::string::npos) << table;
  const json j = to_json(cross);
  EXPECT_EQ(j["matched"], 2);
  EXPECT_EQ(j["unmatched"], 1);
  EXPECT_EQ(j["latency_ms"]["count"], 2);
  EXPECT_EQ(j["cdf_ms"].size(), 101u);
}

TEST(LatencyHops, UncorrectedCrossingShowsTheClockDifferenceAndSkipDropsTheStart) {
  HopOptions o;
  o.local_host = "operator";
  o.control_source_host = "operator";
  o.skip_s = 0.015;  // drops source stamps 10 and 20 ms: only 30 ms is left
  const auto hops = compute_hops(control_path(), o);
  ASSERT_EQ(hops.size(), 6u);
  EXPECT_FALSE(hops[2].corrected);
  ASSERT_EQ(hops[2].ms.size(), 1u);
  EXPECT_NEAR(hops[2].ms[0], 3 + 5, 1e-9);  // the robot's 5 ms lead is in the figure
  EXPECT_EQ(hops[2].unmatched, 0u);
  EXPECT_NE(hop_table(hops).find("operator -> robot (NOT corrected)"), std::string::npos);
}

TEST(LatencyHops, OneStageIsOneHopAndNoEndToEnd) {
  std::vector<StageSamples> st{stage("camera", "robot")};
  st[0].add(10 * kMs, 12 * kMs, 100);
  HopOptions o;
  o.local_host = "robot";
  o.video_source_host = "robot";
  const auto hops = compute_hops(st, o);
  ASSERT_EQ(hops.size(), 1u);
  EXPECT_EQ(hops[0].name, "capture -> camera");
  EXPECT_EQ(hops[0].path, "video");
  ASSERT_EQ(hops[0].ms.size(), 1u);
  EXPECT_NEAR(hops[0].ms[0], 2, 1e-9);
  EXPECT_TRUE(compute_hops({}, o).empty());
}

// ---- clock offset -------------------------------------------------------------------------------

TEST(LatencyClockOffset, NtpFormula) {
  // sent at 1000 and received at 1400 on this clock; the remote stamped 1700: 500 ahead
  const OffsetSample s = offset_sample(1000, 1700.0, 1400, 400);
  EXPECT_EQ(s.offset_ns, 500.0);
  EXPECT_EQ(s.rtt_ns, 400.0);
}

TEST(LatencyClockOffset, KeepsTheSmallestRoundTrips) {
  // rtt 100..800 ns; the two smallest carry offsets 10 and 12, the others are far off
  std::vector<OffsetSample> got{{800, 90}, {100, 12}, {400, -50}, {200, 10},
                                {700, 70}, {300, 40}, {600, 60},  {500, 50}};
  const OffsetEstimate e = estimate_offset(got, 10, 0.25, 123);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.sent, 10);
  EXPECT_EQ(e.answered, 8);
  EXPECT_EQ(e.offset_ns, 12.0);  // nearest-rank median of {10, 12}
  EXPECT_EQ(e.spread_ns, 2.0);
  EXPECT_EQ(e.rtt_min_ns, 100.0);
  EXPECT_EQ(e.uncertainty_ns, 100.0);  // the largest kept round trip (200) / 2
  EXPECT_EQ(e.rtt_p50_ns, 500.0);
  EXPECT_EQ(e.at_mono_ns, 123);
  const json j = to_json(e);
  EXPECT_EQ(j["measured"], true);
  EXPECT_DOUBLE_EQ(j["offset_us"].get<double>(), 0.012);
  EXPECT_DOUBLE_EQ(j["uncertainty_us"].get<double>(), 0.1);

  const OffsetEstimate one = estimate_offset({{300, 7}, {100, 5}, {200, 6}}, 3, 0.01, 0);
  EXPECT_EQ(one.offset_ns, 5.0);  // at least one sample is kept
  EXPECT_EQ(one.spread_ns, 0.0);
}

TEST(LatencyClockOffset, NoAnswerIsNotMeasured) {
  const OffsetEstimate e = estimate_offset({}, 40, 0.25, 0);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.sent, 40);
  EXPECT_EQ(e.answered, 0);
  EXPECT_EQ(to_json(e), (json{{"measured", false}, {"probes", 40}, {"answered", 0}}));
  EXPECT_FALSE(combine_offsets(e, e).measured());
}

TEST(LatencyClockOffset, StartAndEndAreAveragedWithDrift) {
  OffsetEstimate a, b;
  a.ok = b.ok = true;
  a.offset_ns = 1000;
  a.uncertainty_ns = 30;
  a.at_mono_ns = 0;
  b.offset_ns = 3000;
  b.uncertainty_ns = 50;
  b.at_mono_ns = 2'000'000'000;  // 2 s later
  const ClockCorrection only_start = combine_offsets(a, OffsetEstimate{});
  EXPECT_EQ(only_start.offset_ns, 1000);
  EXPECT_EQ(only_start.uncertainty_ns, 30);
  EXPECT_TRUE(std::isnan(only_start.drift_us_per_s));
  const ClockCorrection both = combine_offsets(a, b);
  EXPECT_EQ(both.offset_ns, 2000);
  EXPECT_EQ(both.uncertainty_ns, 50 + 1000);   // the larger one + half the difference
  EXPECT_DOUBLE_EQ(both.drift_us_per_s, 1.0);  // 2 us in 2 s
}

// ---- configuration ------------------------------------------------------------------------------

std::string config_error(const std::string& assignment) {
  cli::LatencyConfig c;
  try {
    config::apply_yaml(c, config::parse_set(assignment));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LatencyConfig, BadKeysAndValuesNameTheKey) {
  EXPECT_EQ(config_error("ddsperf.size=2048"), "");
  EXPECT_EQ(config_error("ddsperf.bogus=1"), "unknown config key 'ddsperf.bogus'");
  EXPECT_EQ(config_error("hosts.camera=moon"),
            "hosts.camera: 'moon' is not one of operator, robot");
  EXPECT_EQ(config_error("ddsperf.size=4").rfind("ddsperf.size: 4 is outside 12..", 0), 0u);
  EXPECT_EQ(config_error("clock.qos=fastest").rfind("clock.qos: 'fastest' is not one of", 0), 0u);
  EXPECT_EQ(config_error("duration_s=abc").rfind("duration_s: cannot read", 0), 0u);
}

}  // namespace
}  // namespace mimic::latency
