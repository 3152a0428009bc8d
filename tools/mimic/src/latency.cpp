// `mimic latency`: per-hop latency of a running deployment (docs/latency.md, "Per-hop latency").
//
// Attaches to the stage topics of the control path (operator/body_pose -> robot/joint_target ->
// robot/joint_command -> robot/joint_state) and of the video path (robot/camera ->
// operator/stereo_view -> operator/view_presented), matches the samples of consecutive stages by
// their source stamp (the first sample of each source stamp, as `mimic monitor` does) and reports
// p50/p90/p99/max per hop and end to end. Stamps taken on the other host are moved onto this
// host's clock by an offset measured against a `mimic pong` there (NTP-style, min-RTT samples).
// Optionally runs `ddsperf ping` against a `ddsperf pong` on the peer as the raw DDS baseline.
// Writes a table (stdout), JSON, a CDF PNG and a time-series PNG.
//
// `mimic latency compare a.json b.json ...` puts several such JSON summaries side by side
// (table, Markdown, one CDF PNG per hop with a curve per run).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "commands.hpp"
#include "mimic/core/clock.hpp"
#include "mimic/core/exec_path.hpp"
#include "mimic/core/log.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/plot/plot.hpp"
#include "stage_stats.hpp"

extern char** environ;

namespace mimic::cli {
namespace {

using nlohmann::json;

// ---- stages ------------------------------------------------------------------------------------

struct StageDef {
  const char* name;
  const char* path;   // "control" | "video"
  const char* label;  // what the stage's stamp is
};
constexpr StageDef kStages[] = {
    {"body_pose", "control", "mvn_gateway publish"},
    {"joint_target", "control", "retargeter publish"},
    {"joint_command", "control", "safety_filter publish"},
    {"joint_state", "control", "robot_adapter publish"},
    {"camera", "video", "camera publish"},
    {"stereo_view", "video", "video_splitter publish"},
    {"presented", "video", "viewer presented"},
};
constexpr size_t kStageCount = std::size(kStages);

std::optional<size_t> stage_index(const std::string& name) {
  for (size_t i = 0; i < kStageCount; ++i)
    if (name == kStages[i].name) return i;
  return std::nullopt;
}
std::string known_stages() {
  std::string s;
  for (const auto& d : kStages) s += (s.empty() ? "" : ", ") + std::string(d.name);
  return s;
}

const config::OneOf kHost{{"operator", "robot"}};

struct StageTopics {
  std::string body_pose = "operator/body_pose";
  std::string joint_target = "robot/joint_target";
  std::string joint_command = "robot/joint_command";
  std::string joint_state = "robot/joint_state";
  std::string camera = "robot/camera";
  std::string stereo_view = "operator/stereo_view";
  std::string presented = "operator/view_presented";
  template <class V>
  void visit(V& v) {
    v("body_pose", body_pose, "BodyPose topic (mvn_gateway; source stamp = datagram arrival)");
    v("joint_target", joint_target, "JointTarget topic (retargeter)");
    v("joint_command", joint_command, "JointCommand topic (safety_filter)");
    v("joint_state", joint_state,
      "JointState topic (robot_adapter; source stamp of the command it applied)");
    v("camera", camera,
      "ColorImage topic (camera_gateway / robot_adapter; source stamp = capture)");
    v("stereo_view", stereo_view, "CompressedImage topic (video_splitter)");
    v("presented", presented,
      "FramePresented topic (viewer `presented_topic`; stamp = presented_ns)");
  }
  const std::string& of(size_t i) const {
    const std::string* t[] = {&body_pose, &joint_target, &joint_command, &joint_state,
                              &camera,    &stereo_view,  &presented};
    return *t[i];
  }
};

struct StageHosts {
  std::string body_pose = "operator", joint_target = "operator", joint_command = "robot",
              joint_state = "robot";
  std::string camera = "robot", stereo_view = "robot", presented = "operator";
  template <class V>
  void visit(V& v) {
    v("body_pose", body_pose, "host whose clock stamps body_pose (and its source stamp)", kHost);
    v("joint_target", joint_target, "host of the retargeter", kHost);
    v("joint_command", joint_command, "host of the safety filter", kHost);
    v("joint_state", joint_state, "host of the robot adapter", kHost);
    v("camera", camera, "host of the camera (and the capture stamp)", kHost);
    v("stereo_view", stereo_view, "host of the video splitter", kHost);
    v("presented", presented, "host of the viewer", kHost);
  }
  const std::string& of(size_t i) const {
    const std::string* t[] = {&body_pose, &joint_target, &joint_command, &joint_state,
                              &camera,    &stereo_view,  &presented};
    return *t[i];
  }
};

struct ClockConfig {
  int probes = 40;
  double rate_hz = 40;
  std::string channel = "";
  std::string qos = "command";
  double discovery_timeout_s = 5;
  double reply_timeout_s = 0.5;
  double keep_fraction = 0.25;
  bool at_end = true;
  template <class V>
  void visit(V& v) {
    v("probes", probes,
      "clock-offset probes to `mimic pong` on the other host, at start and at end (0 = do not "
      "measure)",
      config::Range{0, 100000});
    v("rate_hz", rate_hz, "probe rate", config::Range{1, 10000});
    v("channel", channel, "probe topic suffix (`mimic pong --set channel=...`)");
    v("qos", qos, "QoS profile of the probe topics (as the pong's)",
      config::OneOf{dds::Qos::names()});
    v("discovery_timeout_s", discovery_timeout_s, "how long to wait for the pong",
      config::Range{0.1, 600});
    v("reply_timeout_s", reply_timeout_s, "a probe without reply after this is lost",
      config::Range{0.001, 60});
    v("keep_fraction", keep_fraction,
      "fraction of the probes with the smallest round trip the offset is taken from",
      config::Range{0.01, 1});
    v("at_end", at_end, "measure again after the run (drift; the offset used is the mean of both)");
  }
};

struct DdsperfConfig {
  bool enabled = false;
  std::string exe = "ddsperf";
  int domain_id = 1;
  std::vector<std::string> interfaces{"lo"};
  std::vector<std::string> peers{"127.0.0.1"};
  double rate_hz = 100;
  int size = 1024;
  double duration_s = 0;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled,
      "run `ddsperf ping` against a `ddsperf pong` on the peer during the run (raw Cyclone "
      "baseline)");
    v("exe", exe, "ddsperf executable (name on PATH or path; Debian: cyclonedds-tools)");
    v("domain_id", domain_id, "DDS domain of the ddsperf pair (keep it off the pipeline's)",
      config::Range{0, 232});
    v("interfaces", interfaces, "Cyclone NetworkInterface(s) for ddsperf (names or addresses)");
    v("peers", peers, "Cyclone unicast discovery peers for ddsperf (no multicast)");
    v("rate_hz", rate_hz, "ping rate (0 = back to back: a core's worth of load)",
      config::Range{0, 100000});
    v("size", size, "ping payload bytes (ddsperf `size`)", config::Range{12, 64 << 20});
    v("duration_s", duration_s, "how long ddsperf pings (0 = duration_s of the run, else 10)",
      config::Range{0, 1e6});
  }
};

