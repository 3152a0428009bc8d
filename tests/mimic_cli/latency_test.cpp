// `mimic latency` as a real process over DDS (docs/latency.md, "Per-hop latency"): the test
// publishes every stage topic with known stamps and reads the tool's table and JSON summary.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <thread>

#include "json_file.hpp"
#include "mimic/core/clock.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr int kDomain = 231;  // this folder's DDS domains: 231..240 (only 231, 232 fit RTPS ports)
constexpr int kDdsperfDomain = 232;  // ddsperf has no topic namespace: its own domain

std::string out_file(const std::string& name) {
  return std::string(LATENCY_TEST_DIR) + "/" + test::topic_namespace() + "_" + name;
}

std::vector<std::string> latency(std::vector<std::string> extra) {
  std::vector<std::string> a{MIMIC_CLI_EXE, "latency"};
  for (const std::string& s :
       {std::string("dds.vendor=auto"), "dds.domain_id=" + std::to_string(kDomain),
        test::namespace_arg(), std::string("health_period_s=0.2")}) {
    a.push_back("--set");
    a.push_back(s);
  }
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

using test::read_json;

const json* find_hop(const json& j, const std::string& name) {
  if (!j.contains("hops")) return nullptr;
  for (const auto& h : j["hops"])
    if (h["name"] == name) return &h;
  return nullptr;
}

bool file_nonempty(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0 && st.st_size > 0;
}

std::shared_ptr<dds::Participant> participant() {
  dds::DdsConfig cfg;
  cfg.domain_id = kDomain;
  cfg.topic_namespace = test::topic_namespace();
  auto p = dds::Participant::create(cfg, "latency_test");
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

void sleep_ms(double ms) {
  std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(ms * 1000)));
}

