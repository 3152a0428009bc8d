// The console's pure parts (components/console/include): the page's requests, the Foxglove
// frames, the per-client outbox and the view, without sockets or DDS.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "mimic/console/outbox.hpp"
#include "mimic/console/protocol.hpp"
#include "mimic/console/view.hpp"

namespace mimic::console {
namespace {

using nlohmann::json;

Request ok(const std::string& text) {
  auto r = parse_request(text);
  EXPECT_TRUE(std::holds_alternative<Request>(r))
      << text << ": "
      << (std::holds_alternative<RequestError>(r) ? std::get<RequestError>(r).message : "");
  return std::holds_alternative<Request>(r) ? std::get<Request>(r) : Request{};
}
RequestError bad(const std::string& text) {
  auto r = parse_request(text);
  EXPECT_TRUE(std::holds_alternative<RequestError>(r)) << text << " was accepted";
  return std::holds_alternative<RequestError>(r) ? std::get<RequestError>(r) : RequestError{};
}

TEST(ConsoleRequests, WellFormedRequestsParse) {
  EXPECT_EQ(ok(R"({"op":"estop"})").op, Op::estop);
  auto r = ok(R"({"op":"reset","confirm":true,"view_seq":42,"id":7})");
  EXPECT_EQ(r.op, Op::reset);
  EXPECT_TRUE(r.confirm);
  EXPECT_EQ(*r.view_seq, 42u);
  EXPECT_EQ(r.id, "7");
  r = ok(R"({"op":"enable","confirm":false,"view_seq":0,"id":"a"})");
  EXPECT_FALSE(r.confirm);
  EXPECT_EQ(r.id, "\"a\"");
  r = ok(R"({"op":"say","text":"Grüß Gott","language":"de"})");
  EXPECT_EQ(r.text, "Grüß Gott");
  EXPECT_EQ(ok(R"({"op":"mode","mode":"gamepad"})").mode, "gamepad");
  EXPECT_EQ(ok(R"({"op":"posture","posture":"sit"})").posture, "sit");
  EXPECT_TRUE(ok(R"({"op":"record","start":true})").start);
  EXPECT_FALSE(ok(R"({"op":"calibrate","start":false})").start);
  EXPECT_EQ(ok(R"({"op":"plot","joints":["HeadYaw","HeadPitch"]})").joints.size(), 2u);
}

TEST(ConsoleRequests, MalformedRequestsAreErrorsWithTheirId) {
  EXPECT_EQ(bad("not json").message, "not JSON");
  EXPECT_EQ(bad("[]").id, "");
  EXPECT_NE(bad(R"({"op":"nope","id":3})").message.find("unknown op"), std::string::npos);
  EXPECT_EQ(bad(R"({"op":"nope","id":3})").id, "3");
  bad(R"({"id":1})");
  bad(R"({"op":"reset","view_seq":1})");                   // no confirm
  bad(R"({"op":"reset","confirm":"true","view_seq":1})");  // a string is not true
  bad(R"({"op":"reset","confirm":true})");                 // no view
  bad(R"({"op":"reset","confirm":true,"view_seq":-1})");
  bad(R"({"op":"say","text":123})");
  bad(R"({"op":"say","text":""})");
  bad(R"({"op":"say","text":"a\u0007b"})");  // control characters
  bad(R"({"op":"say","text":"hi","language":"en; rm -rf"})");
  bad(json{{"op", "say"}, {"text", std::string(kMaxSpeechChars + 1, 'a')}}.dump());
  bad(R"({"op":"mode","mode":"flying"})");
  bad(R"({"op":"record"})");
  bad(R"({"op":"plot","joints":"HeadYaw"})");
  bad(R"({"op":"plot","joints":["a","b","c","d","e","f","g"]})");
  // a huge id is not echoed
  EXPECT_EQ(bad(json{{"op", "x"}, {"id", std::string(200, 'i')}}.dump()).id, "");
  // the result echoes the id and says why
  const json res = json::parse(result_json("3", false, "unknown op 'nope'"));
  EXPECT_EQ(res["op"], "result");
  EXPECT_EQ(res["id"], 3);
  EXPECT_FALSE(res["ok"].get<bool>());
  EXPECT_TRUE(json::parse(result_json("", true))["id"].is_null());
}

TEST(ConsoleFoxglove, MessageFramesAndClientOps) {
  const uint8_t payload[] = {0, 1, 0, 0, 0xAB};
  const std::string f = foxglove_message(0x01020304, 0x1122334455667788ULL, payload, 5);
  ASSERT_EQ(f.size(), 1u + 4 + 8 + 5);
  EXPECT_EQ(static_cast<uint8_t>(f[0]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(f[1]), 0x04);  // little endian
  EXPECT_EQ(static_cast<uint8_t>(f[4]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(f[5]), 0x88);
  EXPECT_EQ(static_cast<uint8_t>(f[12]), 0x11);
  EXPECT_EQ(static_cast<uint8_t>(f[17]), 0xAB);
  auto s = parse_foxglove(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":7}]})");
  ASSERT_TRUE(std::holds_alternative<Subscribe>(s));
  EXPECT_EQ(std::get<Subscribe>(s).subscriptions.at(0), (std::pair<uint32_t, uint32_t>{1, 7}));
  auto u = parse_foxglove(R"({"op":"unsubscribe","subscriptionIds":[1,2]})");
  ASSERT_TRUE(std::holds_alternative<Unsubscribe>(u));
  EXPECT_EQ(std::get<Unsubscribe>(u).ids.size(), 2u);
  for (const char* t : {"x", "{}", R"({"op":"publish"})", R"({"op":"subscribe"})",
                        R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
                        R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"})
    EXPECT_TRUE(std::holds_alternative<std::string>(parse_foxglove(t))) << t;
  const std::string schema = "module m { struct S { long x; }; };";
  Channel c{3, "robot/joint_state", "cdr", "mimic::msg::JointState", "omgidl", &schema};
  const json adv = json::parse(foxglove_advertise({&c}));
  EXPECT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0]["id"], 3);
  EXPECT_EQ(adv["channels"][0]["schema"], schema);
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "omgidl");
}

TEST(ConsoleVideo, FrameHeaderCarriesChannelAndStamp) {
  const uint8_t jpeg[] = {0xFF, 0xD8, 0xFF};
  const std::string f = video_frame(VideoChannel::stereo, 0x0102030405060708LL, jpeg, 3);
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[0], 2);
  EXPECT_EQ(static_cast<uint8_t>(f[1]), 0x08);
  EXPECT_EQ(static_cast<uint8_t>(f[8]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(f[9]), 0xFF);
}

std::shared_ptr<const std::string> bytes(size_t n, char c = 'x') {
  return std::make_shared<const std::string>(n, c);
}

TEST(ConsoleOutbox, SlottedFramesAreNewestWinsAndTheQueueIsBounded) {
  Outbox o(1000, 8);
  EXPECT_EQ(o.push({bytes(100, 'a'), false, 1}), Outbox::Push::queued);
  EXPECT_EQ(o.push({bytes(10), false, 0}), Outbox::Push::queued);
  EXPECT_EQ(o.push({bytes(120, 'b'), false, 1}), Outbox::Push::replaced);  // newest state wins
  EXPECT_EQ(o.size(), 2u);
  EXPECT_EQ(o.bytes(), 130u);
  // a video frame that does not fit is dropped, the rest stays
  EXPECT_EQ(o.push({bytes(900), true, 2}), Outbox::Push::dropped);
  EXPECT_EQ(o.size(), 2u);
  // order of first insertion; the replaced frame kept its place
  Frame f = o.pop();
  EXPECT_EQ(f.slot, 1u);
  EXPECT_EQ((*f.data)[0], 'b');
  EXPECT_EQ(o.pop().slot, 0u);
  EXPECT_TRUE(o.empty());
  EXPECT_EQ(o.bytes(), 0u);
  // unslotted frames beyond the bound: overflow (the server closes such a client)
  for (int i = 0; i < 8; ++i) EXPECT_EQ(o.push({bytes(1), false, 0}), Outbox::Push::queued);
  EXPECT_EQ(o.push({bytes(1), false, 0}), Outbox::Push::overflow);
  EXPECT_EQ(o.dropped(), 2u);
}

msg::Health health(const std::string& instance, uint8_t status = msg::STATUS_OK) {
  msg::Health h;
  h.instance(instance);
  h.node_name(instance + "_node");
  h.state(msg::LIFECYCLE_ACTIVE);
  h.status(status);
  msg::Counter c;
  c.name("drops");
  c.value(3);
  h.counters().push_back(c);
  return h;
}

constexpr int64_t kS = 1'000'000'000LL;

TEST(ConsoleView, AComponentIsDeadOnceItsHealthIsOlderThanTheTimeout) {
  ConsoleView v(ViewOptions{1.5, 5.0});
  v.on_health(health("a"), 10 * kS);
  v.on_health(health("b"), 10 * kS);
  EXPECT_TRUE(v.alive("a", 11 * kS));
  EXPECT_FALSE(v.alive("nobody", 11 * kS));
  v.on_health(health("a"), 11 * kS);
  EXPECT_TRUE(v.alive("a", 12 * kS + kS / 2));
  EXPECT_FALSE(v.alive("b", 12 * kS));  // 2 s old
  const json s = v.state(12 * kS, 0);
  ASSERT_EQ(s["components"].size(), 2u);
  EXPECT_EQ(s["components"][0]["instance"], "a");
  EXPECT_TRUE(s["components"][0]["alive"].get<bool>());
  EXPECT_FALSE(s["components"][1]["alive"].get<bool>());
  EXPECT_EQ(s["components"][0]["counters"]["drops"], 3);
  // a process that ended cleanly is listed as exited (not alive, not a fault), then dropped
  msg::Health done = health("tool");
  done.state(msg::LIFECYCLE_FINALIZED);
  v.on_health(done, 12 * kS);
  json t = v.state(12 * kS + kS / 2, 0);
  ASSERT_EQ(t["components"].size(), 3u);
  EXPECT_TRUE(t["components"][2]["exited"].get<bool>());
  EXPECT_FALSE(t["components"][2]["alive"].get<bool>());
  EXPECT_FALSE(t["components"][0]["exited"].get<bool>());
  t = v.state(23 * kS, 0);
  ASSERT_EQ(t["components"].size(), 2u) << "the exited tool is still listed";
  EXPECT_EQ(t["components"][1]["instance"], "b") << "a dead component stays listed";
  // a component with a slow health period gets 1.5 of its own interval
  ConsoleView slow(ViewOptions{1.5, 5.0});
  for (int i = 0; i < 10; ++i) slow.on_health(health("s"), i * 4 * kS);
  EXPECT_TRUE(slow.alive("s", 36 * kS + 5 * kS));
  EXPECT_FALSE(slow.alive("s", 36 * kS + 7 * kS));
}

TEST(ConsoleView, StageLatencyCountsTheFirstSampleOfEachSourceStampInTheWindow) {
  ConsoleView v(ViewOptions{1.5, 5.0});
  // 100 samples, latency 1..100 ms, each source stamp once; then a repeat of the last stamp
  for (int i = 1; i <= 100; ++i) v.on_stage(2, i * kS, i * kS + i * 1'000'000LL, 10 * kS);
  v.on_stage(2, 100 * kS, 100 * kS + 900'000'000LL, 10 * kS);  // a held sample: not latency
  json s = v.state(11 * kS, 0);
  const json& st = s["stages"][2];
  EXPECT_EQ(st["topic"], "robot/joint_command");
  EXPECT_EQ(st["samples"], 101);
  EXPECT_NEAR(st["p50_ms"].get<double>(), 50, 1.01);
  EXPECT_NEAR(st["p99_ms"].get<double>(), 99, 1.01);
  EXPECT_TRUE(s["stages"][0]["p50_ms"].is_null());  // no samples: null, not 0
  // the window slides: 6 s later nothing is left
  s = v.state(17 * kS, 0);
  EXPECT_TRUE(s["stages"][2]["p99_ms"].is_null());
}

TEST(ConsoleView, PlotCarriesTheChosenJointsSinceTheLastState) {
  ConsoleView v;
  v.set_plot_joints({"HeadYaw", "HeadPitch"});
  v.on_joints(Series::state, {"HeadPitch", "HeadYaw"}, {0.2, 0.1}, 9 * kS);
  v.on_joints(Series::state, {"HeadYaw"}, {0.3}, 9 * kS + kS / 2);
  v.on_joints(Series::target, {"HeadYaw", "HeadPitch"}, {1.0, 2.0}, 9 * kS);
  json s = v.state(10 * kS, 10 * kS);
  const json& p = s["plot"];
  EXPECT_EQ(p["joints"], json({"HeadYaw", "HeadPitch"}));
  ASSERT_EQ(p["state"]["t"].size(), 2u);
  EXPECT_DOUBLE_EQ(p["state"]["t"][0].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ(p["state"]["values"][0][0].get<double>(), 0.1);  // by name, not order
  EXPECT_DOUBLE_EQ(p["state"]["values"][1][0].get<double>(), 0.2);
  EXPECT_TRUE(p["state"]["values"][1][1].is_null());  // the second sample lacked HeadPitch
  EXPECT_EQ(p["target"]["t"].size(), 1u);
  EXPECT_EQ(p["command"]["t"].size(), 0u);
  // consumed: the next state carries only what came after
  EXPECT_EQ(v.state(11 * kS, 11 * kS)["plot"]["state"]["t"].size(), 0u);
}

TEST(ConsoleView, SafetyAndModeAreShownByName) {
  ConsoleView v;
  EXPECT_TRUE(v.state(0, 0)["safety"].is_null());
  msg::SafetyStatus st;
  st.code(msg::SAFETY_ESTOPPED);
  st.estop_latched(true);
  st.reason("e-stop latched by 'console:console'");
  v.on_safety(st, kS);
  v.on_mode(msg::MODE_GAMEPAD, kS);
  const json s = v.state(2 * kS, 0);
  EXPECT_EQ(s["safety"]["code_name"], "ESTOPPED");
  EXPECT_TRUE(s["safety"]["estop_latched"].get<bool>());
  EXPECT_DOUBLE_EQ(s["safety"]["age_s"].get<double>(), 1.0);
  EXPECT_EQ(s["mode"]["mode_name"], "gamepad");
}

}  // namespace
}  // namespace mimic::console
