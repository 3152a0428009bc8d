#include "node.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "mimic/core/clock.hpp"
#include "mimic/core/exec_path.hpp"
#include "mimic/robot_model/profile.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::console {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string exe_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

// A tool the console starts: beside the console (an install's bin/), in the build tree, on PATH.
std::string find_tool(const std::string& name, const std::string& build_subdir) {
  const std::string here = exe_dir();
  for (const std::string& p : {here + "/" + name, here + "/../../" + build_subdir + "/" + name})
    if (is_executable_file(p)) return fs::weakly_canonical(p).string();
  return find_on_path(name).value_or("");
}

bool loopback(const std::string& address) {
  return address.rfind("127.", 0) == 0 || address == "::1" || address == "localhost";
}

std::string random_token() {
  unsigned char b[16] = {};
  std::ifstream f("/dev/urandom", std::ios::binary);
  f.read(reinterpret_cast<char*>(b), sizeof b);
  if (!f) throw StartError("cannot read /dev/urandom for an access token");
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned char c : b) {
    s.push_back(hex[c >> 4]);
    s.push_back(hex[c & 15]);
  }
  return s;
}

std::string stamp_name() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char s[32];
  std::strftime(s, sizeof s, "%Y%m%d-%H%M%S", &tm);
  return s;
}

std::string read_whole(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

std::map<std::string, StaticFile> load_web(const std::string& dir) {
  std::map<std::string, StaticFile> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    files["/" + name] = StaticFile{content_type_of(name), read_whole(e.path())};
  }
  if (files.count("/index.html") != 0) files["/"] = files["/index.html"];
  return files;
}

std::string web_dir_of(const std::string& configured) {
  if (!configured.empty()) return configured;
  const std::string here = exe_dir();
  for (const std::string& d : {here + "/web", here + "/../share/mimic/console/web",
                               std::string(MIMIC_CONSOLE_SOURCE_WEB_DIR)})
    if (fs::exists(d + "/index.html")) return d;
  return here + "/web";
}

}  // namespace

ConsoleNode::ConsoleNode() = default;
ConsoleNode::~ConsoleNode() {
  if (server_) server_->stop();
}

void ConsoleNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  auto profile = robot_model::RobotProfile::load_by_id(cfg.robot);
  if (!profile) throw config::ConfigError("robot: " + profile.error().message);
  joints_ = profile->joint_names();
  if (cfg.plot_joints.size() > kMaxPlotJoints)
    throw config::ConfigError("plot_joints: at most " + std::to_string(kMaxPlotJoints));
  for (const auto& j : cfg.plot_joints)
    if (std::find(joints_.begin(), joints_.end(), j) == joints_.end())
      throw config::ConfigError("plot_joints: '" + j + "' is not a joint of " + cfg.robot);
  view_ = ConsoleView(ViewOptions{cfg.alive_timeout_s, cfg.latency_window_s});
  view_.set_plot_joints(cfg.plot_joints);

  ServerOptions so;
  so.bind = cfg.bind;
  so.port = static_cast<uint16_t>(cfg.port);
  so.max_clients = static_cast<size_t>(cfg.max_clients);
  so.io_nice = cfg.server_nice;
  so.foxglove = cfg.foxglove;
  so.foxglove_origins = cfg.foxglove_origins;
  so.tls_cert = cfg.tls_cert;
  so.tls_key = cfg.tls_key;
  so.name = "mimic console (" + ctx.instance() + ")";
  if (!cfg.token.empty() && !cfg.token_file.empty())
    throw config::ConfigError("token and token_file: give one");
  so.token = cfg.token;
  if (!cfg.token_file.empty()) {
    std::ifstream f(cfg.token_file);
    if (!f) throw config::ConfigError("token_file: cannot read " + cfg.token_file);
    std::getline(f, so.token);
    while (!so.token.empty() && std::isspace(static_cast<unsigned char>(so.token.back())))
      so.token.pop_back();
    if (so.token.empty()) throw config::ConfigError("token_file: " + cfg.token_file + " is empty");
  }
  if (!so.token.empty() && so.token.size() < 16)
    throw config::ConfigError("token: at least 16 characters");
  for (char c : so.token)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.')
      throw config::ConfigError("token: letters, digits, '-', '_' and '.' only (it goes in URLs)");
  if (so.token.empty() && !loopback(cfg.bind)) so.token = random_token();
  const std::string web = web_dir_of(cfg.web_dir);
  so.files = load_web(web);
  if (so.files.count("/") == 0)
    throw StartError("web_dir: no index.html in " + web + " (the page is components/console/web)");

  WebServer::Handlers h;
  h.console_text = [this](uint64_t client, const std::string& text) {
    // an e-stop never waits behind other requests, and is never dropped for a full queue
    const bool estop = text.size() < 256 && text.find("\"estop\"") != std::string::npos;
    bool queued = true;
    {
      std::lock_guard<std::mutex> lock(incoming_mutex_);
      if (estop)
        incoming_.push_front({client, text});
      else if (incoming_.size() < 256)
        incoming_.push_back({client, text});
      else
        queued = false;
    }
    if (!queued) server_->console_send(client, result_json("", false, "busy: too many requests"));
    wakeup_.notify();
  };
  h.foxglove_interest = [this](uint32_t channel, int delta) {
    {
      std::lock_guard<std::mutex> lock(incoming_mutex_);
      interest_.emplace_back(channel, delta);
    }
    wakeup_.notify();
  };
  server_ = std::make_unique<WebServer>(so, h);
  json hello{{"op", "hello"},
             {"version", 1},
             {"console", ctx.instance()},
             {"robot", cfg.robot},
             {"joints", joints_},
             {"plot_joints", cfg.plot_joints},
             {"view_stale_s", cfg.view_stale_s},
             {"state_rate_hz", cfg.state_rate_hz}};
  server_->set_console_hello(hello.dump());

  auto& p = ctx.participant();
  health_ = p.reader<msg::Health>("mimic/health",
                                  dds::Qos{"console_health", dds::Qos::Reliability::reliable,
                                           dds::Qos::Durability::transient_local, 256});
  const auto sensor = dds::Qos::sensor_stream();
  body_ = p.reader<msg::BodyPose>("operator/body_pose", sensor);
  target_ = p.reader<msg::JointTarget>("robot/joint_target", sensor);
  command_ = p.reader<msg::JointCommand>("robot/joint_command", sensor);
  state_ = p.reader<msg::JointState>("robot/joint_state", sensor);
  safety_ = p.reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
  walk_ = p.reader<msg::WalkCommand>("robot/walk_command", sensor);
  speech_in_ = p.reader<msg::Speech>("robot/speech", dds::Qos::command());
  camera_ = p.reader<msg::ColorImage>("robot/camera", dds::Qos::video());
  stereo_ = p.reader<msg::CompressedImage>("operator/stereo_view", dds::Qos::video());
  wakeup_.attach(*health_, *body_, *target_, *command_, *state_, *safety_, *walk_, *speech_in_,
                 *camera_, *stereo_);
  estop_ = p.writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
  // every e-stop event, also the console's own: a reset withdraws this console's engage from what
  // processes that start later receive (see drain())
  estop_in_ = p.reader<msg::EStop>("safety/estop", dds::Qos::event_latched());
  speech_ = p.writer<msg::Speech>("robot/speech", dds::Qos::command());
  mode_ = p.writer<msg::ModeRequest>("robot/mode_request", dds::Qos::command());
  posture_ = p.writer<msg::PostureRequest>("robot/posture_request", dds::Qos::command());
  record_exe_ = find_tool("mimic_record", "tools/record");
  mimic_exe_ = find_tool("mimic", "tools/mimic");

  if (auto r = server_->start(); !r)
    throw StartError("cannot serve on " + cfg.bind + ":" + std::to_string(cfg.port) + ": " +
                     r.error().message);
  const std::string host = cfg.bind == "0.0.0.0" || cfg.bind == "::" ? "<this host>" : cfg.bind;
  std::printf("console: serving %s://%s:%u/%s (page; WebSocket %s and %s on the same port)\n",
              server_->tls() ? "https" : "http", host.c_str(), server_->port(),
              so.token.empty() ? "" : ("?token=" + so.token).c_str(), kConsoleSubprotocol,
              cfg.foxglove ? kFoxgloveSubprotocol : "(foxglove off)");
  std::fflush(stdout);
  log().info("console: page from {}, {} joints of {}", web, joints_.size(), cfg.robot);
}