// Every stage of both paths with known delays: source -> body_pose 5 ms (the source stamp is set
// 5 ms in the past), 3 ms between the control stages (sleeps: at least 3 ms), and the viewer's
// presented_ns exactly 4 ms after the stereo frame's publish stamp. Holding samples (a repeated
// source stamp) must not count.
TEST(LatencyProcess, HopFiguresComeFromTheStamps) {
  const std::string summary = out_file("hops.json"), cdf = out_file("hops_cdf.png"),
                    ts = out_file("hops_ts.png");
  std::remove(summary.c_str());
  test::Process sut(latency({"--set", "duration_s=6", "--set", "clock.probes=0", "--set",
                             "summary_json=" + summary, "--set", "cdf_png=" + cdf, "--set",
                             "timeseries_png=" + ts, "--set", "label=known"}),
                    {}, true);
  ASSERT_TRUE(sut.started());
  auto p = participant();
  auto body = p->writer<msg::BodyPose>("operator/body_pose", dds::Qos::sensor_stream());
  auto target = p->writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
  auto command = p->writer<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
  auto state = p->writer<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
  auto camera = p->writer<msg::ColorImage>("robot/camera", dds::Qos::video());
  auto stereo = p->writer<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  auto presented =
      p->writer<msg::FramePresented>("operator/view_presented", dds::Qos::sensor_stream());
  ASSERT_TRUE(sut.wait_for_line("measuring", milliseconds(15000))) << sut.output();
  for (auto ok : {body->wait_for_readers(1, milliseconds(10000)),
                  target->wait_for_readers(1, milliseconds(10000)),
                  command->wait_for_readers(1, milliseconds(10000)),
                  state->wait_for_readers(1, milliseconds(10000)),
                  camera->wait_for_readers(1, milliseconds(10000)),
                  stereo->wait_for_readers(1, milliseconds(10000)),
                  presented->wait_for_readers(1, milliseconds(10000))})
    ASSERT_TRUE(ok) << "the tool did not subscribe to every stage\n" << sut.output();
  sleep_ms(300);
  for (int i = 0; i < 60; ++i) {
    const int64_t src = wall_now_ns() - 5'000'000;
    msg::BodyPose b;
    b.header().source_stamp_ns(src);
    body->write(b);
    sleep_ms(3);
    msg::JointTarget t;
    t.header().source_stamp_ns(src);
    target->write(t);
    sleep_ms(3);
    msg::JointCommand c;
    c.header().source_stamp_ns(src);
    command->write(c);
    command->write(c);  // a holding sample: same source stamp, later publish stamp
    sleep_ms(3);
    msg::JointState s;
    s.header().source_stamp_ns(src);
    state->write(s);
    msg::ColorImage img;
    img.header().source_stamp_ns(src);
    img.width(4);
    img.height(2);
    img.step(12);
    img.encoding("bgr8");
    img.data().assign(24, 7);
    camera->write(img);
    sleep_ms(2);
    msg::CompressedImage sv;
    sv.header().source_stamp_ns(src);
    sv.format("jpeg");
    sv.data().assign(100, 1);
    stereo->write(sv);
    msg::FramePresented fp;
    fp.header().source_stamp_ns(src);
    fp.frame_publish_stamp_ns(sv.header().publish_stamp_ns());
    fp.frame_seq(sv.header().seq());
    fp.presented_ns(sv.header().publish_stamp_ns() + 4'000'000);
    presented->write(fp);
    sleep_ms(20);
  }
  const auto code = sut.wait(milliseconds(20000));
  ASSERT_TRUE(code.has_value()) << sut.output();
  EXPECT_EQ(*code, 0) << sut.output();
  EXPECT_NE(sut.output().find("body_pose -> joint_target"), std::string::npos) << sut.output();
  const json j = read_json(summary);
  ASSERT_TRUE(j.is_object()) << "no summary\n" << sut.output();
  EXPECT_EQ(j["label"], "known");
  EXPECT_TRUE(j["data"].get<bool>());
  auto p50 = [&](const std::string& hop) {
    const json* h = find_hop(j, hop);
    if (!h || !(*h)["latency_ms"]["p50"].is_number()) return -1.0;
    return (*h)["latency_ms"]["p50"].get<double>();
  };
  auto matched = [&](const std::string& hop) {
    const json* h = find_hop(j, hop);
    return h ? (*h)["matched"].get<int>() : -1;
  };
  // generous bounds: a loaded 2-core host oversleeps, never undersleeps
  EXPECT_GE(p50("source -> body_pose"), 4.99);
  EXPECT_LT(p50("source -> body_pose"), 30);
  for (const char* hop : {"body_pose -> joint_target", "joint_target -> joint_command",
                          "joint_command -> joint_state"}) {
    EXPECT_GE(p50(hop), 2.9) << hop;
    EXPECT_LT(p50(hop), 40) << hop;
    EXPECT_GE(matched(hop), 40) << hop;  // a few of the 60 may be lost (best effort)
  }
  EXPECT_GE(p50("camera -> stereo_view"), 1.9);
  EXPECT_NEAR(p50("stereo_view -> presented"), 4.0,
              0.001);  // exact: presented_ns is the stereo stamp + 4 ms
  EXPECT_GE(p50("source -> joint_state"), 5 + 9 - 0.1);
  EXPECT_GE(p50("source -> joint_command"), 5 + 6 - 0.1);
  EXPECT_GE(p50("capture -> presented"), 5 + 2 + 4 - 0.1);
  // holding samples are counted as samples, not as latency
  for (const auto& s : j["stages"]) {
    if (s["name"] == "joint_command") {
      EXPECT_EQ(s["samples"].get<int>(), 2 * s["sources"].get<int>());
    }
  }
  const json* h = find_hop(j, "joint_target -> joint_command");
  ASSERT_NE(h, nullptr);
  EXPECT_LT((*h)["latency_ms"]["max"].get<double>(), 200)
      << "a holding sample was taken as latency";
  EXPECT_EQ((*h)["cdf_ms"].size(), 101u);
  EXPECT_TRUE((*h)["crosses_hosts"]
                  .get<bool>());  // defaults: retargeter on operator, safety filter on robot
  EXPECT_FALSE((*h)["offset_corrected"].get<bool>());  // clock.probes = 0
  EXPECT_EQ(j["ddsperf"]["ran"], false);
  EXPECT_TRUE(file_nonempty(cdf)) << sut.output();
  EXPECT_TRUE(file_nonempty(ts)) << sut.output();
  for (const auto& f : {summary, cdf, ts}) std::remove(f.c_str());
}

