#pragma once
// console: the operator's browser console (docs/console.md). One DDS participant reading what
// the page shows (health, the pipeline's stages, safety, walking, mode, speech, cameras) and
// writing only what the operator asks for (e-stop, speech, mode and posture requests); the
// HTTP + WebSocket server (server.hpp) serves the page and Foxglove's protocol on one port.
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mimic/console/child.hpp"
#include "mimic/console/server.hpp"
#include "mimic/console/view.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/record/taps.hpp"
#include "mimic/video/jpeg.hpp"

namespace mimic::console {

struct ConsoleConfig {
  std::string bind = "127.0.0.1";
  int port = 8765;
  std::string token;
  std::string token_file;
  std::string tls_cert;
  std::string tls_key;
  std::string web_dir;
  std::string robot = "nao_v5";
  std::vector<std::string> plot_joints = {"HeadYaw", "LShoulderPitch", "RShoulderPitch"};
  double state_rate_hz = 10;
  double view_stale_s = 1.0;
  double alive_timeout_s = 1.5;
  double latency_window_s = 5;
  double camera_rate_hz = 10;
  int camera_quality = 70;
  double stereo_rate_hz = 15;
  int max_clients = 64;
  int server_nice = 10;
  bool foxglove = true;
  std::vector<std::string> foxglove_origins = {"https://app.foxglove.dev"};
  std::string record_dir = "out/recordings";
  std::vector<std::string> record_args;
  std::string calibration_dir = "out/calibration";
  std::vector<std::string> calibrate_args;
  template <class V>
  void visit(V& v) {
    v("bind", bind,
      "address to serve on (127.0.0.1: this machine only; 0.0.0.0 or an interface's address "
      "serves the network and then needs an access token)");
    v("port", port, "TCP port of the page and the WebSocket protocols (0 = any free port)",
      config::Range{0, 65535});
    v("token", token,
      "access token every request must carry (?token= or Authorization: Bearer); \"\" = none on "
      "loopback, a random one (printed) beyond it");
    v("token_file", token_file, "read the access token from this file instead (first line)");
    v("tls_cert", tls_cert, "PEM certificate (chain): serve https / wss only (with tls_key)");
    v("tls_key", tls_key, "PEM private key of tls_cert");
    v("web_dir", web_dir, "directory of the page (\"\" = the page shipped with the console)");
    v("robot", robot, "robot profile id (joint names of the plots, mode and posture requests)");
    v("plot_joints", plot_joints, "joints plotted when a page opens (at most 6)");
    v("state_rate_hz", state_rate_hz, "state messages per second to every page",
      config::Range{1, 50});
    v("view_stale_s", view_stale_s,
      "a page whose newest state is older than this may not reset the e-stop or enable motion",
      config::Range{0.2, 10});
    v("alive_timeout_s", alive_timeout_s,
      "a component whose health is older (and older than 1.5 of its own health intervals) is "
      "shown dead",
      config::Range{0.2, 60});
    v("latency_window_s", latency_window_s, "the per-stage latency percentiles cover this window",
      config::Range{0.5, 60});
    v("camera_rate_hz", camera_rate_hz,
      "robot/camera frames JPEG-encoded per second for the pages (0 = none)", config::Range{0, 60});
    v("camera_quality", camera_quality, "JPEG quality of the camera frames", config::Range{1, 100});
    v("stereo_rate_hz", stereo_rate_hz,
      "operator/stereo_view frames forwarded per second (0 = none)", config::Range{0, 60});
    v("max_clients", max_clients, "WebSocket clients at once (pages + Foxglove)",
      config::Range{1, 1024});
    v("server_nice", server_nice,
      "nice value of the thread serving the pages and Foxglove clients (0..19): on a host shared "
      "with the control path it yields the CPU (the DDS side, e-stop included, stays at the "
      "process's priority)",
      config::Range{0, 19});
    v("foxglove", foxglove,
      "serve foxglove.websocket.v1: every mimic / ROS 2 topic as a channel (CDR, OMG IDL or .msg "
      "schema)");
    v("foxglove_origins", foxglove_origins,
      "web origins a Foxglove client may connect from (besides none - the desktop apps - and the "
      "console's own), e.g. [https://app.foxglove.dev, https://lichtblick.example.org]");
    v("record_dir", record_dir, "where recordings started from the page go (mimic_record, MCAP)");
    v("record_args", record_args, "extra arguments of mimic_record (e.g. [--set, topics=[...]])");
    v("calibration_dir", calibration_dir,
      "where calibration sessions started from the page write their results (mimic calibrate)");
    v("calibrate_args", calibrate_args, "extra arguments of `mimic calibrate`");
  }
};

class ConsoleNode {
 public:
  static constexpr const char* kName = "console";
  static constexpr const char* kDescription =
      "console: the operator console in a browser - every component's health, per-stage latency, "
      "live joint plots, the robot's cameras, e-stop / reset / enable, speech, modes, recording, "
      "calibration - and the Foxglove WebSocket protocol on the same port (docs/console.md).";
  using Config = ConsoleConfig;