struct LatencyConfig {
  double duration_s = 10;
  double idle_exit_s = 0;
  double skip_s = 0;
  std::vector<std::string> stages{"body_pose", "joint_target", "joint_command", "joint_state",
                                  "camera",    "stereo_view",  "presented"};
  std::string local_host = "operator";
  std::string label;
  std::string note;
  std::string summary_json;
  std::string cdf_png;
  std::string timeseries_png;
  int max_samples = 1000000;
  StageTopics topics;
  StageHosts hosts;
  ClockConfig clock;
  DdsperfConfig ddsperf;
  template <class V>
  void visit(V& v) {
    v("duration_s", duration_s,
      "measure this long after the clock probes (0 = until stopped or idle)",
      config::Range{0, 1e6});
    v("idle_exit_s", idle_exit_s,
      "stop once samples were seen and then every stage stayed silent this long (0 = never)",
      config::Range{0, 3600});
    v("skip_s", skip_s,
      "leave out samples whose source stamp is within this long of the first one (warm-up)",
      config::Range{0, 3600});
    v("stages", stages,
      "stages to subscribe to (body_pose joint_target joint_command joint_state camera stereo_view "
      "presented); hops join consecutive listed stages of a path");
    v("local_host", local_host,
      "the host this tool runs on (stamps of the other host are corrected by the offset)", kHost);
    v("label", label,
      "name of this run in the summary and in `compare` (\"\" = the summary file's stem)");
    v("note", note, "free text kept in the summary (vendors, QoS, loss...)");
    v("summary_json", summary_json, "write the summary here as JSON (\"\" = no file)");
    v("cdf_png", cdf_png, "write the latency CDF of every hop here (\"\" = no plot)");
    v("timeseries_png", timeseries_png,
      "write latency over time of every hop here (\"\" = no plot)");
    v("max_samples", max_samples,
      "samples kept per stage (older ones are matched, newer ones only counted)",
      config::Range{100, 1e8});
    v.section("topics", topics, "topic of each stage");
    v.section("hosts", hosts, "which host's clock stamps each stage (operator | robot)");
    v.section("clock", clock, "clock offset to the other host (NTP-style against `mimic pong`)");
    v.section("ddsperf", ddsperf, "raw DDS baseline (Cyclone's ddsperf)");
  }
};

// ---- statistics --------------------------------------------------------------------------------