// One host, one clock: the offset measured against `mimic pong` is ~0 within its RTT/2 bound. No
// stage has a publisher: the report says there is no data, and exits 0. ddsperf named wrongly:
// the report says so.
TEST(LatencyProcess, ClockOffsetAgainstPongOnOneHostAndNoData) {
  const std::string summary = out_file("clock.json");
  std::remove(summary.c_str());
  std::vector<std::string> pong{MIMIC_CLI_EXE, "pong"};
  for (const std::string& s : {"dds.domain_id=" + std::to_string(kDomain), test::namespace_arg(),
                               std::string("name=pong_lat")}) {
    pong.push_back("--set");
    pong.push_back(s);
  }
  test::Process pong_p(pong, {}, true);
  test::Process sut(
      latency({"--set", "duration_s=1", "--set", "clock.probes=30", "--set", "clock.rate_hz=100",
               "--set", "summary_json=" + summary, "--set", "cdf_png=" + out_file("clock_cdf.png"),
               "--set", "ddsperf.enabled=true", "--set", "ddsperf.exe=/nonexistent/ddsperf"}),
      {}, true);
  const auto code = sut.wait(milliseconds(30000));
  ASSERT_TRUE(code.has_value()) << sut.output();
  EXPECT_EQ(*code, 0) << sut.output();
  EXPECT_NE(sut.output().find("no data"), std::string::npos) << sut.output();
  EXPECT_NE(sut.output().find("ddsperf not found"), std::string::npos) << sut.output();
  const json j = read_json(summary);
  ASSERT_TRUE(j.is_object()) << sut.output();
  EXPECT_FALSE(j["data"].get<bool>());
  const json& c = j["clock"];
  ASSERT_TRUE(c["measured"].get<bool>()) << c.dump() << "\n" << sut.output() << pong_p.output();
  EXPECT_GE(c["start"]["answered"].get<int>(), 20);
  EXPECT_TRUE(c["end"]["measured"].get<bool>());
  const double off = c["offset_us"].get<double>(), unc = c["uncertainty_us"].get<double>();
  EXPECT_LT(std::abs(off), 5000) << c.dump();       // one clock: 0 up to scheduling noise
  EXPECT_LE(std::abs(off), unc + 1.0) << c.dump();  // and within its own RTT/2 bound
  EXPECT_GT(unc, 0);
  EXPECT_FALSE(j["ddsperf"]["ran"].get<bool>());
  EXPECT_NE(j["ddsperf"]["note"].get<std::string>().find("not found"), std::string::npos);
  // every hop exists but is empty; stages on the "robot" host are offset-corrected
  const json* h = find_hop(j, "joint_target -> joint_command");
  ASSERT_NE(h, nullptr);
  EXPECT_EQ((*h)["matched"].get<int>(), 0);
  EXPECT_TRUE((*h)["crosses_hosts"].get<bool>());
  EXPECT_TRUE((*h)["offset_corrected"].get<bool>());
  EXPECT_FALSE(file_nonempty(out_file("clock_cdf.png")));
  std::remove(summary.c_str());
}

// Without a pong the run still reports, saying the other host's stamps are not corrected.
TEST(LatencyProcess, NoPongMeansUncorrectedNotAFailure) {
  const std::string summary = out_file("nopong.json");
  test::Process sut(latency({"--set", "duration_s=0.5", "--set", "clock.discovery_timeout_s=0.5",
                             "--set", "clock.channel=nobody", "--set", "summary_json=" + summary}),
                    {}, true);
  const auto code = sut.wait(milliseconds(20000));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << sut.output();
  EXPECT_NE(sut.output().find("NOT corrected"), std::string::npos) << sut.output();
  const json j = read_json(summary);
  ASSERT_TRUE(j.is_object());
  EXPECT_FALSE(j["clock"]["measured"].get<bool>());
  std::remove(summary.c_str());
}

TEST(LatencyProcess, DdsperfBaselineAgainstAPong) {
  if (std::string(DDSPERF_EXE).empty()) GTEST_SKIP() << "ddsperf not installed (cyclonedds-tools)";
  const std::string xml = out_file("cyclone.xml");
  std::ofstream(xml)
      << "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface "
         "name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</"
         "ParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  test::Process pong({DDSPERF_EXE, "-i", std::to_string(kDdsperfDomain), "pong"},
                     {"CYCLONEDDS_URI=file://" + xml}, true);
  ASSERT_TRUE(pong.started());
  const std::string summary = out_file("ddsperf.json");
  test::Process sut(
      latency({"--set", "duration_s=3", "--set", "stages=[body_pose]", "--set",
               "hosts.body_pose=operator", "--set", "summary_json=" + summary, "--set",
               "ddsperf.enabled=true", "--set", "ddsperf.exe=" + std::string(DDSPERF_EXE), "--set",
               "ddsperf.domain_id=" + std::to_string(kDdsperfDomain), "--set",
               "ddsperf.rate_hz=200"}),
      {}, true);
  const auto code = sut.wait(milliseconds(30000));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << sut.output();
  const json j = read_json(summary);
  ASSERT_TRUE(j.is_object()) << sut.output();
  const json& d = j["ddsperf"];
  ASSERT_TRUE(d["ran"].get<bool>()) << d.dump() << "\n" << sut.output();
  EXPECT_GT(d["roundtrips"].get<int>(), 100);
  EXPECT_GT(d["rtt_us"]["p50"].get<double>(), 0);
  EXPECT_GE(d["rtt_us"]["p99"].get<double>(), d["rtt_us"]["p50"].get<double>());
  EXPECT_NE(sut.output().find("ddsperf baseline (1024 B"), std::string::npos) << sut.output();
  // every stage on this host: no clock measurement needed
  EXPECT_FALSE(j["clock"]["measured"].get<bool>());
  std::remove(summary.c_str());
  std::remove(xml.c_str());
}

