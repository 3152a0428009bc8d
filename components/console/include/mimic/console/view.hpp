#pragma once
// What the page shows, aggregated from mimic's topics without DDS (the node feeds it): every
// component's health and liveness, per-stage latency over a sliding window, safety, walking and
// mode, and the plot samples of the chosen joints since the last state message. state() renders
// one `state` message of mimic.console.v1 (docs/console.md).
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mimic/msg/all.hpp"

namespace mimic::console {

struct ViewOptions {
  double alive_timeout_s = 1.5;    // a component whose health is older is not alive (at least
                                   // 1.5 of its own observed health intervals)
  double latency_window_s = 5.0;   // p50 / p99 over this many seconds
  size_t max_components = 256;     // health of more instances is counted, not listed
  size_t max_plot_samples = 2000;  // per series between two state messages
  double exited_keep_s = 10;       // a cleanly ended process is listed this long
};

// The pipeline stages whose latency the page shows: source stamp (MVN datagram arrival) -> the
// stage's sample arriving here.
inline const std::vector<std::string>& stage_topics() {
  static const std::vector<std::string> t = {"operator/body_pose", "robot/joint_target",
                                             "robot/joint_command", "robot/joint_state"};
  return t;
}

enum class Series { target = 0, command = 1, state = 2 };

class ConsoleView {
 public:
  explicit ConsoleView(ViewOptions o = {}) : opt_(o), stages_(stage_topics().size()) {}

  void on_health(const msg::Health& h, int64_t now_mono_ns);
  // a sample of stage i (stage_topics()) with its source stamp, received at recv_wall_ns
  void on_stage(size_t i, int64_t source_stamp_ns, int64_t recv_wall_ns, int64_t now_mono_ns);
  void on_safety(const msg::SafetyStatus& s, int64_t now_mono_ns);
  void on_walk(const msg::WalkCommand& w, int64_t now_mono_ns);
  void on_mode(uint8_t mode, int64_t now_mono_ns);
  void on_speech(const std::string& text, int64_t now_mono_ns);
  void on_joints(Series s, const std::vector<std::string>& names,
                 const std::vector<double>& positions, int64_t stamp_wall_ns);
  void set_plot_joints(std::vector<std::string> joints);
  const std::vector<std::string>& plot_joints() const { return plot_joints_; }
  void on_video(int channel, uint32_t width, uint32_t height, int64_t now_mono_ns);

  // Whether an instance's newest health is fresh (false for unknown instances).
  bool alive(const std::string& instance, int64_t now_mono_ns) const;
  std::optional<msg::SafetyStatus> safety() const { return safety_; }

  // The state message (without op/seq, which the node adds); consumes the pending plot samples.
  nlohmann::json state(int64_t now_mono_ns, int64_t now_wall_ns);

  static const char* safety_code_name(uint8_t code);
  static const char* mode_name(uint8_t mode);

 private:
  struct Component {
    msg::Health health;
    int64_t seen_mono = 0;
    double interval_s = 0;  // smoothed interval between its health messages
  };
  struct Stage {
    std::deque<std::pair<int64_t, double>> window;  // (mono ns, latency ms)
    uint64_t samples = 0;
    int64_t last_source = 0;
  };
  struct Plot {
    std::vector<double> t;                    // wall s relative to the state's stamp (set then)
    std::vector<int64_t> stamp;               // wall ns
    std::vector<std::vector<double>> values;  // per plotted joint
  };
  double timeout_s(const Component& c) const;

  ViewOptions opt_;
  std::map<std::string, Component> components_;
  uint64_t unlisted_health_ = 0;
  std::vector<Stage> stages_;
  std::optional<msg::SafetyStatus> safety_;
  int64_t safety_mono_ = 0;
  std::optional<msg::WalkCommand> walk_;
  int64_t walk_mono_ = 0;
  std::optional<uint8_t> mode_;
  int64_t mode_mono_ = 0;
  std::string speech_;
  int64_t speech_mono_ = 0;
  std::vector<std::string> plot_joints_;
  Plot plot_[3];
  struct Video {
    uint64_t frames = 0;
    uint32_t width = 0, height = 0;
    int64_t mono = 0;
  } video_[2];
};

}  // namespace mimic::console
