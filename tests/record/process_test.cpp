// mimic_record and mimic_play as real processes over DDS: an in-test publisher of every message
// type and the real mimic_replay (BVH -> operator/skeleton) are recorded, the MCAP file is checked
// with the reader, played back to test readers and compared field by field (speed 0 / 1 / 4,
// stepped), bad files end in clear errors, and Foxglove's own MCAP + OMG IDL libraries decode
// every recorded message type; ROS 2 topics (rt/joint_states, rt/tf) are recorded as rosbag2
// records them, decoded by Foxglove's ROS 2 libraries and played back.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>

#include "domain.hpp"
#include "health_probe.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/introspect.hpp"
#include "mimic/msg/ros2_definitions.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/record/json.hpp"
#include "mimic/record/mcap.hpp"
#include "mimic/ros2/msgs.hpp"
#include "npm_packages.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::record {
namespace {

using std::chrono::milliseconds;
using namespace std::chrono_literals;

std::string vendor() {
  const char* v = std::getenv("MIMIC_DDS");
  return v != nullptr && *v != '\0' ? v : "fast";
}

template <class... Ts, class F>
void for_each_type(msg::TypeList<Ts...>, F&& f) {
  (f(std::type_identity<Ts>{}), ...);
}
template <class T>
std::string short_name() {
  const std::string n = msg::TypeName<T>::value;
  return n.substr(n.rfind(':') + 1);
}
template <class T>
std::string topic_of() {
  return "rec/" + short_name<T>();
}

// One vector of samples per message type.
template <class L>
struct Store;
template <class... Ts>
struct Store<msg::TypeList<Ts...>> {
  std::tuple<std::vector<Ts>...> v;
  template <class T>
  std::vector<T>& get() {
    return std::get<std::vector<T>>(v);
  }
};
using Samples = Store<msg::AllMessages>;

std::shared_ptr<dds::Participant> participant(int domain, const std::string& name) {
  dds::DdsConfig cfg;
  cfg.vendor = vendor();
  cfg.domain_id = domain;
  cfg.topic_namespace = test::topic_namespace();
  auto p = dds::Participant::create(cfg, name);
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

std::string test_file(const std::string& name) {
  return std::string(RECORD_TEST_DIR) + "/" + test::topic_namespace() + "_" + name;
}

// Every line of `out` that starts with `topic ` as whitespace-separated columns.
std::vector<std::string> table_row(const std::string& out, const std::string& topic) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(topic + " ", 0) == 0) {
      std::istringstream l(line);
      std::vector<std::string> cols;
      std::string c;
      while (l >> c) cols.push_back(c);
      return cols;
    }
  }
  return {};
}

struct Recording {
  std::string path;
  Samples samples;
  std::string output;  // mimic_record's stdout
  int n = 0;
};

// Publishes n non-default samples of every message type on rec/<Type> (reliable writers) while
// mimic_record records, and stops the recorder with SIGTERM. explicit_topics: list the topics in
// `topics`; otherwise the recorder finds them by discovery.
void make_recording(int domain, int n, bool explicit_topics, Recording& r) {
  r.path = test_file("all_" + std::to_string(domain) + ".mcap");
  r.n = n;
  std::remove(r.path.c_str());
  auto p = participant(domain, "publisher");
  std::vector<std::function<void(int)>> writes;
  std::vector<std::function<bool()>> matched;
  std::vector<std::shared_ptr<void>> keep;
  std::string topics;
  for_each_type(msg::AllMessages{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    std::shared_ptr<dds::Writer<T>> w = p->writer<T>(topic_of<T>(), dds::Qos::command());
    keep.push_back(w);
    writes.push_back([w, &r, idx = writes.size()](int i) {
      T m;
      msg::fill_nondefault(m, static_cast<uint64_t>(i) * 1000 + idx, 3);
      w->write(m);
      r.samples.get<T>().push_back(m);
    });
    matched.push_back([w] { return w->wait_for_readers(1, milliseconds(15000)); });
    topics += (topics.empty() ? "" : ", ") + topic_of<T>();
  });
  std::vector<std::string> extra{"--set", "output=" + r.path, "--set", "discovery_s=1"};
  if (explicit_topics) extra.insert(extra.end(), {"--set", "topics=[" + topics + "]"});
  test::Process rec(
      test::node_args(MIMIC_RECORD_EXE, vendor(), domain, test::topic_namespace(), extra), {},
      true);
  ASSERT_TRUE(rec.started());
  ASSERT_TRUE(rec.wait_for_line("mimic_record: recording", milliseconds(20000))) << rec.output();
  for (auto& m : matched)
    ASSERT_TRUE(m()) << "recorder did not subscribe to every topic\n" << rec.output();
  // discovery is two one-way matches: the writers saw the recorder's readers, now wait until the
  // readers have matched the writers too (its health), or the first samples would be lost. Found
  // by discovery, the recorder also records its own health (one more writer, more messages).
  test::HealthProbe probe(domain, test::topic_namespace(), vendor());
  ASSERT_TRUE(probe.ok());
  const auto types = static_cast<uint64_t>(writes.size());
  const uint64_t writers = types + (explicit_topics ? 0 : 1);
  const auto before = probe.wait_health(
      "mimic_record",
      [&](const msg::Health& h) { return test::counter_or(h, "matched_writers", 0) >= writers; },
      milliseconds(20000));
  ASSERT_TRUE(before) << "the recorder's readers did not match the " << writers << " writers\n"
                      << rec.output();
  for (int i = 0; i < n; ++i) {
    for (auto& w : writes) w(i);
    std::this_thread::sleep_for(5ms);
  }
  // every sample is recorded before the recorder is stopped: messages since `before`, less the
  // recorder's own health messages published since (at most one per health seq)
  const uint64_t total = types * static_cast<uint64_t>(n),
                 m0 = test::counter_or(*before, "messages", 0);
  const uint64_t seq0 = before->header().seq();
  EXPECT_TRUE(probe.wait_health(
      "mimic_record",
      [&](const msg::Health& h) {
        const uint64_t own = explicit_topics ? 0 : h.header().seq() - seq0;
        return test::counter_or(h, "messages", 0) >= m0 + total + own;
      },
      milliseconds(20000)))
      << "the recorder did not record the " << total << " messages\n"
      << rec.output();
  rec.signal(SIGTERM);
  const auto code = rec.wait(milliseconds(15000));
  ASSERT_TRUE(code.has_value()) << rec.output();
  EXPECT_EQ(*code, 0) << rec.output();
  r.output = rec.output();
}