json synthetic(const std::string& label, double base) {
  json cdf = json::array();
  for (int i = 0; i <= 100; ++i) cdf.push_back(base + i * 0.01);
  json hop = {{"name", "body_pose -> joint_target"},
              {"kind", "hop"},
              {"path", "control"},
              {"latency_ms",
               {{"count", 100},
                {"p50", base + 0.5},
                {"p90", base + 0.9},
                {"p99", base + 0.99},
                {"max", base + 1}}},
              {"cdf_ms", cdf}};
  json e2e = hop;
  e2e["name"] = "source -> joint_state";
  e2e["kind"] = "end_to_end";
  return {{"label", label},
          {"note", "synthetic " + label},
          {"duration_s", 10.0},
          {"clock",
           {{"measured", true},
            {"offset_us", 1.5},
            {"uncertainty_us", 20.0},
            {"start", {{"rtt_min_us", 40.0}}}}},
          {"ddsperf", {{"ran", false}, {"note", "not run"}}},
          {"hops", json::array({hop, e2e})}};
}

std::vector<std::string> compare(std::vector<std::string> args) {
  std::vector<std::string> a{MIMIC_CLI_EXE, "latency", "compare"};
  a.insert(a.end(), args.begin(), args.end());
  a.insert(a.end(),
           {"--set", "dds.domain_id=" + std::to_string(kDomain), "--set", test::namespace_arg()});
  return a;
}

TEST(LatencyCompare, SideBySideTableMarkdownAndCdf) {
  const std::string a = out_file("a.json"), b = out_file("b.json"), md = out_file("cmp.md"),
                    png = out_file("cmp.png");
  std::ofstream(a) << synthetic("fast", 1.0).dump();
  std::ofstream(b) << synthetic("cyclone", 2.0).dump();
  test::Process sut(compare({a, b, "--set", "markdown=" + md, "--set", "cdf_png=" + png}), {},
                    true);
  const auto code = sut.wait(milliseconds(20000));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << sut.output();
  const std::string& out = sut.output();
  EXPECT_NE(out.find("fast"), std::string::npos) << out;
  EXPECT_NE(out.find("cyclone"), std::string::npos) << out;
  EXPECT_NE(out.find("1.50 / 1.90 / 1.99 / 2.00 (100)"), std::string::npos) << out;
  EXPECT_NE(out.find("2.50 / 2.90 / 2.99 / 3.00 (100)"), std::string::npos) << out;
  EXPECT_NE(out.find("end to end"), std::string::npos) << out;
  std::ifstream in(md);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("| body_pose -> joint_target | 1.50 / 1.90 / 1.99 / 2.00 (100) | 2.50 / "
                          "2.90 / 2.99 / 3.00 (100) |"),
            std::string::npos)
      << ss.str();
  EXPECT_NE(ss.str().find("| fast | synthetic fast | 10.0 | +1.5 | 20.0 | 40.0 |"),
            std::string::npos)
      << ss.str();
  EXPECT_TRUE(file_nonempty(png));
  for (const auto& f : {a, b, md, png}) std::remove(f.c_str());
}

TEST(LatencyCompare, BadInputIsAClearErrorExit2) {
  const std::string corrupt = out_file("corrupt.json"), other = out_file("other.json"),
                    good = out_file("good.json");
  std::ofstream(corrupt) << "{\"hops\": [ {\"name\": ";
  std::ofstream(other)
      << "{\"robot\": \"nao_v5\", \"stages\": []}";  // a `mimic monitor` summary, say
  std::ofstream(good) << synthetic("g", 1.0).dump();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases{
      {{out_file("missing.json")}, "cannot read"},
      {{corrupt}, "not valid JSON"},
      {{other}, "not a `mimic latency` summary"},
      {{}, "no summary file given"},
      {{good, "--set", "labels=[x, y]"}, "2 labels for 1 inputs"},
  };
  for (const auto& c : cases) {
    test::Process sut(compare(c.args), {}, true);
    const auto code = sut.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << sut.output();
    EXPECT_NE(sut.output().find(c.message), std::string::npos) << sut.output();
  }
  for (const auto& f : {corrupt, other, good}) std::remove(f.c_str());
}

TEST(LatencyProcess, UnknownStageOrBadHostIsExit2) {
  {
    test::Process sut(latency({"--set", "stages=[body_pose, retargeter]"}), {}, true);
    const auto code = sut.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << sut.output();
    EXPECT_NE(sut.output().find("unknown stage 'retargeter'"), std::string::npos) << sut.output();
  }
  {
    test::Process sut(latency({"--set", "hosts.camera=moon"}), {}, true);
    const auto code = sut.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << sut.output();
  }
  {
    test::Process sut(latency({"--set", "stages=[]"}), {}, true);
    const auto code = sut.wait(milliseconds(20000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2) << sut.output();
  }
}

}  // namespace
}  // namespace mimic