void ConsoleNode::activate(Context& ctx) {
  const int64_t now = mono_now_ns();
  next_state_ = now;
  next_channels_ = now;
  ctx.set_status(msg::STATUS_OK);
}

std::vector<std::string> ConsoleNode::dds_args(Context& ctx) const {
  const auto& d = ctx.participant().config();
  return {"--set", "dds.vendor=" + std::string(dds::to_string(ctx.participant().vendor())),
          "--set", "dds.domain_id=" + std::to_string(d.domain_id),
          "--set", "dds.topic_namespace=" + d.topic_namespace};
}

Expected<void> ConsoleNode::start_runner(Runner& r, const std::vector<std::string>& argv,
                                         const std::string& what, int64_t now) {
  if (auto s = r.child.start(argv); !s) return s;
  r.what = what;
  r.started_mono = now;
  r.tail.clear();
  r.error.clear();
  return {};
}

std::string ConsoleNode::act(const Request& r, Context& ctx) {
  const int64_t now = mono_now_ns();
  auto estop = [&](bool engage, bool reset, bool enable, const std::string& reason) {
    msg::EStop e;
    e.engage(engage);
    e.reset(reset);
    e.enable(enable);
    e.source("console:" + ctx.instance());
    e.reason(reason);
    e.header().source_stamp_ns(wall_now_ns());
    estop_->write(e);
  };
  switch (r.op) {
    case Op::estop:
      estop(true, false, false, "e-stop on the console page");
      engaged_ = true;
      ++estops_;
      log().warn("console: e-stop engaged from a page");
      return "";
    case Op::reset:
    case Op::enable: {
      if (!r.confirm) return std::string(to_string(r.op)) + " needs \"confirm\": true";
      auto it = sent_at_.find(*r.view_seq);
      if (it == sent_at_.end() ||
          static_cast<double>(now - it->second) * 1e-9 > cfg_.view_stale_s) {
        const double age = it == sent_at_.end() ? -1 : static_cast<double>(now - it->second) * 1e-9;
        return std::string(to_string(r.op)) + " refused: the page's view is stale (" +
               (age < 0 ? std::string("state ") + std::to_string(*r.view_seq) + " unknown"
                        : "its newest state is " + std::to_string(age).substr(0, 4) + " s old") +
               ", limit " + std::to_string(cfg_.view_stale_s).substr(0, 4) + " s)";
      }
      if (r.op == Op::reset) {
        estop(false, true, false, "reset confirmed on the console page");
        ++resets_;
        log().warn("console: e-stop reset from a page (confirmed)");
      } else {
        if (auto s = view_.safety(); s && s->estop_latched())
          return "enable refused: the e-stop is latched; reset it first";
        estop(false, false, true, "enable confirmed on the console page");
        ++enables_;
        log().warn("console: motion enabled from a page (confirmed)");
      }
      return "";
    }
    case Op::say: {
      msg::Speech s;
      s.text(r.text);
      s.language(r.language.empty() ? "en" : r.language);
      s.header().source_stamp_ns(wall_now_ns());
      speech_->write(s);
      return "";
    }
    case Op::mode: {
      msg::ModeRequest m;
      m.robot(cfg_.robot);
      m.mode(r.mode == "idle"      ? msg::MODE_IDLE
             : r.mode == "gamepad" ? msg::MODE_GAMEPAD
                                   : msg::MODE_FULL_BODY);
      m.reason("console page");
      m.header().source_stamp_ns(wall_now_ns());
      mode_->write(m);
      return "";
    }
    case Op::posture: {
      msg::PostureRequest p;
      p.robot(cfg_.robot);
      p.posture(r.posture);
      p.blend_time_s(2.0f);
      p.header().source_stamp_ns(wall_now_ns());
      posture_->write(p);
      return "";
    }
    case Op::plot:
      for (const auto& j : r.joints)
        if (std::find(joints_.begin(), joints_.end(), j) == joints_.end())
          return "plot: '" + j + "' is not a joint of " + cfg_.robot;
      view_.set_plot_joints(r.joints);
      return "";
    case Op::record: {
      if (!r.start) {
        if (!record_.child.running()) return "no recording is running";
        record_.child.stop();
        return "";
      }
      if (record_.child.running()) return "a recording is running (" + record_.what + ")";
      if (record_exe_.empty()) return "mimic_record not found (beside the console, or on PATH)";
      std::error_code ec;
      fs::create_directories(cfg_.record_dir, ec);
      if (ec) return "record_dir " + cfg_.record_dir + ": " + ec.message();
      const std::string file = cfg_.record_dir + "/console-" + stamp_name() + ".mcap";
      std::vector<std::string> argv{record_exe_, "--set", "output=" + file, "--log-level", "warn"};
      for (const auto& a : dds_args(ctx)) argv.push_back(a);
      for (const auto& a : cfg_.record_args) argv.push_back(a);
      if (auto s = start_runner(record_, argv, file, now); !s) return s.error().message;
      log().info("console: recording to {}", file);
      return "";
    }
    case Op::calibrate: {
      if (!r.start) {
        if (!calibrate_.child.running()) return "no calibration is running";
        calibrate_.child.stop();
        return "";
      }
      if (calibrate_.child.running()) return "a calibration session is running";
      if (mimic_exe_.empty()) return "the mimic CLI was not found (beside the console, or on PATH)";
      const std::string dir = cfg_.calibration_dir + "/" + stamp_name();
      std::vector<std::string> argv{
          mimic_exe_, "calibrate",      "--set",       "robot=" + cfg_.robot,
          "--set",    "out_dir=" + dir, "--log-level", "warn"};
      for (const auto& a : dds_args(ctx)) argv.push_back(a);
      for (const auto& a : cfg_.calibrate_args) argv.push_back(a);
      if (auto s = start_runner(calibrate_, argv, dir, now); !s) return s.error().message;
      calib_ = Calibration{};
      log().info("console: calibration session into {}", dir);
      return "";
    }
  }
  return "unhandled request";
}