// The file has one channel per type with n messages, each decoding to the published sample.
void check_recording(Recording& r) {
  McapReader reader(r.path);
  const std::string ns = test::topic_namespace() + "/";
  std::map<std::string, const McapChannel*> by_topic;
  for (const auto& [id, ch] : reader.channels()) by_topic[ch.topic] = &ch;
  std::map<uint16_t, std::vector<const McapMessageRef*>> by_channel;
  for (const auto& m : reader.messages()) by_channel[m.channel_id].push_back(&m);
  size_t types = 0;
  std::vector<uint8_t> data;
  for_each_type(msg::AllMessages{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    const std::string topic = ns + topic_of<T>();
    ASSERT_EQ(by_topic.count(topic), 1u) << topic;
    const McapChannel& ch = *by_topic[topic];
    EXPECT_EQ(ch.message_encoding, "cdr");
    EXPECT_EQ(ch.metadata.at("mimic.topic"), topic_of<T>());
    const McapSchema& s = reader.schemas().at(ch.schema_id);
    EXPECT_EQ(s.name, msg::TypeName<T>::value);
    EXPECT_EQ(s.encoding, "omgidl");
    EXPECT_EQ(s.data, idl_schema_text());
    const auto& msgs = by_channel[ch.id];
    const auto& want = r.samples.get<T>();
    ASSERT_EQ(msgs.size(), want.size()) << topic;
    for (size_t i = 0; i < msgs.size(); ++i) {
      reader.read(*msgs[i], data);
      T got;
      std::string err;
      ASSERT_TRUE(deserialize_cdr(data.data(), data.size(), got, err)) << topic << ": " << err;
      const auto d = msg::diff(want[i], got);
      EXPECT_TRUE(d.empty()) << topic << " #" << i << ": " << d.front();
      EXPECT_EQ(msgs[i]->publish_time, static_cast<uint64_t>(want[i].header().publish_stamp_ns()));
      EXPECT_GE(msgs[i]->log_time, msgs[i]->publish_time) << "log_time is the receive time";
      EXPECT_EQ(msgs[i]->sequence, i + 1);
    }
    const auto row = table_row(r.output, topic_of<T>());
    ASSERT_GE(row.size(), 8u) << "no table row for " << topic_of<T>() << "\n" << r.output;
    EXPECT_EQ(row[2], std::to_string(r.n)) << "messages column";
    EXPECT_EQ(row[5], "0") << "gaps column";
    ++types;
  });
  EXPECT_EQ(types, 21u);
}

// Reliable readers of every type on rec/<Type>, drained into vectors.
struct AllReaders {
  std::shared_ptr<dds::Participant> p;
  std::vector<std::function<void()>> drains;
  std::vector<std::shared_ptr<void>> keep;
  Samples got;
  explicit AllReaders(int domain) : p(participant(domain, "readers")) {
    const dds::Qos q{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_,
                     1000};
    for_each_type(msg::AllMessages{}, [&](auto tag) {
      using T = typename decltype(tag)::type;
      std::shared_ptr<dds::Reader<T>> rd = p->reader<T>(topic_of<T>(), q);
      keep.push_back(rd);
      drains.push_back([rd, this] {
        for (auto& m : rd->take_all()) got.get<T>().push_back(std::move(m));
      });
    });
  }
  void drain() {
    for (auto& d : drains) d();
  }
};

// Runs mimic_play to completion while draining `drain`; returns its exit code and output.
std::pair<int, std::string> play(int domain, const std::vector<std::string>& extra,
                                 const std::function<void()>& drain = {}) {
  // node_args puts its --set options first: the recording is a positional after them, as in
  // `mimic_play --set dds.domain_id=3 run.mcap` (each --set takes exactly one value)
  test::Process pl(
      test::node_args(MIMIC_PLAY_EXE, vendor(), domain, test::topic_namespace(), extra), {}, true);
  if (!pl.started()) return {-1, "not started"};
  std::optional<int> code;
  const int64_t deadline = mono_now_ns() + 60'000'000'000LL;
  while (!(code = pl.wait(milliseconds(10))) && mono_now_ns() < deadline) {
    if (drain) drain();
  }
  if (drain) {
    for (int i = 0; i < 20; ++i) {
      drain();
      std::this_thread::sleep_for(10ms);
    }
  }
  return {code.value_or(-2), pl.output()};
}