  ConsoleNode();
  ~ConsoleNode();
  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  struct Incoming {
    uint64_t client;
    std::string text;
  };
  struct FoxChannel {
    Channel channel;
    const record::TapType* type = nullptr;
    std::string relative;  // topic for the facade (namespace-relative, or rt/...)
    int subscribers = 0;
    std::unique_ptr<record::Tap> tap;
  };
  struct Runner {
    Child child;
    std::string what;  // file / directory
    int64_t started_mono = 0;
    std::vector<std::string> tail;
    std::string error;
  };

  void handle(uint64_t client, const std::string& text, Context& ctx);
  std::string act(const Request& r, Context& ctx);  // "" = ok, else the refusal
  void drain(Context& ctx, int64_t now);
  void publish_state(Context& ctx, int64_t now);
  void update_channels(Context& ctx);
  void pump_taps();
  std::vector<std::string> dds_args(Context& ctx) const;
  nlohmann::json recording_json(int64_t now);
  nlohmann::json calibration_json(int64_t now);
  void poll_runners();
  Expected<void> start_runner(Runner& r, const std::vector<std::string>& argv,
                              const std::string& what, int64_t now);
  void set_counters(Context& ctx);

  Config cfg_;
  std::unique_ptr<WebServer> server_;
  ConsoleView view_;
  std::vector<std::string> joints_;
  Wakeup wakeup_;
  std::mutex incoming_mutex_;
  std::deque<Incoming> incoming_;                   // e-stops go to the front
  std::vector<std::pair<uint32_t, int>> interest_;  // under incoming_mutex_

  std::unique_ptr<dds::Reader<msg::Health>> health_;
  std::unique_ptr<dds::Reader<msg::BodyPose>> body_;
  std::unique_ptr<dds::Reader<msg::JointTarget>> target_;
  std::unique_ptr<dds::Reader<msg::JointCommand>> command_;
  std::unique_ptr<dds::Reader<msg::JointState>> state_;
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> safety_;
  std::unique_ptr<dds::Reader<msg::WalkCommand>> walk_;
  std::unique_ptr<dds::Reader<msg::Speech>> speech_in_;
  std::unique_ptr<dds::Reader<msg::ColorImage>> camera_;
  std::unique_ptr<dds::Reader<msg::CompressedImage>> stereo_;
  std::unique_ptr<dds::Writer<msg::EStop>> estop_;
  std::unique_ptr<dds::Reader<msg::EStop>> estop_in_;
  bool engaged_ = false;  // this console's engage is in its writer's history
  // the writer replaced after a reset: kept a while so the reset it sent is delivered reliably
  std::unique_ptr<dds::Writer<msg::EStop>> retired_estop_;
  int64_t retire_at_ = 0;
  std::unique_ptr<dds::Writer<msg::Speech>> speech_;
  std::unique_ptr<dds::Writer<msg::ModeRequest>> mode_;
  std::unique_ptr<dds::Writer<msg::PostureRequest>> posture_;

  video::JpegEncoder jpeg_;
  std::vector<uint8_t> jpeg_buf_;
  int64_t next_camera_ = 0, next_stereo_ = 0;

  uint64_t seq_ = 0;
  std::map<uint64_t, int64_t> sent_at_;  // state seq -> mono ns it was sent (recent ones)
  int64_t next_state_ = 0, next_channels_ = 0;
  std::map<std::string, FoxChannel> channels_;  // by full DDS topic
  uint32_t next_channel_id_ = 1;

  Runner record_, calibrate_;
  std::string record_exe_, mimic_exe_;
  struct Calibration {
    std::string prompt;
    int motion = 0, motions = 0;
    double progress_pct = 0;
    bool training = false, done = false;
    nlohmann::json results = nlohmann::json::array();
    nlohmann::json summary = nlohmann::json::array();
    nlohmann::json plots = nlohmann::json::array();  // URLs of the session's per-joint plots
  } calib_;
  uint64_t sessions_ = 0;

  uint64_t estops_ = 0, resets_ = 0, enables_ = 0, refused_ = 0, requests_ = 0;
};

}  // namespace mimic::console
