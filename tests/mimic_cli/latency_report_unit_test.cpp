// mimic_latency (tools/mimic/latency) as units, without processes or DDS: the ddsperf runner's
// parser on real ddsperf output and on malformed text, its command line, and the comparison of
// saved runs (`mimic latency compare` without files). Part of latency_unit_test.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mimic/latency/compare.hpp"
#include "mimic/latency/ddsperf.hpp"

namespace mimic::latency {
namespace {

using nlohmann::json;

// ---- ddsperf ------------------------------------------------------------------------------------

// Real output of `ddsperf -i 217 -D 4 ping 100Hz size 1024` (Debian 12, cyclonedds-tools 0.10)
// against a `ddsperf pong` on loopback, taken with CYCLONEDDS_URI on `lo` without multicast; the
// long lines are split over two literals, the text is unchanged.
const char* const kDdsperfPing =
    "[9872] participant vm:9872: new (self)\n"
    "[9872] participant vm:9862: new\n"
    "[9872] 1.002  vm:9862 size 1024 mean 919.190us min 90.532us 50% 137.605us"
    " 90% 2026.183us 99% 5928.637us max 5928.637us cnt 97\n"
    "[9872] 2.000  vm:9862 size 1024 mean 242.091us min 67.457us 50% 98.637us"
    " 90% 428.673us 99% 2547.703us max 2547.703us cnt 99\n"
    "[9872] 2.000  rss:7.3MB vcsw:212 ivcsw:71 ddsperf:1%+1% recvUC:1%+0%\n"
    "[9872] 3.000  vm:9862 size 1024 mean 96.820us min 59.693us 50% 94.364us"
    " 90% 112.813us 99% 250.710us max 250.710us cnt 98\n"
    "[9872] 3.000  rss:7.3MB vcsw:211 ivcsw:61 ddsperf:1%+1%\n"
    "[9872] 4.000  vm:9862 size 1024 mean 117.563us min 72.742us 50% 100.891us"
    " 90% 111.070us 99% 974.078us max 974.078us cnt 83\n"
    "[9872] 4.000  rss:7.3MB vcsw:181 ivcsw:57 ddsperf:0%+1% recvUC:1%+0%\n";

TEST(LatencyDdsperf, RealOutputDropsTheFirstWindowAndDoublesTheMedians) {
  const auto s = parse_ddsperf(kDdsperfPing, 1024);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->windows, 3u);
  EXPECT_EQ(s->roundtrips, 99 + 98 + 83);
  EXPECT_NEAR(s->rtt_p50_us, 2 * 98.637, 1e-9);    // median of 98.637, 94.364, 100.891
  EXPECT_NEAR(s->rtt_p90_us, 2 * 112.813, 1e-9);   // of 428.673, 112.813, 111.070
  EXPECT_NEAR(s->rtt_p99_us, 2 * 974.078, 1e-9);   // of 2547.703, 250.710, 974.078
  EXPECT_NEAR(s->rtt_mean_us, 2 * 117.563, 1e-9);  // of 242.091, 96.820, 117.563
  EXPECT_NEAR(s->rtt_max_us, 2 * 2547.703, 1e-9);  // the largest of the windows used
  const json j = to_json(*s);
  EXPECT_EQ(j["windows"], 3);
  EXPECT_EQ(j["roundtrips"], 280);
  EXPECT_NEAR(j["rtt_us"]["p50"].get<double>(), 197.274, 1e-9);
  EXPECT_EQ(j["rtt_us"].size(), 5u);
}

TEST(LatencyDdsperf, OtherPayloadSizeIsNoWindow) { EXPECT_FALSE(parse_ddsperf(kDdsperfPing, 64)); }

TEST(LatencyDdsperf, OneWindowIsKeptAndAnEvenCountTakesTheMiddleMean) {
  const std::string one =
      "[1] 1.0 p size 64 mean 5us min 1us 50% 4us 90% 6us 99% 8us max 9us cnt 10\n";
  const auto s = parse_ddsperf(one, 64);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->windows, 1u);
  EXPECT_EQ(s->roundtrips, 10);
  EXPECT_EQ(s->rtt_p50_us, 8);
  EXPECT_EQ(s->rtt_max_us, 18);
  const std::string three =
      one + "[1] 2.0 p size 64 mean 5us min 1us 50% 10us 90% 6us 99% 8us max 9us cnt 10\n" +
      "[1] 3.0 p size 64 mean 5us min 1us 50% 20us 90% 6us 99% 8us max 9us cnt 10\n";
  const auto t = parse_ddsperf(three, 64);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->windows, 2u);
  EXPECT_EQ(t->rtt_p50_us, 30);  // (2 * 10 + 2 * 20) / 2
}