struct Summary {
  size_t count = 0;
  double min = NAN, p50 = NAN, p90 = NAN, p99 = NAN, max = NAN, mean = NAN;
};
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
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json to_json(const Summary& s) {
  return {{"count", s.count},  {"min", num(s.min)}, {"p50", num(s.p50)},  {"p90", num(s.p90)},
          {"p99", num(s.p99)}, {"max", num(s.max)}, {"mean", num(s.mean)}};
}
// 101 quantiles (0 %, 1 %, ... 100 %): enough to draw the CDF again in `compare`.
std::vector<double> quantiles(std::vector<double> v) {
  std::vector<double> q;
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  for (int p = 0; p <= 100; ++p) q.push_back(percentile(v, p));
  return q;
}
double jnum(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return NAN;
  return j[key].get<double>();
}
std::string fmt_ms(double v, int w = 8) {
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

std::string hostname_str() {
  char h[256] = {0};
  if (gethostname(h, sizeof h - 1) != 0) return "?";
  return h;
}
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

// ---- clock offset
// --------------------------------------------------------------------------------

struct OffsetEstimate {
  bool ok = false;
  int sent = 0, answered = 0;
  double offset_ns = NAN;       // remote clock - local clock
  double uncertainty_ns = NAN;  // min RTT / 2: the true offset lies within offset +- this
  double rtt_min_ns = NAN, rtt_p50_ns = NAN;
  double spread_ns = NAN;  // max - min offset among the kept samples
  int64_t at_mono_ns = 0;
};
json to_json(const OffsetEstimate& e) {
  if (!e.ok) return {{"measured", false}, {"probes", e.sent}, {"answered", e.answered}};
  return {{"measured", true},
          {"probes", e.sent},
          {"answered", e.answered},
          {"offset_us", e.offset_ns / 1e3},
          {"uncertainty_us", e.uncertainty_ns / 1e3},
          {"rtt_min_us", e.rtt_min_ns / 1e3},
          {"rtt_p50_us", e.rtt_p50_ns / 1e3},
          {"kept_spread_us", e.spread_ns / 1e3}};
}

// ---- ddsperf
// -------------------------------------------------------------------------------------

// the facade's own Cyclone configuration for these interfaces and peers (no multicast), so the
// baseline runs over the same transport settings as the pipeline's Cyclone participants
std::string ddsperf_xml(const DdsperfConfig& c) {
  dds::DdsConfig d;
  d.domain_id = c.domain_id;
  d.interfaces = c.interfaces;
  d.peers = c.peers;
  d.multicast = false;
  return dds::cyclone_config_xml(d);
}
// ddsperf prints, once a second per peer: "... size S mean Xus min Xus 50% Xus 90% Xus 99% Xus max
// Xus cnt N", where the latency is half the round trip. The first window (discovery, warm-up) is
// dropped when there are more; figures are the median of the windows' values x 2 (max: the
// largest).
json parse_ddsperf(const std::string& text, int size) {
  struct Window {
    double p50, p90, p99, max, mean;
    long cnt;
  };
  std::vector<Window> w;
  std::istringstream in(text);
  std::string line;
  const std::string key = " size " + std::to_string(size) + " mean ";
  while (std::getline(in, line)) {
    if (line.find(key) == std::string::npos) continue;
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    Window x{NAN, NAN, NAN, NAN, NAN, 0};
    for (size_t i = 0; i + 1 < tok.size(); ++i) {
      const double v = std::atof(tok[i + 1].c_str());  // "26.390us" -> 26.39
      if (tok[i] == "50%")
        x.p50 = v;
      else if (tok[i] == "90%")
        x.p90 = v;
      else if (tok[i] == "99%")
        x.p99 = v;
      else if (tok[i] == "max")
        x.max = v;
      else if (tok[i] == "mean")
        x.mean = v;
      else if (tok[i] == "cnt")
        x.cnt = std::atol(tok[i + 1].c_str());
    }
    if (std::isfinite(x.p50) && x.cnt > 0) w.push_back(x);
  }
  json j;
  if (w.empty()) return j;
  const size_t lo = w.size() > 1 ? 1 : 0;
  auto med = [&](double Window::*f) {
    std::vector<double> v;
    for (size_t i = lo; i < w.size(); ++i) v.push_back(2 * (w[i].*f));
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
  };
  long total = 0;
  double mx = 0;
  for (size_t i = lo; i < w.size(); ++i) {
    total += w[i].cnt;
    mx = std::max(mx, 2 * w[i].max);
  }
  j["windows"] = w.size() - lo;
  j["roundtrips"] = total;
  j["rtt_us"] = {{"p50", med(&Window::p50)},
                 {"p90", med(&Window::p90)},
                 {"p99", med(&Window::p99)},
                 {"max", mx},
                 {"mean", med(&Window::mean)}};
  return j;
}

class DdsperfRun {
 public:
  ~DdsperfRun() { stop(); }
  // Starts `ddsperf ping`; on failure the reason is kept for the report and nothing runs.
  void start(const DdsperfConfig& c, double duration_s) {
    cfg_ = c;
    result_ = {
        {"enabled", true}, {"size", c.size}, {"rate_hz", c.rate_hz}, {"domain_id", c.domain_id}};
    const auto exe = find_on_path(c.exe);
    if (!exe) {
      note("ddsperf not found ('" + c.exe +
           "'; Debian package cyclonedds-tools): no raw DDS baseline in this run");
      return;
    }
    result_["exe"] = *exe;
    char xml_path[] = "/tmp/mimic_latency_ddsperf_XXXXXX";
    const int xfd = mkstemp(xml_path);
    char log_path[] = "/tmp/mimic_latency_ddsperf_log_XXXXXX";
    const int lfd = mkstemp(log_path);
    if (xfd < 0 || lfd < 0) {
      note(std::string("cannot create temporary files: ") + std::strerror(errno));
      if (xfd >= 0) close(xfd), unlink(xml_path);
      if (lfd >= 0) close(lfd), unlink(log_path);
      return;
    }
    const std::string xml = ddsperf_xml(c);
    if (write(xfd, xml.data(), xml.size()) != static_cast<ssize_t>(xml.size()))
      log().warn("ddsperf: short write");
    close(xfd);
    xml_path_ = xml_path;
    log_path_ = log_path;
    duration_s_ = duration_s;
    std::vector<std::string> args{
        *exe, "-i", std::to_string(c.domain_id), "-D", std::to_string(duration_s), "ping"};
    if (c.rate_hz > 0) args.push_back(std::to_string(c.rate_hz) + "Hz");
    args.insert(args.end(), {"size", std::to_string(c.size)});
    std::string cmd;
    for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + a;
    result_["command"] = cmd;
    std::vector<std::string> env;
    for (char** e = environ; *e != nullptr; ++e)
      if (std::strncmp(*e, "CYCLONEDDS_URI=", 15) != 0) env.emplace_back(*e);
    env.push_back("CYCLONEDDS_URI=file://" + xml_path_);
    std::vector<char*> av, ev;
    for (auto& a : args) av.push_back(a.data());
    av.push_back(nullptr);
    for (auto& e : env) ev.push_back(e.data());
    ev.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, lfd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&fa, lfd, STDERR_FILENO);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    const int rc = posix_spawn(&pid_, exe->c_str(), &fa, nullptr, av.data(), ev.data());
    posix_spawn_file_actions_destroy(&fa);
    close(lfd);
    if (rc != 0) {
      pid_ = -1;
      note(std::string("cannot start ddsperf: ") + std::strerror(rc));
      return;
    }
    start_mono_ = mono_now_ns();
    log().info("ddsperf baseline: {}", cmd);
  }
  // Waits for ddsperf to end (at most its duration + 10 s), then parses its output.
  json finish() {
    if (pid_ > 0) {
      const int64_t deadline = start_mono_ + static_cast<int64_t>((duration_s_ + 10) * 1e9);
      int st = 0;
      bool done = false;
      while (mono_now_ns() < deadline) {
        if (waitpid(pid_, &st, WNOHANG) == pid_) {
          done = true;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (!done) {
        note("ddsperf did not stop in time: killed");
        stop();
      } else {
        pid_ = -1;
        result_["exit_code"] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::ifstream f(log_path_);
      std::stringstream ss;
      ss << f.rdbuf();
      const std::string text = ss.str();
      json p = parse_ddsperf(text, cfg_.size);
      if (p.empty()) {
        std::string tail = text.size() > 300 ? text.substr(text.size() - 300) : text;
        for (char& ch : tail)
          if (ch == '\n') ch = ' ';
        note(
            "ddsperf measured no round trip (is `ddsperf pong` running on the peer, same domain "
            "and config?): " +
            tail);
      } else {
        result_.update(p);
        result_["ran"] = true;
      }
    }
    cleanup_files();
    if (!result_.contains("ran")) result_["ran"] = false;
    return result_;
  }
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      for (int i = 0; i < 100 && waitpid(pid_, &st, WNOHANG) != pid_; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (waitpid(pid_, &st, WNOHANG) == 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &st, 0);
      }
      pid_ = -1;
    }
    cleanup_files();
  }
  bool started() const { return result_.contains("enabled"); }

 private:
  void note(const std::string& s) {
    log().warn("{}", s);
    result_["note"] = s;
  }
  void cleanup_files() {
    if (!xml_path_.empty()) unlink(xml_path_.c_str());
    if (!log_path_.empty()) unlink(log_path_.c_str());
    xml_path_.clear();
    log_path_.clear();
  }
  DdsperfConfig cfg_;
  json result_ = json::object();
  pid_t pid_ = -1;
  int64_t start_mono_ = 0;
  double duration_s_ = 0;
  std::string xml_path_, log_path_;
};

// ---- stage readers
// -------------------------------------------------------------------------------

struct StageReader {
  virtual ~StageReader() = default;
  // Calls f(source_stamp_ns, stage_stamp_ns) for every sample taken.
  virtual void drain(const std::function<void(int64_t, int64_t)>& f) = 0;
  virtual uint64_t gaps() const = 0;
  virtual void attach(Wakeup& w) = 0;
};
template <class T>
struct TypedReader : StageReader {
  std::unique_ptr<dds::Reader<T>> r;
  void drain(const std::function<void(int64_t, int64_t)>& f) override {
    T m;
    while (r->take_next(m)) {
      if constexpr (std::is_same_v<T, msg::FramePresented>)
        f(m.header().source_stamp_ns(), m.presented_ns());
      else
        f(m.header().source_stamp_ns(), m.header().publish_stamp_ns());
    }
  }
  uint64_t gaps() const override { return r->gaps(); }
  void attach(Wakeup& w) override { w.attach(*r); }
};
template <class T>
std::unique_ptr<StageReader> make_reader(dds::Participant& p, const std::string& topic,
                                         const dds::Qos& q) {
  auto s = std::make_unique<TypedReader<T>>();
  s->r = p.reader<T>(topic, q);
  return s;
}

struct Stage {
  size_t def = 0;
  std::string topic, host;
  std::unique_ptr<StageReader> reader;
  uint64_t samples = 0;
  FirstPerSource first;
  std::unordered_map<int64_t, int64_t> stamp_by_source;
  std::vector<int64_t> sources;  // first-per-source, in arrival order
  uint64_t overflow = 0;
};

struct Hop {
  std::string name, path, kind, from_host, to_host;
  int from = -1;  // stage index in stages_, -1 = the source stamp
  int to = 0;
  bool crosses = false, corrected = false;
  uint64_t unmatched = 0, negative = 0;
  std::vector<double> ms, t_s;
};

class LatencyNode {
 public:
  static constexpr const char* kName = "latency";
  static constexpr const char* kDescription =
      "mimic latency: per-hop latency of a running pipeline (control: body_pose -> joint_target -> "
      "joint_command -> "
      "joint_state; video: camera -> stereo_view -> presented), matched by source stamp, with the "
      "clock offset to the "
      "other host measured against `mimic pong` and an optional ddsperf baseline; table, JSON, CDF "
      "and time-series PNG. "
      "`mimic latency compare a.json b.json ...` compares runs.";
  using Config = LatencyConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    if (cfg.stages.empty())
      throw config::ConfigError("stages: empty (known: " + known_stages() + ")");
    std::vector<bool> on(kStageCount, false);
    for (const auto& s : cfg.stages) {
      const auto i = stage_index(s);
      if (!i)
        throw config::ConfigError("stages: unknown stage '" + s + "' (known: " + known_stages() +
                                  ")");
      on[*i] = true;
    }
    auto& part = ctx.participant();
    const dds::Qos deep{"latency", dds::Qos::Reliability::best_effort,
                        dds::Qos::Durability::volatile_, 4096};
    const dds::Qos video_deep{"latency_video", dds::Qos::Reliability::best_effort,
                              dds::Qos::Durability::volatile_, 32};
    for (size_t i = 0; i < kStageCount; ++i) {
      if (!on[i]) continue;
      Stage s;
      s.def = i;
      s.topic = cfg.topics.of(i);
      s.host = cfg.hosts.of(i);
      if (s.topic.empty())
        throw config::ConfigError(std::string("topics.") + kStages[i].name + ": empty");
      switch (i) {
        case 0: s.reader = make_reader<msg::BodyPose>(part, s.topic, deep); break;
        case 1: s.reader = make_reader<msg::JointTarget>(part, s.topic, deep); break;
        case 2: s.reader = make_reader<msg::JointCommand>(part, s.topic, deep); break;
        case 3: s.reader = make_reader<msg::JointState>(part, s.topic, deep); break;
        case 4: s.reader = make_reader<msg::ColorImage>(part, s.topic, video_deep); break;
        case 5: s.reader = make_reader<msg::CompressedImage>(part, s.topic, video_deep); break;
        default: s.reader = make_reader<msg::FramePresented>(part, s.topic, deep); break;
      }
      s.reader->attach(wakeup_);
      stages_.push_back(std::move(s));
    }
    remote_ = false;
    for (const auto& s : stages_) remote_ = remote_ || s.host != cfg.local_host;
    for (const char* first : {"body_pose", "camera"})
      remote_ = remote_ || cfg.hosts.of(*stage_index(first)) != cfg.local_host;
    if (cfg.clock.probes > 0 && remote_) {
      auto q = dds::Qos::by_name(cfg.clock.qos);
      if (!q) throw config::ConfigError("clock.qos: " + q.error().message);
      const std::string suffix = cfg.clock.channel.empty() ? "" : "/" + cfg.clock.channel;
      ping_ = part.writer<msg::Probe>("mimic/probe/ping" + suffix, *q);
      pong_ = part.reader<msg::Probe>("mimic/probe/pong" + suffix, *q);
    }
    label_ = !cfg.label.empty() ? cfg.label
                                : (cfg.summary_json.empty()
                                       ? std::string("run")
                                       : std::filesystem::path(cfg.summary_json).stem().string());
    origin_ = ctx.instance() + "." + std::to_string(getpid());
  }

  void activate(Context& ctx) {
    started_utc_ = utc_now();
    if (ping_) {
      if (wait_for_pong()) {
        start_offset_ = measure_offset(ctx);
      } else {
        clock_note_ = "no `mimic pong` answered within " + fmt_num(cfg_.clock.discovery_timeout_s) +
                      " s: stamps of the other host are NOT corrected";
        log().warn("clock offset: {}", clock_note_);
      }
    } else if (!remote_) {
      clock_note_ = "every stage on the local host: no correction needed";
    } else {
      clock_note_ = "clock.probes = 0: stamps of the other host are NOT corrected";
    }
    if (start_offset_.ok)
      log().info(
          "clock offset (other host - this host): {:+.1f} us +- {:.1f} us (min RTT {:.1f} us, {} "
          "of {} answered)",
          start_offset_.offset_ns / 1e3, start_offset_.uncertainty_ns / 1e3,
          start_offset_.rtt_min_ns / 1e3, start_offset_.answered, start_offset_.sent);
    if (cfg_.ddsperf.enabled) {
      const double d = cfg_.ddsperf.duration_s > 0 ? cfg_.ddsperf.duration_s
                                                   : (cfg_.duration_s > 0 ? cfg_.duration_s : 10);
      ddsperf_.start(cfg_.ddsperf, d);
    }
    // what arrived during the clock probes / discovery is not part of the measuring window
    for (auto& s : stages_) s.reader->drain([](int64_t, int64_t) {});
    start_ = mono_now_ns();
    std::printf("measuring %s\n",
                cfg_.duration_s > 0 ? (fmt_num(cfg_.duration_s) + " s").c_str() : "until stopped");
    std::fflush(stdout);
  }

  StepResult step(Context& ctx) {
    wakeup_.wait_for(std::chrono::milliseconds(50));
    const int64_t now = mono_now_ns();
    for (auto& s : stages_) {
      s.reader->drain([&](int64_t src, int64_t stamp) {
        ++s.samples;
        last_sample_ = now;
        if (!s.first.accept(src)) return;
        if (s.sources.size() >= static_cast<size_t>(cfg_.max_samples)) {
          ++s.overflow;
          return;
        }
        s.stamp_by_source.emplace(src, stamp);
        s.sources.push_back(src);
      });
    }
    uint64_t n = 0;
    for (const auto& s : stages_) n += s.samples;
    ctx.set_counter("samples", n);
    if (cfg_.duration_s > 0 && now - start_ >= static_cast<int64_t>(cfg_.duration_s * 1e9))
      return finish(ctx);
    if (cfg_.idle_exit_s > 0 && last_sample_ != 0 &&
        now - last_sample_ > static_cast<int64_t>(cfg_.idle_exit_s * 1e9))
      return finish(ctx);
    return StepResult::kContinue;
  }
  void deactivate(Context& ctx) {
    if (!finished_) finish(ctx);
  }

 private:
  static std::string fmt_num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  bool wait_for_pong() {
    const auto timeout =
        std::chrono::milliseconds(static_cast<int64_t>(cfg_.clock.discovery_timeout_s * 1000));
    if (!ping_->wait_for_readers(1, timeout)) return false;
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (pong_->matched_writers() == 0) {
      if (mono_now_ns() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  // NTP-style: t1 = send (local wall), t2 = the pong's publish stamp (remote wall), t4 = receive
  // (local wall); offset = t2 - (t1 + t4) / 2, exact when both legs take equally long and wrong by
  // at most RTT / 2 otherwise. The samples with the smallest round trip are kept.
  OffsetEstimate measure_offset(Context& ctx) {
    OffsetEstimate e;
    struct Sample {
      double rtt, offset;
    };
    std::vector<Sample> got;
    const int64_t period = static_cast<int64_t>(1e9 / cfg_.clock.rate_hz);
    int64_t next = mono_now_ns();
    msg::Probe p, r;
    p.origin(origin_);
    for (int i = 0; i < cfg_.clock.probes && !ctx.stop_requested(); ++i) {
      const uint64_t id = ++probe_id_;
      p.id(id);
      const int64_t t1 = wall_now_ns();
      const int64_t m1 = mono_now_ns();
      p.header().source_stamp_ns(t1);
      p.origin_stamp_ns(t1);
      ping_->write(p);
      ++e.sent;
      const int64_t deadline = m1 + static_cast<int64_t>(cfg_.clock.reply_timeout_s * 1e9);
      bool answered = false;
      while (!answered && mono_now_ns() < deadline) {
        if (!pong_->wait(std::chrono::nanoseconds(std::max<int64_t>(1, deadline - mono_now_ns()))))
          break;
        while (pong_->take_next(r)) {
          if (r.id() != id || r.origin() != origin_) continue;
          const int64_t t4 = wall_now_ns();
          const int64_t m4 = mono_now_ns();
          const double t2 = static_cast<double>(r.header().publish_stamp_ns());
          got.push_back({static_cast<double>(m4 - m1),
                         t2 - (static_cast<double>(t1) + static_cast<double>(t4)) / 2});
          answered = true;
        }
      }
      next += period;
      const int64_t wait = next - mono_now_ns();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    e.answered = static_cast<int>(got.size());
    e.at_mono_ns = mono_now_ns();
    if (got.empty()) return e;
    std::sort(got.begin(), got.end(),
              [](const Sample& a, const Sample& b) { return a.rtt < b.rtt; });
    std::vector<double> rtts;
    for (const auto& s : got) rtts.push_back(s.rtt);
    const size_t keep = std::max<size_t>(
        1, std::min(got.size(), static_cast<size_t>(std::ceil(cfg_.clock.keep_fraction *
                                                              static_cast<double>(got.size())))));
    std::vector<double> offs;
    for (size_t i = 0; i < keep; ++i) offs.push_back(got[i].offset);
    e.offset_ns = percentile(offs, 50);
    e.spread_ns =
        *std::max_element(offs.begin(), offs.end()) - *std::min_element(offs.begin(), offs.end());
    e.rtt_min_ns = got.front().rtt;
    e.rtt_p50_ns = percentile(rtts, 50);
    // the kept samples' own bound: the worst of them is off by at most its RTT / 2
    e.uncertainty_ns = got[keep - 1].rtt / 2;
    e.ok = true;
    return e;
  }

  StepResult finish(Context& ctx) {
    finished_ = true;
    const double measured_s = static_cast<double>(mono_now_ns() - start_) * 1e-9;
    json dp = cfg_.ddsperf.enabled ? ddsperf_.finish()
                                   : json{{"enabled", false},
                                          {"ran", false},
                                          {"note", "not run (ddsperf.enabled = false)"}};
    if (ping_ && start_offset_.ok && cfg_.clock.at_end && !ctx.stop_requested())
      end_offset_ = measure_offset(ctx);
    double offset_ns = NAN, uncertainty_ns = NAN, drift = NAN;
    if (start_offset_.ok) {
      offset_ns = start_offset_.offset_ns;
      uncertainty_ns = start_offset_.uncertainty_ns;
      if (end_offset_.ok) {
        offset_ns = (start_offset_.offset_ns + end_offset_.offset_ns) / 2;
        uncertainty_ns = std::max(start_offset_.uncertainty_ns, end_offset_.uncertainty_ns) +
                         std::abs(end_offset_.offset_ns - start_offset_.offset_ns) / 2;
        const double dt =
            static_cast<double>(end_offset_.at_mono_ns - start_offset_.at_mono_ns) * 1e-9;
        if (dt > 0) drift = (end_offset_.offset_ns - start_offset_.offset_ns) / 1e3 / dt;
      }
    }
    const bool have_offset = std::isfinite(offset_ns);
    std::vector<Hop> hops = compute_hops(have_offset ? offset_ns : 0.0, have_offset);

    // ---- table
    std::printf("== mimic latency: %s (%.1f s measured, this host = %s)\n", label_.c_str(),
                measured_s, cfg_.local_host.c_str());
    if (have_offset)
      std::printf(
          "clock offset (other host - this host): %+.1f us +- %.1f us (min RTT %.1f us; drift %s "
          "us/s)\n",
          offset_ns / 1e3, uncertainty_ns / 1e3, start_offset_.rtt_min_ns / 1e3,
          fmt_us(drift).c_str());
    else
      std::printf("clock offset: not measured (%s)\n", clock_note_.c_str());
    std::printf("%-9s %-34s %7s %9s %9s %9s %9s %9s  %s\n", "path", "hop (ms)", "count", "unmatch",
                "p50", "p90", "p99", "max", "hosts");
    for (const auto& h : hops) {
      const Summary s = summarize(h.ms);
      std::string hosts = h.from_host + (h.crosses ? " -> " + h.to_host : "");
      if (h.crosses) hosts += h.corrected ? " (offset corrected)" : " (NOT corrected)";
      std::printf("%-9s %-34s %7zu %9llu %s %s %s %s  %s\n", h.path.c_str(),
                  ((h.kind == "end_to_end" ? "= " : "") + h.name).c_str(), s.count,
                  static_cast<unsigned long long>(h.unmatched), fmt_ms(s.p50, 9).c_str(),
                  fmt_ms(s.p90, 9).c_str(), fmt_ms(s.p99, 9).c_str(), fmt_ms(s.max, 9).c_str(),
                  hosts.c_str());
    }
    std::printf("stages:");
    bool any = false;
    for (const auto& s : stages_) {
      std::printf(" %s %llu samples (%zu sources, %llu gaps)%s", kStages[s.def].name,
                  static_cast<unsigned long long>(s.samples), s.sources.size(),
                  static_cast<unsigned long long>(s.reader->gaps()),
                  &s == &stages_.back() ? "" : ";");
      any = any || s.samples > 0;
    }
    std::printf("\n");
    if (!any)
      std::printf(
          "no data: no stage topic had a sample (is the pipeline running on this "
          "domain/namespace?)\n");
    if (dp.value("ran", false))
      std::printf(
          "ddsperf baseline (%d B, %s): round trip p50 %.1f us, p90 %.1f, p99 %.1f, max %.1f us "
          "(%ld round trips)\n",
          cfg_.ddsperf.size,
          cfg_.ddsperf.rate_hz > 0 ? (fmt_num(cfg_.ddsperf.rate_hz) + " Hz").c_str()
                                   : "back to back",
          jnum(dp["rtt_us"], "p50"), jnum(dp["rtt_us"], "p90"), jnum(dp["rtt_us"], "p99"),
          jnum(dp["rtt_us"], "max"), dp.value("roundtrips", 0L));
    else
      std::printf("ddsperf baseline: %s\n", dp.value("note", std::string("not run")).c_str());

    if (!cfg_.summary_json.empty())
      write_json(hops, dp, measured_s, offset_ns, uncertainty_ns, drift, any);
    if (!cfg_.cdf_png.empty()) write_cdf(hops);
    if (!cfg_.timeseries_png.empty()) write_timeseries(hops);
    std::fflush(stdout);
    return StepResult::kDone;
  }

  std::vector<Hop> compute_hops(double offset_ns, bool corrected) {
    std::vector<Hop> hops;
    auto host_of_source = [&](const std::string& path) {
      return cfg_.hosts.of(*stage_index(path == "control" ? "body_pose" : "camera"));
    };
    auto to_local = [&](int64_t stamp, const std::string& host) {
      return static_cast<double>(stamp) - (corrected && host != cfg_.local_host ? offset_ns : 0.0);
    };
    auto fill = [&](Hop& h) {
      const std::string src_host = host_of_source(h.path);
      const Stage& b = stages_[static_cast<size_t>(h.to)];
      h.to_host = b.host;
      h.from_host = h.from < 0 ? src_host : stages_[static_cast<size_t>(h.from)].host;
      h.crosses = h.from_host != h.to_host;
      h.corrected = h.crosses && corrected;
      // the source stamps of the path: of the source itself, or of the earlier stage
      const std::vector<int64_t>& src =
          h.from < 0 ? b.sources : stages_[static_cast<size_t>(h.from)].sources;
      int64_t t0 = 0;
      for (const auto& s : stages_)
        if (kStages[s.def].path == h.path && !s.sources.empty() &&
            (t0 == 0 || s.sources.front() < t0))
          t0 = s.sources.front();
      const int64_t skip_until = t0 + static_cast<int64_t>(cfg_.skip_s * 1e9);
      const int64_t last_b = b.first.last();
      for (const int64_t source : src) {
        if (source < skip_until) continue;
        double from;
        if (h.from < 0) {
          from = to_local(source, src_host);
        } else {
          from = to_local(stages_[static_cast<size_t>(h.from)].stamp_by_source.at(source),
                          h.from_host);
        }
        const auto it = b.stamp_by_source.find(source);
        if (it == b.stamp_by_source.end()) {
          if (source < last_b) ++h.unmatched;  // newer ones may still have been on their way
          continue;
        }
        const double lat = (to_local(it->second, b.host) - from) / 1e6;
        if (lat < 0) ++h.negative;
        h.ms.push_back(lat);
        h.t_s.push_back(static_cast<double>(source - t0) * 1e-9);
      }
    };
    for (const char* path : {"control", "video"}) {
      std::vector<int> idx;
      for (size_t i = 0; i < stages_.size(); ++i)
        if (std::string(kStages[stages_[i].def].path) == path) idx.push_back(static_cast<int>(i));
      if (idx.empty()) continue;
      const std::string src_name = std::string(path) == "control" ? "source" : "capture";
      int prev = -1;
      for (int i : idx) {
        Hop h;
        h.path = path;
        h.kind = "hop";
        h.from = prev;
        h.to = i;
        h.name = (prev < 0 ? src_name
                           : std::string(kStages[stages_[static_cast<size_t>(prev)].def].name)) +
                 " -> " + kStages[stages_[static_cast<size_t>(i)].def].name;
        fill(h);
        hops.push_back(std::move(h));
        prev = i;
      }
      if (idx.size() < 2) continue;
      std::vector<int> ends{idx.back()};
      for (int i : idx)  // the safety-filtered command, the figure the one-host goal is about
        if (std::string(kStages[stages_[static_cast<size_t>(i)].def].name) == "joint_command" &&
            i != idx.back())
          ends.insert(ends.begin(), i);
      for (int e : ends) {
        Hop h;
        h.path = path;
        h.kind = "end_to_end";
        h.from = -1;
        h.to = e;
        h.name = src_name + " -> " + kStages[stages_[static_cast<size_t>(e)].def].name;
        fill(h);
        hops.push_back(std::move(h));
      }
    }
    return hops;
  }

  void write_json(const std::vector<Hop>& hops, const json& dp, double measured_s, double offset_ns,
                  double uncertainty_ns, double drift, bool any) {
    json j;
    j["tool"] = "mimic latency";
    j["label"] = label_;
    j["note"] = cfg_.note;
    j["host"] = hostname_str();
    j["local_host"] = cfg_.local_host;
    j["started_utc"] = started_utc_;
    j["duration_s"] = measured_s;
    j["skip_s"] = cfg_.skip_s;
    j["data"] = any;
    json c;
    c["measured"] = std::isfinite(offset_ns);
    c["offset_us"] = num(offset_ns / 1e3);
    c["uncertainty_us"] = num(uncertainty_ns / 1e3);
    c["drift_us_per_s"] = num(drift);
    c["note"] = clock_note_;
    c["start"] = to_json(start_offset_);
    c["end"] = to_json(end_offset_);
    j["clock"] = c;
    j["stages"] = json::array();
    for (const auto& s : stages_)
      j["stages"].push_back({{"name", kStages[s.def].name},
                             {"path", kStages[s.def].path},
                             {"topic", s.topic},
                             {"host", s.host},
                             {"stamp", kStages[s.def].label},
                             {"samples", s.samples},
                             {"sources", s.sources.size()},
                             {"gaps", s.reader->gaps()},
                             {"overflow", s.overflow}});
    j["hops"] = json::array();
    for (const auto& h : hops)
      j["hops"].push_back({{"name", h.name},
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
                           {"cdf_ms", quantiles(h.ms)}});
    j["ddsperf"] = dp;
    std::ofstream f(cfg_.summary_json);
    f << j.dump(2) << "\n";
    if (!f)
      log().error("cannot write {}", cfg_.summary_json);
    else
      std::printf("summary: %s\n", cfg_.summary_json.c_str());
  }

  void write_cdf(const std::vector<Hop>& hops) {
    std::vector<plot::Raster> panels;
    for (const char* path : {"control", "video"}) {
      plot::Plot p(1000, 380);
      double hi = 0;
      for (const auto& h : hops) {
        if (h.path != path || h.ms.empty()) continue;
        std::vector<double> x = h.ms;
        std::sort(x.begin(), x.end());
        std::vector<double> y;
        for (size_t i = 0; i < x.size(); ++i)
          y.push_back(static_cast<double>(i + 1) / static_cast<double>(x.size()));
        hi = std::max(hi, percentile(x, 99.5));
        plot::SeriesStyle st;
        if (h.kind == "end_to_end") st.line = plot::LineStyle::kDashed;
        p.add_series(h.name + (h.kind == "end_to_end" ? " (end to end)" : ""), x, y, st);
      }
      if (p.series_count() == 0) continue;
      p.set_title(label_ + ": " + path + " path, latency CDF (x to the largest p99.5)")
          .set_x_label("latency [ms]")
          .set_y_label("fraction")
          .set_y_range(0, 1.02)
          .set_x_range(0, hi > 0 ? hi * 1.05 : 1);
      append_panel(p, panels);
    }
    write_panels(panels, cfg_.cdf_png, "CDF");
  }

  void write_timeseries(const std::vector<Hop>& hops) {
    std::vector<plot::Raster> panels;
    for (const auto& h : hops) {
      if (h.kind != "hop" || h.ms.empty()) continue;
      plot::Plot p(1000, 240);
      plot::SeriesStyle st;
      st.line = plot::LineStyle::kMarkers;
      st.thickness = 1;
      p.set_title(label_ + ": " + h.name)
          .set_x_label("time [s] (source stamp)")
          .set_y_label("ms")
          .set_legend(false);
      p.add_series(h.name, h.t_s, h.ms, st);
      append_panel(p, panels);
    }
    write_panels(panels, cfg_.timeseries_png, "time series");
  }

  static void append_panel(const plot::Plot& p, std::vector<plot::Raster>& panels) {
    auto r = p.render();
    if (!r) {
      log().warn("latency plot: {}", r.error().message);
      return;
    }
    panels.push_back(std::move(*r));
  }
  static void write_panels(const std::vector<plot::Raster>& panels, const std::string& file,
                           const char* what) {
    if (panels.empty()) {
      std::printf("%s: no data to plot, %s not written\n", what, file.c_str());
      return;
    }
    if (auto ok = plot::write_png_column(file, panels))
      std::printf("%s: %s\n", what, file.c_str());
    else
      log().error("{}", ok.error().message);
  }

  Config cfg_;
  std::vector<Stage> stages_;
  Wakeup wakeup_;
  std::unique_ptr<dds::Writer<msg::Probe>> ping_;
  std::unique_ptr<dds::Reader<msg::Probe>> pong_;
  OffsetEstimate start_offset_, end_offset_;
  std::string clock_note_, label_, origin_, started_utc_;
  uint64_t probe_id_ = 0;
  bool remote_ = false, finished_ = false;
  int64_t start_ = 0, last_sample_ = 0;
  DdsperfRun ddsperf_;
};

// ---- compare ------------------------------------------------------------------------------------

struct CompareConfig {
  std::vector<std::string> inputs;
  std::vector<std::string> labels;
  std::string markdown;
  std::string cdf_png;
  template <class V>
  void visit(V& v) {
    v("inputs", inputs,
      "summary JSON files of `mimic latency` (positional arguments of `compare`)");
    v("labels", labels, "column names, one per input ([] = each summary's label)");
    v("markdown", markdown, "also write the tables as Markdown here (\"\" = no file)");
    v("cdf_png", cdf_png, "write one CDF panel per hop with a curve per run here (\"\" = no plot)");
  }
};

struct Run {
  std::string label, file;
  json j;
};

class CompareNode {
 public:
  static constexpr const char* kName = "latency compare";
  static constexpr const char* kDescription =
      "mimic latency compare a.json b.json ...: side-by-side table (and Markdown, combined CDF "
      "PNG) of `mimic latency` "
      "summaries.";
  using Config = CompareConfig;

  void configure(const Config& cfg, Context&) {
    cfg_ = cfg;
    if (cfg.inputs.empty())
      throw config::ConfigError(
          "inputs: no summary file given (mimic latency compare a.json b.json ...)");
    if (!cfg.labels.empty() && cfg.labels.size() != cfg.inputs.size())
      throw config::ConfigError("labels: " + std::to_string(cfg.labels.size()) + " labels for " +
                                std::to_string(cfg.inputs.size()) + " inputs");
    for (size_t i = 0; i < cfg.inputs.size(); ++i) {
      const auto& f = cfg.inputs[i];
      std::ifstream in(f);
      if (!in) throw config::ConfigError("inputs: cannot read '" + f + "'");
      Run r;
      r.file = f;
      try {
        r.j = json::parse(in);
      } catch (const std::exception& e) {
        throw config::ConfigError("inputs: '" + f + "' is not valid JSON (" + e.what() + ")");
      }
      if (!r.j.is_object() || !r.j.contains("hops") || !r.j["hops"].is_array())
        throw config::ConfigError("inputs: '" + f +
                                  "' is not a `mimic latency` summary (no \"hops\" array)");
      for (const auto& h : r.j["hops"])
        if (!h.is_object() || !h.contains("name") || !h["name"].is_string() ||
            !h.contains("latency_ms") || !h["latency_ms"].is_object())
          throw config::ConfigError("inputs: '" + f + "': a hop without \"name\" / \"latency_ms\"");
      r.label = !cfg.labels.empty() ? cfg.labels[i]
                                    : (r.j.contains("label") && r.j["label"].is_string()
                                           ? r.j["label"].get<std::string>()
                                           : std::filesystem::path(f).stem().string());
      runs_.push_back(std::move(r));
    }
  }
  void activate(Context&) {}
  StepResult step(Context&) {
    // hop names in first-seen order
    std::vector<std::pair<std::string, std::string>> names;  // (name, kind)
    for (const auto& r : runs_)
      for (const auto& h : r.j["hops"]) {
        const std::string n = h["name"].get<std::string>();
        const std::string k = h.value("kind", std::string("hop"));
        if (std::find_if(names.begin(), names.end(), [&](const auto& x) { return x.first == n; }) ==
            names.end())
          names.emplace_back(n, k);
      }
    std::ostringstream txt, md;
    txt << "== latency comparison, ms: p50 / p90 / p99 / max (count)\n";
    auto cell = [&](const Run& r, const std::string& name) -> std::string {
      const json* h = hop(r, name);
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
    for (const auto& r : runs_) {
      const json c = r.j.value("clock", json::object());
      const json d = r.j.value("ddsperf", json::object());
      const json st = c.value("start", json::object());
      char b[512];
      std::string dd = d.value("ran", false)
                           ? fmt2(jnum(d.value("rtt_us", json::object()), "p50")) + " / " +
                                 fmt2(jnum(d.value("rtt_us", json::object()), "p99"))
                           : "n/a (" + d.value("note", std::string("not run")) + ")";
      std::snprintf(b, sizeof b, "| %s | %s | %.1f | %s | %s | %s | %s |\n", r.label.c_str(),
                    r.j.value("note", std::string()).c_str(), jnum(r.j, "duration_s"),
                    fmt_us(jnum(c, "offset_us")).c_str(), fmt2(jnum(c, "uncertainty_us")).c_str(),
                    fmt2(jnum(st, "rtt_min_us")).c_str(), dd.c_str());
      md << b;
      txt << "run " << r.label << " (" << r.file << "): " << r.j.value("note", std::string())
          << "\n  clock offset "
          << (c.value("measured", false) ? fmt_us(jnum(c, "offset_us")) + " us +- " +
                                               fmt2(jnum(c, "uncertainty_us")) + " us"
                                         : "not measured")
          << "; ddsperf " << dd << "\n";
    }
    for (const char* kind : {"hop", "end_to_end"}) {
      md << "\n**" << (std::string(kind) == "hop" ? "Per hop" : "End to end")
         << "** (ms: p50 / p90 / p99 / max (count))\n\n| "
         << (std::string(kind) == "hop" ? "hop" : "path") << " |";
      for (const auto& r : runs_) md << " " << r.label << " |";
      md << "\n|---|";
      for (size_t i = 0; i < runs_.size(); ++i) md << "---|";
      md << "\n";
      txt << "\n" << (std::string(kind) == "hop" ? "per hop" : "end to end") << "\n";
      char b[64];
      std::snprintf(b, sizeof b, "%-30s", "");
      txt << b;
      for (const auto& r : runs_) {
        std::snprintf(b, sizeof b, " | %-38s", r.label.substr(0, 38).c_str());
        txt << b;
      }
      txt << "\n";
      for (const auto& [n, k] : names) {
        if (k != kind) continue;
        md << "| " << n << " |";
        std::snprintf(b, sizeof b, "%-30s", n.substr(0, 30).c_str());
        txt << b;
        for (const auto& r : runs_) {
          const std::string c = cell(r, n);
          md << " " << c << " |";
          std::snprintf(b, sizeof b, " | %-38s", c.c_str());
          txt << b;
        }
        md << "\n";
        txt << "\n";
      }
    }
    std::printf("%s", txt.str().c_str());
    if (!cfg_.markdown.empty()) {
      std::ofstream f(cfg_.markdown);
      f << md.str();
      if (!f) throw std::runtime_error("cannot write " + cfg_.markdown);
      std::printf("markdown: %s\n", cfg_.markdown.c_str());
    }
    if (!cfg_.cdf_png.empty()) write_cdf(names);
    std::fflush(stdout);
    return StepResult::kDone;
  }
  void deactivate(Context&) {}

 private:
  static std::string fmt2(double v) {
    if (!std::isfinite(v)) return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    return b;
  }
  static const json* hop(const Run& r, const std::string& name) {
    for (const auto& h : r.j["hops"])
      if (h["name"] == name) return &h;
    return nullptr;
  }
  void write_cdf(const std::vector<std::pair<std::string, std::string>>& names) {
    std::vector<plot::Raster> panels;
    for (const auto& [n, k] : names) {
      plot::Plot p(1000, 300);
      double hi = 0;
      for (size_t i = 0; i < runs_.size(); ++i) {
        const json* h = hop(runs_[i], n);
        if (!h || !h->contains("cdf_ms") || !(*h)["cdf_ms"].is_array() || (*h)["cdf_ms"].size() < 2)
          continue;
        std::vector<double> x, y;
        const auto& q = (*h)["cdf_ms"];
        for (size_t a = 0; a < q.size(); ++a) {
          if (!q[a].is_number()) continue;
          x.push_back(q[a].get<double>());
          y.push_back(static_cast<double>(a) / static_cast<double>(q.size() - 1));
        }
        if (x.size() < 2) continue;
        hi = std::max(hi, x[x.size() * 99 / 100]);
        plot::SeriesStyle st;
        st.color = plot::Plot::palette(i);
        p.add_series(runs_[i].label, x, y, st);
      }
      if (p.series_count() == 0) continue;
      p.set_title(n + (k == "end_to_end" ? " (end to end)" : "") + ": CDF per run")
          .set_x_label("latency [ms]")
          .set_y_label("fraction")
          .set_y_range(0, 1.02)
          .set_x_range(0, hi > 0 ? hi * 1.1 : 1);
      auto r = p.render();
      if (!r) {
        log().warn("compare plot {}: {}", n, r.error().message);
        continue;
      }
      panels.push_back(std::move(*r));
    }
    if (panels.empty()) {
      std::printf("CDF: no data to plot, %s not written\n", cfg_.cdf_png.c_str());
      return;
    }
    if (auto ok = plot::write_png_column(cfg_.cdf_png, panels))
      std::printf("CDF: %s\n", cfg_.cdf_png.c_str());
    else
      throw std::runtime_error(ok.error().message);
  }

  Config cfg_;
  std::vector<Run> runs_;
};

}  // namespace

int latency_main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "compare") == 0) {
    // `compare a.json b.json [options]`: the leading non-option arguments are the inputs.
    std::vector<std::string> args{"mimic latency compare"};
    std::vector<std::string> inputs;
    int i = 2;
    for (; i < argc && argv[i][0] != '-'; ++i) inputs.emplace_back(argv[i]);
    for (; i < argc; ++i) args.emplace_back(argv[i]);
    if (!inputs.empty()) {
      std::string list = "inputs=[";
      for (size_t k = 0; k < inputs.size(); ++k) list += (k ? "," : "") + json(inputs[k]).dump();
      list += "]";
      args.insert(args.begin() + 1, {"--set", list});
    }
    // no DDS traffic beyond this host's loopback
    std::vector<char*> av;
    for (auto& a : args) av.push_back(a.data());
    av.push_back(nullptr);
    return run<CompareNode>(static_cast<int>(args.size()), av.data());
  }
  return run<LatencyNode>(argc, argv);
}

}  // namespace mimic::cli