TEST(RecordProcess, RecordsEveryMessageTypeFoundByDiscoveryAndPlaysItBackFieldByField) {
  Recording r;
  make_recording(110, 5, /*explicit_topics=*/false, r);
  if (HasFatalFailure()) return;
  check_recording(r);
  // discovery also found the recorder's own health topic
  EXPECT_FALSE(table_row(r.output, "mimic/health").empty()) << r.output;

  AllReaders readers(110);
  const auto [code, out] = play(110, {r.path, "--set", "speed=0", "--set", "wait_for_readers_s=15"},
                                [&] { readers.drain(); });
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("mimic_play: done: 105 published, 0 undecodable"), std::string::npos) << out;
  for_each_type(msg::AllMessages{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    const auto& want = r.samples.get<T>();
    const auto& got = readers.got.get<T>();
    ASSERT_EQ(got.size(), want.size()) << short_name<T>();
    for (size_t i = 0; i < got.size(); ++i) {
      const auto d = msg::diff(want[i], got[i]);
      EXPECT_TRUE(d.empty()) << short_name<T>() << " #" << i << ": " << d.front();
    }
  });
  std::remove(r.path.c_str());
}

// A synthetic recording: 26 JointCommands 40 ms apart (1.0 s) on play/timing.
std::string timing_file(std::vector<msg::JointCommand>& sent) {
  const std::string path = test_file("timing.mcap");
  McapWriter w;
  w.open(path, "", "test");
  const uint16_t s = w.add_schema("mimic::msg::JointCommand", "omgidl", idl_schema_text());
  const uint16_t c =
      w.add_channel(s, "elsewhere/play/timing", "cdr", {{"mimic.topic", "play/timing"}});
  const uint64_t t0 = 1'700'000'000'000'000'000ULL;
  for (int i = 0; i < 26; ++i) {
    msg::JointCommand m;
    msg::fill_nondefault(m, static_cast<uint64_t>(i), 2);
    m.header().seq(static_cast<uint64_t>(i + 1));
    std::vector<uint8_t> cdr;
    serialize_cdr(m, cdr);
    w.write_message(c, static_cast<uint32_t>(i + 1), t0 + static_cast<uint64_t>(i) * 40'000'000ULL,
                    t0, cdr.data(), cdr.size());
    sent.push_back(m);
  }
  w.close();
  return path;
}

TEST(RecordProcess, PlaysWithOriginalTimingFasterAndAsFastAsPossible) {
  std::vector<msg::JointCommand> sent;
  const std::string path = timing_file(sent);
  auto p = participant(111, "timing_reader");
  const dds::Qos q{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 1000};
  auto reader = p->reader<msg::JointCommand>("play/timing", q);
  for (const double speed : {1.0, 4.0, 0.0}) {
    std::vector<std::pair<msg::JointCommand, int64_t>> got;
    const auto [code, out] = play(
        111, {path, "--set", "speed=" + std::to_string(speed), "--set", "wait_for_readers_s=15"},
        [&] {
          msg::JointCommand m;
          while (reader->take_next(m)) got.emplace_back(m, mono_now_ns());
        });
    ASSERT_EQ(code, 0) << out;
    ASSERT_EQ(got.size(), sent.size()) << "speed " << speed << "\n" << out;
    for (size_t i = 0; i < got.size(); ++i) {
      const auto d = msg::diff(sent[i], got[i].first);
      EXPECT_TRUE(d.empty()) << "speed " << speed << " #" << i << ": " << d.front();
    }
    // From message 10 on: the first samples after a match can be repaired late by the reliable
    // protocol (the writer saw the reader before the reader saw the writer).
    const double span = static_cast<double>(got.back().second - got[10].second) / 1e9;
    const double expected = speed > 0 ? 15 * 0.040 / speed : 0.0;
    std::printf(
        "speed %.0f: messages 10..25 recorded 0.600 s apart, played %.3f s apart (expected %.3f "
        "s)\n",
        speed, span, expected);
    if (speed > 0) {
      EXPECT_GE(span, 0.8 * expected);  // messages are never published before their time
      EXPECT_LE(span, expected + 1.5);  // generous
    } else {
      EXPECT_LT(span, 0.5) << "speed 0 must not wait for the recorded timing";
    }
  }
  std::remove(path.c_str());
}

TEST(RecordProcess, SteppedPlaybackPublishesOneMessagePerLine) {
  std::vector<msg::JointCommand> sent;
  const std::string path = timing_file(sent);
  const std::string fifo = test_file("step.fifo");
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  auto p = participant(113, "step_reader");
  const dds::Qos q{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 1000};
  auto reader = p->reader<msg::JointCommand>("play/timing", q);
  std::string cmd = "exec";
  for (const auto& a : test::node_args(
           MIMIC_PLAY_EXE, vendor(), 113, test::topic_namespace(),
           {"--set", "input=" + path, "--set", "step=true", "--set", "wait_for_readers_s=15"})) {
    cmd += " '" + a + "'";
  }
  cmd += " < '" + fifo + "'";
  test::Process pl({"/bin/sh", "-c", cmd}, {}, true);
  ASSERT_TRUE(pl.started());
  int fd = -1;
  for (int i = 0; i < 500 && fd < 0; ++i) {  // the child opens the FIFO for reading
    fd = open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd < 0) std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(fd, 0) << std::strerror(errno);
  ASSERT_TRUE(pl.wait_for_line("mimic_play: playing", milliseconds(20000))) << pl.output();
  EXPECT_FALSE(reader->wait(500ms)) << "nothing is published before the first Enter";
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(write(fd, "\n", 1), 1);
    ASSERT_TRUE(reader->wait(3000ms)) << "step " << i << "\n" << pl.output();
    auto m = reader->take_all();
    ASSERT_EQ(m.size(), 1u) << "one message per Enter";
    EXPECT_TRUE(msg::diff(sent[static_cast<size_t>(i)], m[0]).empty());
    EXPECT_TRUE(
        pl.wait_for_line("mimic_play: step " + std::to_string(i + 1) + "/26", milliseconds(3000)));
  }
  close(fd);  // EOF on stdin ends the playback
  const auto code = pl.wait(milliseconds(10000));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << pl.output();
  EXPECT_NE(pl.output().find("stdin closed, stopping after 3 of 26"), std::string::npos)
      << pl.output();
  std::remove(fifo.c_str());
  std::remove(path.c_str());
}