TEST(LatencyDdsperf, MalformedTextIsNoResultWithoutACrash) {
  static const char kJunk[] = "\0\xff size 1024 mean \x01\x02 50%";
  for (const std::string& text : {
           std::string(), std::string("ddsperf: error: no pong\n"),
           std::string(" size 1024 mean "),                              // nothing after it
           std::string("x size 1024 mean 5us min 1us 90% 2us cnt 3\n"),  // no 50%
           std::string("x size 1024 mean 5us 50% 4us cnt 0\n"),          // no round trip
           std::string("x size 1024 mean 5us 50% 4us cnt\n"),            // truncated
           std::string("x size 1024 mean 5us 50% 4us cnt -3\n"),         // negative count
           std::string(kJunk, sizeof kJunk - 1),                         // binary junk
       })
    EXPECT_FALSE(parse_ddsperf(text, 1024)) << text;
  // a figure that is not a number reads as 0, as atof does
  const auto s = parse_ddsperf("x size 1024 mean abc 50% junk cnt 2\n", 1024);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->rtt_p50_us, 0);
  EXPECT_EQ(s->roundtrips, 2);
}

TEST(LatencyDdsperf, PingCommandLineAndNoRoundTripNote) {
  DdsperfPing p;
  p.domain_id = 7;
  p.duration_s = 2.5;
  p.rate_hz = 200;
  p.size = 64;
  EXPECT_EQ(ddsperf_ping_args("/usr/bin/ddsperf", p),
            (std::vector<std::string>{"/usr/bin/ddsperf", "-i", "7", "-D", "2.500000", "ping",
                                      "200.000000Hz", "size", "64"}));
  p.rate_hz = 0;  // back to back: no rate argument
  EXPECT_EQ(ddsperf_ping_args("d", p),
            (std::vector<std::string>{"d", "-i", "7", "-D", "2.500000", "ping", "size", "64"}));

  const std::string note = no_roundtrip_note("line 1\nline 2\n");
  EXPECT_EQ(
      note,
      "ddsperf measured no round trip (is `ddsperf pong` running on the peer, same domain and "
      "config?): line 1 line 2 ");
  const std::string long_note = no_roundtrip_note(std::string(1000, 'a') + "END");
  EXPECT_EQ(long_note.size(), note.size() - 14 + 300);
  EXPECT_EQ(long_note.substr(long_note.size() - 3), "END");
}

TEST(LatencyDdsperf, MissingExecutableIsANoteNotARun) {
  DdsperfRun run;
  DdsperfPing p;
  p.exe = "/nonexistent/ddsperf";
  run.start(p);
  EXPECT_TRUE(run.started());
  const json r = run.finish();
  EXPECT_EQ(r["enabled"], true);
  EXPECT_EQ(r["ran"], false);
  EXPECT_EQ(r["size"], 1024);
  EXPECT_EQ(r["domain_id"], 1);
  EXPECT_FALSE(r.contains("command"));
  EXPECT_EQ(r["note"].get<std::string>().rfind("ddsperf not found ('/nonexistent/ddsperf'", 0), 0u)
      << r.dump();
}

// ---- compare ------------------------------------------------------------------------------------

json hop_json(const std::string& name, const std::string& kind, double base, int count) {
  return {{"name", name},
          {"kind", kind},
          {"latency_ms",
           {{"count", count},
            {"p50", base + 0.5},
            {"p90", base + 0.9},
            {"p99", base + 0.99},
            {"max", base + 1}}}};
}

json summary(const std::string& label, double base, bool ddsperf) {
  json j = {{"label", label},
            {"note", "note " + label},
            {"duration_s", 10.0},
            {"clock",
             {{"measured", true},
              {"offset_us", 1.5},
              {"uncertainty_us", 20.0},
              {"start", {{"rtt_min_us", 40.0}}}}},
            {"ddsperf", {{"ran", false}, {"note", "not run"}}},
            {"hops", json::array({hop_json("body_pose -> joint_target", "hop", base, 100),
                                  hop_json("source -> joint_state", "end_to_end", base, 100)})}};
  if (ddsperf) j["ddsperf"] = {{"ran", true}, {"rtt_us", {{"p50", 197.27}, {"p99", 1948.16}}}};
  return j;
}