void ConsoleNode::handle(uint64_t client, const std::string& text, Context& ctx) {
  ++requests_;
  auto parsed = parse_request(text);
  if (auto* e = std::get_if<RequestError>(&parsed)) {
    ++refused_;
    server_->console_send(client, result_json(e->id, false, e->message));
    return;
  }
  const Request& r = std::get<Request>(parsed);
  const std::string error = act(r, ctx);
  if (!error.empty()) {
    ++refused_;
    log().info("console: {} refused: {}", to_string(r.op), error);
  }
  server_->console_send(client, result_json(r.id, error.empty(), error));
}

void ConsoleNode::drain(Context& ctx, int64_t now) {
  const int64_t wall = wall_now_ns();
  msg::Health h;
  while (health_->take_next(h)) view_.on_health(h, now);
  msg::BodyPose b;
  while (body_->take_next(b)) view_.on_stage(0, b.header().source_stamp_ns(), wall, now);
  msg::JointTarget t;
  while (target_->take_next(t)) {
    view_.on_stage(1, t.header().source_stamp_ns(), wall, now);
    view_.on_joints(Series::target, t.names(), t.positions(), t.header().publish_stamp_ns());
    view_.on_mode(t.mode(), now);
  }
  msg::JointCommand c;
  while (command_->take_next(c)) {
    view_.on_stage(2, c.header().source_stamp_ns(), wall, now);
    view_.on_joints(Series::command, c.names(), c.positions(), c.header().publish_stamp_ns());
  }
  msg::JointState s;
  while (state_->take_next(s)) {
    view_.on_stage(3, s.header().source_stamp_ns(), wall, now);
    view_.on_joints(Series::state, s.names(), s.positions(), s.header().publish_stamp_ns());
  }
  msg::SafetyStatus st;
  while (safety_->take_next(st)) view_.on_safety(st, now);
  msg::WalkCommand w;
  while (walk_->take_next(w)) view_.on_walk(w, now);
  msg::Speech sp;
  while (speech_in_->take_next(sp)) view_.on_speech(sp.text(), now);
  // The engage stays in the writer's history (transient local) for processes that start later,
  // until the e-stop is reset (by anyone, this console too): then the history goes with a new
  // writer - once the reset is acknowledged - so a restarted filter or adapter is not latched
  // again by an engage that was already reset (as gamepad_gateway does).
  if (retired_estop_ &&
      (now >= retire_at_ || retired_estop_->flush(std::chrono::milliseconds(1)))) {
    retired_estop_.reset();
    log().info("console: this console's engage is withdrawn for late joiners");
  }
  msg::EStop ev;
  while (estop_in_->take_next(ev)) {
    if (engaged_ && ev.reset() && !ev.engage()) {
      // the old writer goes once its reset is acknowledged (checked every step, at most 2 s), not
      // waited for here; the new one is matched long before the next e-stop a person presses
      retired_estop_ = std::move(estop_);
      retire_at_ = now + 2'000'000'000LL;
      estop_ = ctx.participant().writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
      engaged_ = false;
      log().info("console: e-stop reset by '{}'", ev.source());
    }
  }
  const bool pages = server_->console_clients() > 0;
  // the camera: the newest frame, JPEG-encoded at camera_rate_hz while a page is open
  if (auto img = camera_->take_latest()) {
    view_.on_video(0, img->width(), img->height(), now);
    if (pages && cfg_.camera_rate_hz > 0 && now >= next_camera_) {
      next_camera_ = now + static_cast<int64_t>(1e9 / cfg_.camera_rate_hz);
      const std::string& enc = img->encoding();
      const int ch = enc == "mono8" ? 1 : 3;
      const auto order = enc == "mono8"  ? video::PixelOrder::gray
                         : enc == "rgb8" ? video::PixelOrder::rgb
                                         : video::PixelOrder::bgr;
      const bool sane = (enc == "mono8" || enc == "rgb8" || enc == "bgr8") && img->width() > 0 &&
                        img->height() > 0 && img->step() >= img->width() * ch &&
                        img->data().size() >= static_cast<size_t>(img->step()) * img->height();
      if (sane) {
        auto n = jpeg_.encode(img->data().data(), static_cast<int>(img->width()),
                              static_cast<int>(img->height()), img->step(), order,
                              cfg_.camera_quality, jpeg_buf_);
        if (n) {
          server_->console_broadcast(
              std::make_shared<const std::string>(video_frame(
                  VideoChannel::camera, img->header().source_stamp_ns(), jpeg_buf_.data(), *n)),
              true, 2, false);
        }
      }
    }
  }
  if (auto img = stereo_->take_latest()) {
    view_.on_video(1, img->width(), img->height(), now);
    if (pages && cfg_.stereo_rate_hz > 0 && now >= next_stereo_ && img->format() == "jpeg") {
      next_stereo_ = now + static_cast<int64_t>(1e9 / cfg_.stereo_rate_hz);
      server_->console_broadcast(std::make_shared<const std::string>(video_frame(
                                     VideoChannel::stereo, img->header().source_stamp_ns(),
                                     img->data().data(), img->data().size())),
                                 true, 3, false);
    }
  }
}