TEST(RecordProcess, BadFilesEndInClearErrors) {
  std::vector<msg::JointCommand> sent;
  const std::string good = timing_file(sent);
  std::string bytes;
  {
    std::ifstream f(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto write_file = [&](const std::string& name, const std::string& content) {
    const std::string p = test_file(name);
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(content.data(), static_cast<std::streamsize>(content.size()));
    return p;
  };
  // truncated (e.g. the recorder was killed) and garbage: exit 3 with the reason
  for (const size_t cut : {bytes.size() / 2, bytes.size() - 20, size_t{12}}) {
    const auto p = write_file("trunc.mcap", bytes.substr(0, cut));
    const auto [code, out] = play(112, {p});
    EXPECT_EQ(code, 3) << out;
    EXPECT_NE(out.find("not a valid MCAP file"), std::string::npos) << out;
    EXPECT_NE(out.find("truncated"), std::string::npos) << out;
    if (cut > 100) {  // a file cut short (recorder killed) plays up to its last complete record on
                      // request
      EXPECT_NE(out.find("allow_truncated=true"), std::string::npos) << out;
      const auto [code2, out2] =
          play(112, {p, "--set", "allow_truncated=true", "--set", "speed=0"});
      EXPECT_EQ(code2, 0) << out2;
      EXPECT_NE(out2.find("complete message(s) before that"), std::string::npos) << out2;
      EXPECT_NE(out2.find("mimic_play: done: "), std::string::npos) << out2;
    }
    std::remove(p.c_str());
  }
  {
    const auto p = write_file("garbage.mcap", "this is not an MCAP file, it is a text file\n");
    const auto [code, out] = play(112, {p});
    EXPECT_EQ(code, 3) << out;
    EXPECT_NE(out.find("does not start with the MCAP magic"), std::string::npos) << out;
    std::remove(p.c_str());
  }
  {
    const auto [code, out] = play(112, {test_file("does_not_exist.mcap")});
    EXPECT_EQ(code, 3) << out;
    EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
  }
  // unknown schema + undecodable payloads next to good messages: skipped and counted
  const std::string mixed = test_file("mixed.mcap");
  std::vector<msg::JointTarget> good_targets;
  {
    McapWriter w;
    w.open(mixed, "", "test");
    const uint16_t foreign =
        w.add_schema("foo::Bar", "omgidl", "module foo { struct Bar { int32 a; }; };");
    const uint16_t cf = w.add_channel(foreign, "foo", "cdr", {});
    const uint16_t s = w.add_schema("mimic::msg::JointTarget", "omgidl", idl_schema_text());
    const uint16_t c =
        w.add_channel(s, "x/robot/joint_target", "cdr", {{"mimic.topic", "robot/joint_target"}});
    const uint8_t bar[8] = {0, 1, 0, 0, 7, 0, 0, 0};
    for (int i = 0; i < 5; ++i) {
      msg::JointTarget m;
      msg::fill_nondefault(m, static_cast<uint64_t>(i), 3);
      std::vector<uint8_t> cdr;
      serialize_cdr(m, cdr);
      if (i == 1) cdr.resize(cdr.size() / 2);                      // cut short
      if (i == 3) cdr[4 + 24] = cdr[4 + 25] = cdr[4 + 26] = 0xee;  // frame_id length garbage
      if (i != 1 && i != 3) good_targets.push_back(m);
      w.write_message(c, static_cast<uint32_t>(i + 1), 1000 + static_cast<uint64_t>(i), 0,
                      cdr.data(), cdr.size());
      w.write_message(cf, static_cast<uint32_t>(i + 1), 1000 + static_cast<uint64_t>(i), 0, bar,
                      sizeof bar);
    }
    w.close();
  }
  auto p = participant(112, "mixed_reader");
  const dds::Qos q{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 1000};
  auto reader = p->reader<msg::JointTarget>("robot/joint_target", q);
  std::vector<msg::JointTarget> got;
  {
    const auto [code, out] =
        play(112, {mixed, "--set", "speed=0", "--set", "wait_for_readers_s=15"}, [&] {
          for (auto& m : reader->take_all()) got.push_back(m);
        });
    EXPECT_EQ(code, 0) << out;
    EXPECT_NE(out.find("unknown schema 'foo::Bar'"), std::string::npos) << out;
    EXPECT_NE(out.find("done: 3 published, 2 undecodable, 5 skipped"), std::string::npos) << out;
    EXPECT_NE(out.find("does not decode"), std::string::npos) << out;
  }
  ASSERT_EQ(got.size(), good_targets.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(msg::diff(good_targets[i], got[i]).empty());
  {  // only foreign channels: nothing to play
    const auto [code, out] = play(112, {mixed, "--set", "topics=[foo]"});
    EXPECT_EQ(code, 3) << out;
    EXPECT_NE(out.find("nothing to play"), std::string::npos) << out;
  }
  {  // the recorder cannot create its file
    test::Process rec(test::node_args(MIMIC_RECORD_EXE, vendor(), 112, test::topic_namespace(),
                                      {"--set", "output=/nonexistent/dir/x.mcap"}),
                      {}, true);
    const auto code = rec.wait(milliseconds(15000));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 3) << rec.output();
    EXPECT_NE(rec.output().find("cannot create"), std::string::npos) << rec.output();
  }
  std::remove(mixed.c_str());
  std::remove(good.c_str());
}

TEST(RecordProcess, RecordsTheRealReplayToolAndPlaysItBack) {
  const std::string path = test_file("skeleton.mcap");
  std::remove(path.c_str());
  const int domain = 114;
  test::Process rec(
      test::node_args(
          MIMIC_RECORD_EXE, vendor(), domain, test::topic_namespace(),
          {"--set", "output=" + path, "--set", "topics=[operator/skeleton]", "--set",
           "duration_s=60", "--set", "discovery_s=0", "--set", "summary_json=" + path + ".json"}),
      {}, true);
  ASSERT_TRUE(rec.wait_for_line("mimic_record: recording", milliseconds(20000))) << rec.output();
  // 241 BVH frames at 120 fps once the recorder's reader matched
  test::Process rep(test::node_args(MIMIC_REPLAY_EXE, vendor(), domain, test::topic_namespace(),
                                    {"--set", "sources=[skeleton]", "--set", "end_frame=240",
                                     "--set", "wait_for_readers_s=20"}),
                    {}, true);
  ASSERT_TRUE(rep.started());
  const auto rep_code = rep.wait(milliseconds(40000));
  ASSERT_TRUE(rep_code.has_value()) << rep.output();
  EXPECT_EQ(*rep_code, 0) << rep.output();
  // mimic_replay outlives its last frame (end_linger_s) so the recorder has it; the recorder takes
  // what is queued before it closes the file
  rec.signal(SIGTERM);
  const auto code = rec.wait(milliseconds(15000));
  ASSERT_TRUE(code.has_value()) << rec.output();
  EXPECT_EQ(*code, 0) << rec.output();
  const auto row = table_row(rec.output(), "operator/skeleton");
  ASSERT_GE(row.size(), 8u) << rec.output();
  EXPECT_EQ(row[1], "Skeleton");
  const int messages = std::stoi(row[2]), gaps = std::stoi(row[5]);
  EXPECT_LE(messages + gaps, 241) << rec.output();
  EXPECT_GE(messages, 200)
      << rec.output();  // the first frame can be sent before both sides matched
  EXPECT_NEAR(std::stod(row[3]), 120.0, 30.0) << "rate column";
  {  // the same table as JSON
    std::ifstream jf(path + ".json");
    const std::string json((std::istreambuf_iterator<char>(jf)), {});
    EXPECT_NE(
        json.find("{\"topic\": \"operator/skeleton\", \"dds_topic\": \"" + test::topic_namespace() +
                  "/operator/skeleton\", \"type\": \"mimic::msg::Skeleton\", \"recorded\": true, "
                  "\"messages\": " +
                  std::to_string(messages) + ","),
        std::string::npos)
        << json;
    EXPECT_NE(json.find("\"gaps\": " + std::to_string(gaps) + ","), std::string::npos) << json;
    std::remove((path + ".json").c_str());
  }

  McapReader reader(path);
  ASSERT_EQ(reader.channels().size(), 1u);
  EXPECT_EQ(reader.channels().begin()->second.topic,
            test::topic_namespace() + "/operator/skeleton");
  EXPECT_EQ(reader.schemas().begin()->second.name, "mimic::msg::Skeleton");
  ASSERT_EQ(reader.messages().size(), static_cast<size_t>(messages));
  std::vector<msg::Skeleton> recorded;
  std::vector<uint8_t> data;
  for (const auto& m : reader.messages()) {
    reader.read(m, data);
    msg::Skeleton s;
    std::string err;
    ASSERT_TRUE(deserialize_cdr(data.data(), data.size(), s, err)) << err;
    EXPECT_EQ(s.joint_set(), "MVN_23");
    EXPECT_EQ(s.joints().size(), 23u);
    recorded.push_back(s);
  }
  // the gaps column counts exactly the frames missing between the first and the last recorded
  EXPECT_EQ(recorded.back().header().seq() - recorded.front().header().seq() + 1,
            static_cast<uint64_t>(messages + gaps));
  EXPECT_EQ(recorded.back().header().seq(), 241u) << "the last BVH frame was recorded";
  // played back at 4x to a reader: the same skeletons, in order
  auto p = participant(domain, "skeleton_reader");
  const dds::Qos q{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 1000};
  auto sk = p->reader<msg::Skeleton>("operator/skeleton", q);
  std::vector<msg::Skeleton> got;
  const auto [pcode, out] =
      play(domain, {path, "--set", "speed=4", "--set", "wait_for_readers_s=15"}, [&] {
        for (auto& m : sk->take_all()) got.push_back(m);
      });
  ASSERT_EQ(pcode, 0) << out;
  ASSERT_EQ(got.size(), recorded.size()) << out;
  for (size_t i = 0; i < got.size(); ++i) {
    const auto d = msg::diff(recorded[i], got[i]);
    EXPECT_TRUE(d.empty()) << i << ": " << d.front();
  }
  std::remove(path.c_str());
}

TEST(RecordProcess, AKilledRecorderLeavesAFilePlayableUpToItsLastFlush) {
  const std::string path = test_file("killed.mcap");
  std::remove(path.c_str());
  auto p = participant(116, "killed_publisher");
  auto w = p->writer<msg::JointCommand>("robot/joint_command", dds::Qos::command());
  test::Process rec(test::node_args(MIMIC_RECORD_EXE, vendor(), 116, test::topic_namespace(),
                                    {"--set", "output=" + path, "--set",
                                     "topics=[robot/joint_command]", "--set", "discovery_s=0"}),
                    {}, true);
  ASSERT_TRUE(rec.wait_for_line("mimic_record: subscribed", milliseconds(20000))) << rec.output();
  ASSERT_TRUE(w->wait_for_readers(1, milliseconds(15000)));
  for (int i = 0; i < 250; ++i) {  // 2.5 s at 100 Hz; the recorder flushes every second
    msg::JointCommand m;
    msg::fill_nondefault(m, static_cast<uint64_t>(i), 2);
    w->write(m);
    std::this_thread::sleep_for(10ms);
  }
  rec.signal(SIGKILL);
  ASSERT_TRUE(rec.wait(milliseconds(5000)).has_value());
  try {
    McapReader strict(path);
    FAIL() << "a file without Footer was accepted";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  McapReader lenient(path, true);
  EXPECT_FALSE(lenient.truncated().empty());
  EXPECT_GE(lenient.messages().size(), 50u) << "at least the first second was flushed";
  auto reader = p->reader<msg::JointCommand>(
      "robot/joint_command",
      dds::Qos{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 1000});
  size_t got = 0;
  w.reset();  // only mimic_play writes now
  const auto [code, out] = play(
      116,
      {path, "--set", "allow_truncated=true", "--set", "speed=0", "--set", "wait_for_readers_s=15"},
      [&] { got += reader->take_all().size(); });
  EXPECT_EQ(code, 0) << out;
  EXPECT_EQ(got, lenient.messages().size()) << out;
  std::remove(path.c_str());
}

// ---- Foxglove: @mcap/core + @foxglove/omgidl-serialization decode every recorded type ----------
using test::run_capture;

std::vector<double> json_numbers(const std::string& s) {
  std::vector<double> v;
  std::string t = s;
  for (char& c : t) {
    if (c == '[' || c == ']' || c == ',' || c == '"') c = ' ';
  }
  std::istringstream in(t);
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

bool node_found() {
  return !std::string(NODE_EXE).empty() &&
         std::string(NODE_EXE).find("NOTFOUND") == std::string::npos;
}

// tests/record/foxglove/package-lock.json (copied here by CMake) pins every package: `npm ci`
// installs exactly those versions, again whenever the lock changes (under a file lock: ctest -j
// runs two tests that need them). Empty on success, else why not.
std::string install_foxglove_packages() {
  std::string modules(RECORD_TEST_DIR);
  modules.append("/node");
  return test::npm_ci(modules, NPM_EXE);
}

TEST(RecordProcess, FoxgloveLibrariesDecodeEveryRecordedMessageType) {
  if (!node_found()) GTEST_SKIP() << "node not found at configure time";
  const std::string modules = std::string(RECORD_TEST_DIR) + "/node";
  if (const auto error = install_foxglove_packages(); !error.empty()) GTEST_SKIP() << error;
  Recording r;
  make_recording(115, 2, /*explicit_topics=*/true, r);
  if (HasFatalFailure()) return;
  int code = 0;
  const std::string out = run_capture(std::string("'") + NODE_EXE + "' '" + FOXGLOVE_SCRIPT +
                                          "' '" + modules + "' '" + r.path + "' 2>&1",
                                      code);
  std::printf("%s", out.substr(0, out.find("field ")).c_str());
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("decoded 42 messages, 21 types, 0 errors"), std::string::npos) << out;
  for_each_type(msg::AllMessages{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    EXPECT_NE(out.find(std::string("type ") + msg::TypeName<T>::value + " 2 " +
                       test::topic_namespace() + "/" + topic_of<T>() + "\n"),
              std::string::npos)
        << msg::TypeName<T>::value << "\n"
        << out;
  });
  auto field = [&](const std::string& type, const std::string& path) {
    const std::string key = "field mimic::msg::" + type + " " + path + " ";
    const auto at = out.find(key);
    if (at == std::string::npos) return std::string("(missing)");
    return out.substr(at + key.size(), out.find('\n', at) - at - key.size());
  };
  const auto& jt = r.samples.get<msg::JointTarget>()[0];
  EXPECT_EQ(field("JointTarget", "robot"), "\"" + jt.robot() + "\"");          // string
  EXPECT_EQ(json_numbers(field("JointTarget", "positions")), jt.positions());  // sequence<double>
  EXPECT_EQ(field("JointTarget", "header.seq"), "\"1\"");                      // uint64
  EXPECT_EQ(field("JointTarget", "header.frame_id"),
            "\"" + jt.header().frame_id() + "\"");  // nested string
  const auto& hs = r.samples.get<msg::Health>()[0];
  EXPECT_EQ(field("Health", "node_name"), "\"" + hs.node_name() + "\"");
  const auto& ci = r.samples.get<msg::CompressedImage>()[0];
  std::vector<double> bytes(ci.data().begin(), ci.data().end());
  EXPECT_EQ(json_numbers(field("CompressedImage", "data")), bytes);  // sequence<octet>
  std::remove(r.path.c_str());
}

// ---- ROS 2 topics: recorded as rosbag2 records them, decoded by Foxglove, played back ----------
// A JointState on rt/joint_states and a TFMessage on rt/tf (ROS 2's DDS names, outside the test's
// topic namespace: the facade never prefixes rt/ topics) found by the recorder's discovery.
TEST(RecordProcess, RecordsRos2TopicsAsRosbag2AndFoxgloveDecodesAndPlaysThemBack) {
  ASSERT_TRUE(node_found()) << "node not found at configure time (scripts/deps.sh installs it)";
  const std::string modules = std::string(RECORD_TEST_DIR) + "/node";
  const std::string npm_error = install_foxglove_packages();
  ASSERT_TRUE(npm_error.empty()) << npm_error;
  // rt/ names carry no test namespace: a domain of this process's own keeps other runs out
  const int domain = test::domain_for(0);
  const std::string path = test_file("ros2.mcap");
  std::remove(path.c_str());
  auto p = participant(domain, "ros2_publisher");
  auto js_writer = p->writer<ros2::JointState>("rt/joint_states", dds::Qos::ros2_default());
  auto tf_writer = p->writer<ros2::TFMessage>("rt/tf", dds::Qos::ros2_default());
  test::Process rec(test::node_args(MIMIC_RECORD_EXE, vendor(), domain, test::topic_namespace(),
                                    {"--set", "output=" + path, "--set", "discovery_s=1"}),
                    {}, true);
  ASSERT_TRUE(rec.wait_for_line("mimic_record: recording", milliseconds(20000))) << rec.output();
  ASSERT_TRUE(js_writer->wait_for_readers(1, milliseconds(15000))) << rec.output();
  ASSERT_TRUE(tf_writer->wait_for_readers(1, milliseconds(15000))) << rec.output();
  // the recorder's readers matched the two writers and its own health writer (see make_recording)
  test::HealthProbe probe(domain, test::topic_namespace(), vendor());
  ASSERT_TRUE(probe.ok());
  const auto before = probe.wait_health(
      "mimic_record",
      [](const msg::Health& h) { return test::counter_or(h, "matched_writers", 0) >= 3; },
      milliseconds(20000));
  ASSERT_TRUE(before) << rec.output();
  std::vector<ros2::JointState> joint_states;
  std::vector<ros2::TFMessage> tfs;
  for (int i = 0; i < 5; ++i) {
    ros2::JointState m;
    msg::fill_nondefault(m, static_cast<uint64_t>(i) * 100, 4);
    m.position()[1] = 0.1 * i - 1.0 / 3.0;  // no short decimal form: compared exactly
    ASSERT_TRUE(js_writer->write(m));
    joint_states.push_back(m);
  }
  for (int i = 0; i < 3; ++i) {
    ros2::TFMessage m;
    msg::fill_nondefault(m, static_cast<uint64_t>(i) * 100 + 7, static_cast<size_t>(i) + 1);
    ASSERT_TRUE(tf_writer->write(m));
    tfs.push_back(m);
  }
  const uint64_t m0 = test::counter_or(*before, "messages", 0), seq0 = before->header().seq();
  EXPECT_TRUE(probe.wait_health(
      "mimic_record",
      [&](const msg::Health& h) {  // 8 messages, plus the recorder's own health since `before`
        return test::counter_or(h, "messages", 0) >= m0 + 8 + (h.header().seq() - seq0);
      },
      milliseconds(20000)))
      << rec.output();
  rec.signal(SIGTERM);
  const auto code = rec.wait(milliseconds(15000));
  ASSERT_TRUE(code.has_value()) << rec.output();
  ASSERT_EQ(*code, 0) << rec.output();
  const auto js_row = table_row(rec.output(), "rt/joint_states");
  ASSERT_GE(js_row.size(), 3u) << rec.output();
  EXPECT_EQ(js_row[1], "sensor_msgs/msg/JointState");
  EXPECT_EQ(js_row[2], "5") << rec.output();
  const auto tf_row = table_row(rec.output(), "rt/tf");
  ASSERT_GE(tf_row.size(), 3u) << rec.output();
  EXPECT_EQ(tf_row[1], "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(tf_row[2], "3") << rec.output();

  // the file: rosbag2's channels and schemas (MCAP ros2 profile), the published CDR
  {
    McapReader reader(path);
    std::map<std::string, const McapChannel*> by_topic;
    for (const auto& [id, ch] : reader.channels()) by_topic[ch.topic] = &ch;
    ASSERT_EQ(by_topic.count("/joint_states"), 1u) << rec.output();
    ASSERT_EQ(by_topic.count("/tf"), 1u) << rec.output();
    std::vector<uint8_t> data;
    auto check = [&](const std::string& topic, auto tag, const auto& sent) {
      using T = typename decltype(tag)::type;
      const McapChannel& ch = *by_topic.at(topic);
      EXPECT_EQ(ch.message_encoding, "cdr");
      EXPECT_EQ(ch.metadata.at("mimic.topic"), "rt" + topic);
      EXPECT_EQ(ch.metadata.at("mimic.type"), msg::TypeName<T>::value);
      EXPECT_EQ(ch.metadata.count("offered_qos_profiles"), 1u) << "the ros2 profile requires it";
      const McapSchema& sc = reader.schemas().at(ch.schema_id);
      EXPECT_EQ(sc.name, msg::Ros2Definition<T>::name);
      EXPECT_EQ(sc.encoding, "ros2msg");
      EXPECT_EQ(sc.data, msg::Ros2Definition<T>::text);
      size_t i = 0;
      for (const auto& m : reader.messages()) {
        if (m.channel_id != ch.id) continue;
        ASSERT_LT(i, sent.size()) << topic;
        reader.read(m, data);
        std::vector<uint8_t> want;
        serialize_cdr(sent[i], want);
        EXPECT_EQ(data, want) << topic << " #" << i << ": the published CDR, byte for byte";
        EXPECT_EQ(m.publish_time, m.log_time) << "no publish stamp in ROS 2 types: log time";
        EXPECT_EQ(m.sequence, i + 1);
        ++i;
      }
      EXPECT_EQ(i, sent.size()) << topic;
    };
    check("/joint_states", std::type_identity<ros2::JointState>{}, joint_states);
    check("/tf", std::type_identity<ros2::TFMessage>{}, tfs);
  }

  // Foxglove: @mcap/core + @foxglove/rosmsg (schema text) + @foxglove/rosmsg2-serialization decode
  // every message to exactly the published values
  {
    const std::string expected = path + ".expected.jsonl";
    {
      std::ofstream f(expected);
      for (const auto& m : joint_states)
        f << "{\"topic\": \"/joint_states\", \"values\": " << to_json(m) << "}\n";
      for (const auto& m : tfs) f << "{\"topic\": \"/tf\", \"values\": " << to_json(m) << "}\n";
    }
    int ncode = 0;
    const std::string out =
        run_capture(std::string("'") + NODE_EXE + "' '" + FOXGLOVE_SCRIPT + "' '" + modules +
                        "' '" + path + "' '" + expected + "' 2>&1",
                    ncode);
    std::printf("%s", out.substr(0, out.find("field ")).c_str());
    EXPECT_EQ(ncode, 0) << out;
    EXPECT_NE(out.find("\nvalues /joint_states 5 equal\n"), std::string::npos) << out;
    EXPECT_NE(out.find("\nvalues /tf 3 equal\n"), std::string::npos) << out;
    EXPECT_NE(out.find("type sensor_msgs/msg/JointState 5 /joint_states\n"), std::string::npos)
        << out;
    EXPECT_NE(out.find("type tf2_msgs/msg/TFMessage 3 /tf\n"), std::string::npos) << out;
    EXPECT_NE(out.find("channel /joint_states ros2msg cdr "), std::string::npos) << out;
    EXPECT_NE(out.find(" 0 errors"), std::string::npos) << out;
    std::remove(expected.c_str());
  }

  // mimic_play: channel /joint_states (schema ros2msg) -> rt/joint_states, /tf -> rt/tf
  auto rp = participant(domain, "ros2_readers");
  const dds::Qos q{"test", dds::Qos::Reliability::reliable, dds::Qos::Durability::volatile_, 1000};
  auto js_reader = rp->reader<ros2::JointState>("rt/joint_states", q);
  auto tf_reader = rp->reader<ros2::TFMessage>("rt/tf", q);
  std::vector<ros2::JointState> got_js;
  std::vector<ros2::TFMessage> got_tf;
  js_writer.reset();  // only mimic_play writes now
  tf_writer.reset();
  const auto [pcode, pout] =
      play(domain, {path, "--set", "speed=0", "--set", "wait_for_readers_s=15"}, [&] {
        for (auto& m : js_reader->take_all()) got_js.push_back(m);
        for (auto& m : tf_reader->take_all()) got_tf.push_back(m);
      });
  ASSERT_EQ(pcode, 0) << pout;
  EXPECT_NE(pout.find("mimic_play: done: 8 published, 0 undecodable"), std::string::npos) << pout;
  ASSERT_EQ(got_js.size(), joint_states.size()) << pout;
  for (size_t i = 0; i < got_js.size(); ++i) {
    const auto d = msg::diff(joint_states[i], got_js[i]);
    EXPECT_TRUE(d.empty()) << "JointState #" << i << ": " << d.front();
  }
  ASSERT_EQ(got_tf.size(), tfs.size()) << pout;
  for (size_t i = 0; i < got_tf.size(); ++i) {
    const auto d = msg::diff(tfs[i], got_tf[i]);
    EXPECT_TRUE(d.empty()) << "TFMessage #" << i << ": " << d.front();
  }
  std::remove(path.c_str());

  // a file as rosbag2 writes it (no mimic.* metadata, sequence 0, profile ros2): the channel's
  // ROS 2 name gives the DDS topic; a ROS 2 type mimic does not have is skipped
  const std::string bag = test_file("rosbag2_style.mcap");
  {
    McapWriter w;
    w.open(bag, "ros2", "rosbag2-style test file");
    const uint16_t s = w.add_schema(msg::Ros2Definition<ros2::JointState>::name, "ros2msg",
                                    msg::Ros2Definition<ros2::JointState>::text);
    const uint16_t c = w.add_channel(s, "/joint_states", "cdr", {{"offered_qos_profiles", ""}});
    const uint16_t fs = w.add_schema("foo_msgs/msg/Bar", "ros2msg", "int32 a\n");
    const uint16_t fc = w.add_channel(fs, "/bar", "cdr", {{"offered_qos_profiles", ""}});
    const uint8_t bar[8] = {0, 1, 0, 0, 7, 0, 0, 0};
    for (size_t i = 0; i < 3; ++i) {
      std::vector<uint8_t> cdr;
      serialize_cdr(joint_states[i], cdr);
      const uint64_t t = 1'700'000'000'000'000'000ULL + i * 1'000'000;
      w.write_message(c, 0, t, t, cdr.data(), cdr.size());
      if (i == 0) w.write_message(fc, 0, t, t, bar, sizeof bar);
    }
    w.close();
  }
  got_js.clear();
  const auto [bcode, bout] =
      play(domain, {bag, "--set", "speed=0", "--set", "wait_for_readers_s=15"}, [&] {
        for (auto& m : js_reader->take_all()) got_js.push_back(m);
      });
  ASSERT_EQ(bcode, 0) << bout;
  EXPECT_NE(bout.find("unknown schema 'foo_msgs/msg/Bar' (not a ROS 2 type mimic has)"),
            std::string::npos)
      << bout;
  EXPECT_NE(bout.find("mimic_play: done: 3 published, 0 undecodable, 1 skipped"), std::string::npos)
      << bout;
  ASSERT_EQ(got_js.size(), 3u) << bout;
  for (size_t i = 0; i < got_js.size(); ++i) {
    const auto d = msg::diff(joint_states[i], got_js[i]);
    EXPECT_TRUE(d.empty()) << "JointState #" << i << ": " << d.front();
  }
  std::remove(bag.c_str());
}

}  // namespace
}  // namespace mimic::record