TEST(LatencyCompareRuns, TwoRunsSideBySide) {
  json b = summary("cyclone", 2.0, true);
  b["hops"].push_back(hop_json("joint_target -> joint_command", "hop", 0, 0));  // no sample
  b["clock"] = {{"measured", false}};
  auto ra = make_run(summary("fast", 1.0, false), "/tmp/a.json");
  auto rb = make_run(b, "/tmp/b.json");
  ASSERT_TRUE(ra && rb);
  const Comparison c = compare({*ra, *rb});

  ASSERT_EQ(c.hops.size(), 3u);  // first-seen order, each once
  EXPECT_EQ(c.hops[0].name, "body_pose -> joint_target");
  EXPECT_EQ(c.hops[1].name, "source -> joint_state");
  EXPECT_EQ(c.hops[1].kind, "end_to_end");
  EXPECT_EQ(c.hops[2].name, "joint_target -> joint_command");

  EXPECT_EQ(c.text.rfind("== latency comparison, ms: p50 / p90 / p99 / max (count)\n", 0), 0u);
  EXPECT_NE(c.text.find("run fast (/tmp/a.json): note fast\n  clock offset +1.5 us +- 20.0 us; "
                        "ddsperf n/a (not run)\n"),
            std::string::npos)
      << c.text;
  EXPECT_NE(c.text.find("run cyclone (/tmp/b.json): note cyclone\n  clock offset not measured; "
                        "ddsperf 197.3 / 1948.2\n"),
            std::string::npos)
      << c.text;
  // fixed columns: hop names in 30 characters, cells in 38
  auto pad = [](std::string s, size_t n) { return s + std::string(n - s.size(), ' '); };
  EXPECT_NE(c.text.find(pad("body_pose -> joint_target", 30) + " | " +
                        pad("1.50 / 1.90 / 1.99 / 2.00 (100)", 38) + " | " +
                        pad("2.50 / 2.90 / 2.99 / 3.00 (100)", 38) + "\n"),
            std::string::npos)
      << c.text;
  // the hop only run b has: "-" for a, "no data" for b (count 0)
  EXPECT_NE(c.text.find(pad("joint_target -> joint_command", 30) + " | " + pad("-", 38) + " | " +
                        pad("no data", 38) + "\n"),
            std::string::npos)
      << c.text;
  EXPECT_LT(c.text.find("per hop"), c.text.find("end to end"));
  EXPECT_GT(c.text.find("source -> joint_state"), c.text.find("end to end"));

  EXPECT_NE(c.markdown.find("| fast | note fast | 10.0 | +1.5 | 20.0 | 40.0 | n/a (not run) |"),
            std::string::npos)
      << c.markdown;
  EXPECT_NE(c.markdown.find("| cyclone | note cyclone | 10.0 | - | - | - | 197.3 / 1948.2 |"),
            std::string::npos)
      << c.markdown;
  EXPECT_NE(
      c.markdown.find("| hop | fast | cyclone |\n|---|---|---|\n| body_pose -> joint_target "
                      "| 1.50 / 1.90 / 1.99 / 2.00 (100) | 2.50 / 2.90 / 2.99 / 3.00 (100) |"),
      std::string::npos)
      << c.markdown;
  EXPECT_NE(c.markdown.find("| joint_target -> joint_command | - | no data |"), std::string::npos);
  EXPECT_NE(c.markdown.find("**End to end** (ms: p50 / p90 / p99 / max (count))\n\n| path |"),
            std::string::npos);
  EXPECT_EQ(find_hop(*ra, "joint_target -> joint_command"), nullptr);
  ASSERT_NE(find_hop(*rb, "joint_target -> joint_command"), nullptr);
}

TEST(LatencyCompareRuns, LabelFromTheArgumentTheSummaryOrTheFileStem) {
  json j = summary("fast", 1.0, false);
  EXPECT_EQ(make_run(j, "/x/run1.json")->label, "fast");
  EXPECT_EQ(make_run(j, "/x/run1.json", std::string("mine"))->label, "mine");
  j.erase("label");
  EXPECT_EQ(make_run(j, "/x/run1.json")->label, "run1");
}

TEST(LatencyCompareRuns, NotASummaryNamesTheFile) {
  const auto no_hops = make_run({{"robot", "nao_v5"}, {"stages", json::array()}}, "m.json");
  ASSERT_FALSE(no_hops);
  EXPECT_EQ(no_hops.error().message,
            "inputs: 'm.json' is not a `mimic latency` summary (no \"hops\" array)");
  EXPECT_FALSE(make_run(json::array(), "m.json"));
  EXPECT_FALSE(make_run({{"hops", "x"}}, "m.json"));
  const auto bad_hop = make_run({{"hops", json::array({{{"name", "a"}}})}}, "h.json");
  ASSERT_FALSE(bad_hop);
  EXPECT_EQ(bad_hop.error().message, "inputs: 'h.json': a hop without \"name\" / \"latency_ms\"");
}

TEST(LatencyCompareRuns, InputListChecks) {
  const auto none = load_runs({}, {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().message,
            "inputs: no summary file given (mimic latency compare a.json b.json ...)");
  const auto labels = load_runs({"a.json"}, {"x", "y"});
  ASSERT_FALSE(labels);
  EXPECT_EQ(labels.error().message, "labels: 2 labels for 1 inputs");
  const auto missing = load_runs({"/nonexistent/a.json"}, {});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message, "inputs: cannot read '/nonexistent/a.json'");
}

}  // namespace
}  // namespace mimic::latency
