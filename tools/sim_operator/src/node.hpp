#pragma once
// mimic_sim_operator: a simulated operator who imitates the robot (robot/joint_state) as an MVN
// body on operator/body_pose, with a different body, a lag, amplitude errors and noise
// (human_model.hpp). For calibration runs and demos without a person in a suit.
#include <memory>
#include <optional>

#include "human_model.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/ticker.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::sim_operator {

struct SimOperatorConfig {
  std::string robot = "nao_v5";
  double rate_hz = 60;
  double repetition_period_s = 0;
  HumanParams human;
  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot whose robot/joint_state is imitated (profile id)");
    v("rate_hz", rate_hz, "operator/body_pose rate (MVN streams at 60-240 Hz)",
      config::Range{1, 1000});
    v("repetition_period_s", repetition_period_s, "draw a new lag jitter this often (0 = never)",
      config::Range{0, 3600});
    v("lag_s", human.lag_s, "reaction delay behind the robot's demonstration", config::Range{0, 5});
    v("lag_jitter_s", human.lag_jitter_s, "uniform jitter of the delay per repetition",
      config::Range{0, 2});
    v("amplitude_error", human.amplitude_error, "per-joint gain error: gain uniform in [1-e, 1+e]",
      config::Range{0, 1});
    v("offset_deg", human.offset_deg, "sigma of the operator's per-joint neutral offset",
      config::Range{0, 45});
    v("noise_deg", human.noise_deg, "sigma of the per-sample angle noise", config::Range{0, 45});
    v("heading_deg", human.heading_deg, "direction the operator faces in the suit's world frame",
      config::Range{-360, 360});
    v("height_m", human.height_m, "operator height (scales segment lengths)",
      config::Range{1, 2.5});
    v("seed", human.seed, "random seed of gains, offsets and noise",
      config::Range{0, 4294967295.0});
  }
};

class SimOperatorNode {
 public:
  static constexpr const char* kName = "mimic_sim_operator";
  static constexpr const char* kDescription =
      "mimic_sim_operator: a simulated operator imitating the robot's joint_state as an MVN body "
      "on "
      "operator/body_pose (different body, lag, amplitude errors, noise; docs/retargeting.md).";
  using Config = SimOperatorConfig;
  void configure(const Config& cfg, Context& ctx);
  void activate(Context&) {
    tick_ = Ticker(seconds_to_ns(1.0 / cfg_.rate_hz));
    tick_.start();
  }
  StepResult step(Context& ctx);
  void deactivate(Context&) {}

 private:
  Config cfg_;
  std::optional<HumanModel> model_;
  std::vector<std::string> names_;
  std::unique_ptr<dds::Reader<msg::JointState>> state_in_;
  std::unique_ptr<dds::Writer<msg::BodyPose>> out_;
  msg::BodyPose msg_;
  Ticker tick_;
  int64_t next_rep_ = 0;
  uint64_t published_ = 0, observed_ = 0;
};

}  // namespace mimic::sim_operator