json ConsoleNode::recording_json(int64_t now) {
  const bool active = record_.child.running();
  std::error_code ec;
  const auto bytes = record_.what.empty() ? 0 : fs::file_size(record_.what, ec);
  return {{"active", active},
          {"file", record_.what},
          {"seconds", record_.started_mono == 0 || !active
                          ? 0.0
                          : static_cast<double>(now - record_.started_mono) * 1e-9},
          {"bytes", ec ? 0 : bytes},
          {"error", record_.error},
          {"available", !record_exe_.empty()}};
}

json ConsoleNode::calibration_json(int64_t now) {
  const bool active = calibrate_.child.running();
  (void)now;
  return {{"active", active},
          {"directory", calibrate_.what},
          {"prompt", calib_.prompt},
          {"motion", calib_.motion},
          {"motions", calib_.motions},
          {"progress", calib_.progress_pct},
          {"training", calib_.training},
          {"done", calib_.done},
          {"results", calib_.results},
          {"summary", calib_.summary},
          {"plots", calib_.plots},
          {"error", calibrate_.error},
          {"output", calibrate_.tail},
          {"available", !mimic_exe_.empty()}};
}

void ConsoleNode::poll_runners() {
  auto keep = [](Runner& r, const std::vector<std::string>& lines) {
    for (const auto& l : lines) {
      r.tail.push_back(l);
      if (r.tail.size() > 12) r.tail.erase(r.tail.begin());
    }
  };
  auto ended = [](Runner& r, const char* what) {
    if (auto code = r.child.exit_code();
        code && *code != 0 && r.error.empty() && *code != 128 + SIGINT) {
      r.error = std::string(what) + " exited with " + std::to_string(*code) +
                (r.tail.empty() ? "" : ": " + r.tail.back());
    }
  };
  keep(record_, record_.child.poll());
  ended(record_, "mimic_record");
  const auto lines = calibrate_.child.poll();
  keep(calibrate_, lines);
  static const std::regex motion(R"(^\[(\d+)/(\d+)\] [^:]+: (.*)$)");
  static const std::regex rep(R"(repetition \d+/\d+: .*\((\d+) % of the session\))");
  static const std::regex joint(
      R"(^\s+\[(\d+)/(\d+)\] (\S+)\s+(\S+)\s+train error\s+([0-9.]+) % of range)");
  static const std::regex summary(R"(^calibrate: (\S+) held-out mean error ([0-9.naN]+) %)");
  std::smatch m;
  for (const auto& l : lines) try {
      if (std::regex_search(l, m, joint)) {
        calib_.training = true;
        calib_.results.push_back({{"joint", m[3].str()},
                                  {"trainer", m[4].str()},
                                  {"train_error_pct", std::stod(m[5].str())},
                                  {"done", std::stoi(m[1].str())},
                                  {"total", std::stoi(m[2].str())}});
      } else if (std::regex_search(l, m, motion)) {
        calib_.motion = std::stoi(m[1].str());
        calib_.motions = std::stoi(m[2].str());
        calib_.prompt = m[3].str();
      } else if (std::regex_search(l, m, rep)) {
        calib_.progress_pct = std::stod(m[1].str());
      } else if (std::regex_search(l, m, summary)) {
        calib_.summary.push_back({{"trainer", m[1].str()}, {"heldout_error_pct", m[2].str()}});
      } else if (l.find("calibrate: training") != std::string::npos) {
        calib_.training = true;
        calib_.progress_pct = 100;
      }
    } catch (const std::exception&) {  // a number out of range in a line: the line is only shown
    }
  if (auto code = calibrate_.child.exit_code(); code && *code == 0 && !calib_.done) {
    calib_.done = true;
    // the session's per-joint plots (mimic calibrate's plots/*.png), served beside the page under
    // a path of this session (a later session's plots never replace what a page shows)
    std::map<std::string, StaticFile> files;
    std::error_code ec;
    const std::string prefix = "/calibration/" + std::to_string(++sessions_) + "/";
    for (const auto& e : fs::directory_iterator(calibrate_.what + "/plots", ec)) {
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || e.path().extension() != ".png" || files.size() >= 64) continue;
      std::string body = read_whole(e.path());
      if (body.empty() || body.size() > 4 * 1024 * 1024) continue;
      files[prefix + name] = StaticFile{"image/png", std::move(body)};
    }
    for (const auto& [path, f] : files) calib_.plots.push_back(path);
    if (!files.empty()) server_->add_files(std::move(files));
  }
  ended(calibrate_, "mimic calibrate");
}

