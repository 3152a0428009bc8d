#pragma once
// The configuration of `mimic latency` (its `--set` keys, YAML and --help text): which stages,
// their topics and hosts, the clock probes, the ddsperf baseline, the outputs. The names in
// `stages` are checked by mimic_latency's select_stages (mimic/latency/stages.hpp).
#include <cstddef>
#include <string>
#include <vector>

#include "mimic/core/config.hpp"

namespace mimic::cli {

inline const config::OneOf kHost{{"operator", "robot"}};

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

}  // namespace mimic::cli