void ConsoleNode::publish_state(Context& ctx, int64_t now) {
  json j = view_.state(now, wall_now_ns());
  j["op"] = "state";
  j["seq"] = ++seq_;
  j["console"] = {{"instance", ctx.instance()},
                  {"clients", server_->console_clients()},
                  {"foxglove_clients", server_->foxglove_clients()}};
  j["recording"] = recording_json(now);
  j["calibration"] = calibration_json(now);
  sent_at_[seq_] = now;
  while (!sent_at_.empty() && now - sent_at_.begin()->second > 60'000'000'000LL)
    sent_at_.erase(sent_at_.begin());
  server_->console_broadcast(
      std::make_shared<const std::string>(j.dump(-1, ' ', false, json::error_handler_t::replace)),
      false, 1, true);
}

void ConsoleNode::update_channels(Context& ctx) {
  if (!cfg_.foxglove) return;
  auto& p = ctx.participant();
  const std::string ns = p.config().topic_namespace;
  const std::string prefix = ns.empty() ? "" : ns + "/";
  bool changed = false;
  for (const auto& e : p.discovered_endpoints()) {
    if (channels_.count(e.topic) != 0 || e.topic == "ros_discovery_info") continue;
    auto t = record::tap_types().find(e.type);
    if (t == record::tap_types().end()) continue;
    std::string relative, shown;
    if (e.topic.rfind("rt/", 0) == 0) {
      relative = e.topic;
      shown = ros2::ros_topic(e.topic).value_or(e.topic);
    } else if (prefix.empty() || e.topic.rfind(prefix, 0) == 0) {
      relative = e.topic.substr(prefix.size());
      shown = relative;
    } else {
      continue;  // another deployment's namespace
    }
    FoxChannel c;
    c.channel = Channel{
        next_channel_id_++,   shown, "cdr", t->second.schema_name, t->second.schema_encoding,
        t->second.schema_data};
    c.type = &t->second;
    c.relative = relative;
    channels_.emplace(e.topic, std::move(c));
    changed = true;
  }
  if (!changed) return;
  std::vector<Channel> list;
  for (const auto& [topic, c] : channels_) list.push_back(c.channel);
  server_->foxglove_set_channels(std::move(list));
}

void ConsoleNode::pump_taps() {
  for (auto& [topic, c] : channels_) {
    if (!c.tap) continue;
    const uint32_t id = c.channel.id;
    c.tap->drain([&](const std::vector<uint8_t>& cdr, int64_t) {
      server_->foxglove_publish(id, static_cast<uint64_t>(wall_now_ns()),
                                std::make_shared<const std::string>(
                                    reinterpret_cast<const char*>(cdr.data()), cdr.size()));
    });
  }
}

void ConsoleNode::set_counters(Context& ctx) {
  const auto s = server_->stats();
  ctx.set_counter("port", server_->port());
  ctx.set_counter("pages", s.console_clients);
  ctx.set_counter("foxglove_clients", s.foxglove_clients);
  ctx.set_counter("clients_accepted", s.accepted);
  ctx.set_counter("refused_auth", s.refused_auth);
  ctx.set_counter("refused_full", s.refused_full);
  ctx.set_counter("refused_protocol", s.refused_protocol);
  ctx.set_counter("http_requests", s.http_requests);
  ctx.set_counter("http_errors", s.http_errors);
  ctx.set_counter("bad_frames", s.bad_frames);
  ctx.set_counter("closed_slow", s.closed_slow);
  ctx.set_counter("frames_dropped", s.frames_dropped);
  ctx.set_counter("bytes_sent", s.bytes_sent);
  ctx.set_counter("requests", requests_);
  ctx.set_counter("requests_refused", refused_);
  ctx.set_counter("estops_sent", estops_);
  ctx.set_counter("resets_sent", resets_);
  ctx.set_counter("enables_sent", enables_);
}

StepResult ConsoleNode::step(Context& ctx) {
  wakeup_.wait_until(std::min(next_state_, next_channels_));
  const int64_t now = mono_now_ns();
  drain(ctx, now);
  std::deque<Incoming> incoming;
  std::vector<std::pair<uint32_t, int>> interest;
  {
    std::lock_guard<std::mutex> lock(incoming_mutex_);
    incoming.swap(incoming_);
    interest.swap(interest_);
  }
  for (const auto& in : incoming) handle(in.client, in.text, ctx);
  for (const auto& [id, delta] : interest) {
    for (auto& [topic, c] : channels_) {
      if (c.channel.id != id) continue;
      c.subscribers = std::max(0, c.subscribers + delta);
      if (c.subscribers > 0 && !c.tap) {
        const dds::Qos qos{"console_foxglove", dds::Qos::Reliability::best_effort,
                           dds::Qos::Durability::volatile_, 4};
        c.tap = c.type->make(ctx.participant(), c.relative, qos, [this] { wakeup_.notify(); });
        log().info("console: Foxglove channel {} ({}) subscribed", c.channel.topic,
                   c.channel.schema_name);
      } else if (c.subscribers == 0 && c.tap) {
        c.tap.reset();
      }
    }
  }
  pump_taps();
  if (now >= next_channels_) {
    next_channels_ = now + 1'000'000'000LL;
    update_channels(ctx);
    set_counters(ctx);
  }
  if (now >= next_state_) {
    next_state_ += static_cast<int64_t>(1e9 / cfg_.state_rate_hz);
    if (next_state_ < now) next_state_ = now + static_cast<int64_t>(1e9 / cfg_.state_rate_hz);
    poll_runners();
    publish_state(ctx, now);
  }
  return StepResult::running;
}

void ConsoleNode::deactivate(Context&) {
  record_.child.stop(3.0);
  calibrate_.child.stop(3.0);
  if (server_) server_->stop();
  estop_->flush(std::chrono::milliseconds(500));
}

}  // namespace mimic::console
