// `mimic calibrate`: a robot-led calibration session (seed 000 section 4.2) and the learned
// mapping it produces. The robot announces each example movement (robot/speech), counts down
// "3, 2, 1", plays it `repetitions` times through the safety filter and adapter
// (robot/joint_target), while paired samples of the operator (operator/body_pose -> the relative
// rotations of seed 000 Table 1) and the robot (robot/joint_state) are logged at sample_rate_hz.
// Then the per-motion datasets are merged, one MLP per joint is trained (PSO and/or a gradient
// method), evaluated on held-out repetitions as % of each joint's range, plotted, and saved.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "calibration_script.hpp"
#include "commands.hpp"
#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/learning/io.hpp"
#include "mimic/learning/pipeline.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/retargeter/body_input.hpp"
#include "mimic/retargeter/mapping.hpp"

namespace mimic::cli {
namespace {
namespace fs = std::filesystem;

struct CalibrateConfig {
  std::string robot = "nao_v5";
  std::string script;
  std::string out_dir = "calibration";
  double sample_rate_hz = 5;
  double command_rate_hz = 50;
  int repetitions = 0;
  double speed = 1.0;
  double announce_s = 2.5;
  double countdown_s = 1.0;
  double move_s = 1.5;
  std::string language = "en";
  std::vector<std::string> motions;
  std::vector<std::string> trainers{"pso", "lm"};
  double heldout_fraction = 0.2;
  int hidden = 20;
  int particles = 50;
  int generations = 50;
  int window = 1;
  double wait_for_peers_s = 15;
  double fresh_s = 0.25;
  std::string mode_after = "idle";
  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot profile id");
    v("script", script, "example movements (\"\" = robots/<id>/calibration.yaml)");
    v("out_dir", out_dir,
      "where dataset.pb, model.pb, report.json/.txt, plots/ and retarget_learned.yaml go");
    v("sample_rate_hz", sample_rate_hz, "paired operator/robot samples logged per second",
      config::Range{0.5, 500});
    v("command_rate_hz", command_rate_hz, "robot/joint_target rate while demonstrating",
      config::Range{5, 500});
    v("repetitions", repetitions, "repetitions of each motion (0 = the script's; seed 000: 5-10)",
      config::Range{0, 100});
    v("speed", speed, "demonstration speed factor (2 = motions twice as fast)",
      config::Range{0.1, 10});
    v("announce_s", announce_s,
      "time given to each announcement (the robot moves to the start pose meanwhile)",
      config::Range{0, 60});
    v("countdown_s", countdown_s, "interval of the \"3, 2, 1\" countdown", config::Range{0.05, 10});
    v("move_s", move_s, "time to move to a motion's start pose", config::Range{0.1, 30});
    v("language", language, "espeak-ng voice of the announcements");
    v("motions", motions, "only these motions of the script (empty = all)");
    v("trainers", trainers,
      "pso (seed 000) | lm (Levenberg-Marquardt) | adam; the lowest training error wins per joint");
    v("heldout_fraction", heldout_fraction,
      "last repetitions of each motion held out for evaluation", config::Range{0, 0.9});
    v("hidden", hidden, "hidden tanh units per network (seed 000: 20)", config::Range{1, 1000});
    v("particles", particles, "PSO particles (seed 000: 50)", config::Range{2, 10000});
    v("generations", generations, "PSO generations (seed 000: 50)", config::Range{1, 100000});
    v("window", window, "past samples per input (seed 004: 30; 1 = current only)",
      config::Range{1, 1000});
    v("wait_for_peers_s", wait_for_peers_s,
      "wait this long for robot/joint_state, operator/body_pose and an enabled safety filter "
      "(safety/status)",
      config::Range{0.1, 600});
    v("fresh_s", fresh_s, "samples are logged only when both streams are this fresh",
      config::Range{0.01, 10});
    v("mode_after", mode_after, "robot/mode_request sent at the end: idle | gamepad | full_body",
      config::OneOf{{"idle", "gamepad", "full_body"}});
  }
};

struct Event {
  double t;  // seconds from the session start
  enum Kind { say, play_start, play_end } kind;
  size_t motion;
  int repetition;
  std::string text;
};

class CalibrateNode {
 public:
  static constexpr const char* kName = "calibrate";
  static constexpr const char* kDescription =
      "mimic calibrate: the robot leads the operator through example movements (announced, counted "
      "down, "
      "played through robot/joint_target), logs paired operator/robot samples, trains one network "
      "per joint "
      "(PSO / Levenberg-Marquardt), reports held-out error as % of joint range, plots and saves "
      "the model "
      "(docs/retargeting.md).";
  using Config = CalibrateConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    auto p = robot_model::RobotProfile::load_by_id(cfg.robot);
    if (!p) throw config::ConfigError("robot: " + p.error().message);
    profile_ = std::move(*p);
    const std::string path =
        cfg.script.empty()
            ? (fs::path(profile_->urdf_path()).parent_path() / "calibration.yaml").string()
            : cfg.script;
    auto s = load_calibration_script(path, *profile_);
    if (!s) throw config::ConfigError("script: " + s.error().message);
    script_ = std::move(*s);
    if (cfg.repetitions > 0) script_.repetitions = cfg.repetitions;
    if (!cfg.motions.empty()) {
      std::vector<CalibrationMotion> keep;
      for (const auto& name : cfg.motions) {
        auto it = std::find_if(script_.motions.begin(), script_.motions.end(),
                               [&](auto& m) { return m.name == name; });
        if (it == script_.motions.end())
          throw config::ConfigError("motions: the script has no motion '" + name + "'");
        keep.push_back(*it);
      }
      script_.motions = keep;
    }
    for (auto& m : script_.motions) m.duration_s /= cfg.speed;
    script_.hold_s /= cfg.speed;
    for (const auto& t : cfg.trainers)
      if (!learning::parse_trainer(t))
        throw config::ConfigError("trainers: unknown trainer '" + t + "'");
    auto& part = ctx.participant();
    target_out_ = part.writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
    speech_out_ = part.writer<msg::Speech>("robot/speech", dds::Qos::command());
    mode_out_ = part.writer<msg::ModeRequest>("robot/mode_request", dds::Qos::command());
    state_in_ = part.reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
    body_in_ = part.reader<msg::BodyPose>("operator/body_pose", dds::Qos::sensor_stream());
    status_in_ = part.reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
    build_timeline();
    // dataset layout
    dataset_.robot = profile_->id();
    for (const auto& f : retargeter::feature_names()) dataset_.feature_names.push_back(f);
    for (const auto& [joint, inputs] : script_.learn) {
      dataset_.joint_names.push_back(joint);
      const auto& j = profile_->joints()[*profile_->index(joint)];
      dataset_.ranges.push_back({j.lower_rad, j.upper_rad});
      dataset_.joint_inputs.push_back({joint, expand(inputs)});
      learned_index_.push_back(*profile_->index(joint));
    }
    dataset_.rate_hz = cfg.sample_rate_hz;
    target_msg_.robot(profile_->id());
    target_msg_.names() = profile_->joint_names();
    target_msg_.tracking_confidence(1.0f);
    target_msg_.persons_in_view(1);
    std::printf(
        "calibrate: %zu motions x %d repetitions, %.0f s of demonstration, %zu joints to learn\n",
        script_.motions.size(), script_.repetitions, timeline_end_, dataset_.joint_names.size());
    std::fflush(stdout);
  }

  void activate(Context&) { wait_until_ = mono_now_ns() + seconds_to_ns(cfg_.wait_for_peers_s); }

  StepResult step(Context& ctx) {
    const int64_t now = mono_now_ns();
    read_inputs(now);
    if (start_ == 0) {
      // wait for the robot and the operator
      if (state_at_ != 0 && body_at_ != 0 && now - state_at_ < fresh() &&
          now - body_at_ < fresh() && enabled_) {
        start_ = now;
        commanded_ = state_q_;
        send_mode(msg::MODE_CALIBRATION, "calibration session");
        log().info("calibrate: robot and operator found; starting");
      } else if (now > wait_until_) {
        if (state_at_ != 0 && body_at_ != 0 && !enabled_) {
          throw std::runtime_error(std::string("the safety filter is not enabled (") +
                                   (status_seen_ ? status_reason_ : "no safety/status") +
                                   "): the robot cannot move; enable it (safety_estop --set "
                                   "action=enable) and start again");
        }
        throw std::runtime_error(
            std::string("no ") + (state_at_ == 0 ? "robot/joint_state" : "operator/body_pose") +
            " within wait_for_peers_s: is the robot adapter / operator gateway running?");
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return StepResult::running;
      }
    }
    const double t = ns_to_seconds(now - start_);
    while (next_event_ < events_.size() && events_[next_event_].t <= t)
      fire(events_[next_event_++], now);
    if (t < timeline_end_) {
      publish_command();
      if (playing_ && now >= next_sample_) {
        next_sample_ = now + seconds_to_ns(1.0 / cfg_.sample_rate_hz);
        record(now);
      }
      ctx.set_counter("samples", samples_);
      ctx.set_counter("skipped_samples", skipped_);
      std::this_thread::sleep_for(
          std::chrono::nanoseconds(seconds_to_ns(1.0 / cfg_.command_rate_hz)));
      return StepResult::running;
    }
    finish(ctx);
    return StepResult::done;
  }

  void deactivate(Context&) {}

 private:
  int64_t fresh() const { return seconds_to_ns(cfg_.fresh_s); }

  // Feature names matching the script's patterns ("Neck.*", "LeftElbow.y"); an error names a
  // pattern that matches nothing.
  static std::vector<std::string> expand(const std::vector<std::string>& patterns) {
    std::vector<std::string> out;
    for (const auto& p : patterns) {
      const auto star = p.find('*');
      size_t n = 0;
      for (const auto& f : retargeter::feature_names()) {
        const bool match = star == std::string::npos
                               ? f == p
                               : f.size() >= star && f.compare(0, star, p, 0, star) == 0 &&
                                     p.substr(star + 1).empty();
        if (match) {
          out.push_back(f);
          ++n;
        }
      }
      if (n == 0)
        throw config::ConfigError("script.learn: '" + p +
                                  "' matches no feature (e.g. LeftShoulder.x, Neck.*)");
    }
    return out;
  }

  void build_timeline() {
    double t = 0;
    const size_t n = script_.motions.size();
    for (size_t i = 0; i < n; ++i) {
      const auto& m = script_.motions[i];
      events_.push_back({t, Event::say, i, -1,
                         "Motion " + std::to_string(i + 1) + " of " + std::to_string(n) + ". " +
                             m.say + " Follow me."});
      t += std::max(cfg_.announce_s, cfg_.move_s);
      for (const char* c : {"3", "2", "1"}) {
        events_.push_back({t, Event::say, i, -1, c});
        t += cfg_.countdown_s;
      }
      for (int r = 0; r < script_.repetitions; ++r) {
        events_.push_back({t, Event::play_start, i, r, ""});
        t += script_.repetition_s(m);
        events_.push_back({t, Event::play_end, i, r, ""});
      }
    }
    events_.push_back({t, Event::say, n, -1, "Thank you. Calibration recorded."});
    timeline_end_ = t + 0.5;
  }

  void fire(const Event& e, int64_t now) {
    if (e.kind == Event::say) {
      say(e.text);
      if (e.motion < script_.motions.size() && e.text.size() > 2) {
        current_motion_ = e.motion;
        move_from_ = commanded_;
        move_start_ = now;
        std::printf("[%zu/%zu] %s: %s\n", e.motion + 1, script_.motions.size(),
                    script_.motions[e.motion].name.c_str(), script_.motions[e.motion].say.c_str());
        std::fflush(stdout);
      }
    } else if (e.kind == Event::play_start) {
      playing_ = true;
      rep_start_ = now;
      next_sample_ = now;
      dataset_.motions.push_back(
          {script_.motions[e.motion].name, static_cast<uint32_t>(e.repetition), {}});
    } else {
      playing_ = false;
      const auto& mo = dataset_.motions.back();
      std::printf("      repetition %d/%d: %zu samples (%.0f %% of the session)\n",
                  e.repetition + 1, script_.repetitions, mo.samples.size(),
                  100.0 * e.t / timeline_end_);
      std::fflush(stdout);
    }
  }

  void say(const std::string& text) {
    msg::Speech s;
    s.text(text);
    s.language(cfg_.language);
    s.header().source_stamp_ns(wall_now_ns());
    speech_out_->write(s);
    log().info("calibrate: says \"{}\"", text);
  }

  void send_mode(uint8_t mode, const std::string& reason) {
    msg::ModeRequest r;
    r.robot(profile_->id());
    r.mode(mode);
    r.reason(reason);
    mode_out_->write(r);
  }

  void publish_command() {
    const int64_t now = mono_now_ns();
    if (current_motion_ >= script_.motions.size()) return;
    const auto& m = script_.motions[current_motion_];
    std::vector<double> q;
    if (playing_) {
      q = script_.at(m, ns_to_seconds(now - rep_start_));
    } else {
      // moving to (or holding) the motion's start pose
      const double s = std::clamp(ns_to_seconds(now - move_start_) / cfg_.move_s, 0.0, 1.0);
      const double k = s * s * s * (10 - 15 * s + 6 * s * s);
      q = m.start;
      if (move_from_.size() == q.size())
        for (size_t i = 0; i < q.size(); ++i)
          if (std::isfinite(move_from_[i])) q[i] = move_from_[i] + k * (m.start[i] - move_from_[i]);
    }
    commanded_ = q;
    target_msg_.positions() = q;
    target_msg_.header().source_stamp_ns(wall_now_ns());
    target_out_->write(target_msg_);
  }

  void read_inputs(int64_t now) {
    msg::JointState s;
    while (state_in_->take_next(s)) {
      if (s.robot() != profile_->id() || s.names().size() != s.positions().size()) continue;
      if (state_q_.empty()) state_q_.assign(profile_->joints().size(), std::nan(""));
      for (size_t k = 0; k < s.names().size(); ++k)
        if (auto idx = profile_->index(s.names()[k])) state_q_[*idx] = s.positions()[k];
      state_at_ = now;
    }
    for (const auto& st : status_in_->take_all()) {
      enabled_ = st.enabled() && !st.estop_latched();
      status_seen_ = true;
      status_reason_ = st.reason();
    }
    msg::BodyPose b;
    bool got = false;
    while (body_in_->take_next(b)) got = true;
    if (got) {
      retargeter::decode(b, body_);
      body_at_ = now;
    }
  }

  void record(int64_t now) {
    if (now - state_at_ > fresh() || now - body_at_ > fresh()) {
      ++skipped_;
      return;
    }
    std::array<double, retargeter::kFeatureCount> f{};
    if (!retargeter::compute_features(body_, f)) {
      ++skipped_;
      return;
    }
    learning::Sample s;
    s.stamp_ns = wall_now_ns();
    s.features.assign(f.begin(), f.end());
    for (size_t idx : learned_index_) s.joints.push_back(state_q_[idx]);
    for (double v : s.joints)
      if (!std::isfinite(v)) {
        ++skipped_;
        return;
      }
    dataset_.motions.back().samples.push_back(std::move(s));
    ++samples_;
  }

  void finish(Context& ctx) {
    send_mode(cfg_.mode_after == "idle"      ? msg::MODE_IDLE
              : cfg_.mode_after == "gamepad" ? msg::MODE_GAMEPAD
                                             : msg::MODE_FULL_BODY,
              "calibration done");
    target_out_->flush(std::chrono::milliseconds(200));
    // drop repetitions without samples (the operator stream stalled)
    std::erase_if(dataset_.motions, [](const learning::Motion& m) { return m.samples.size() < 2; });
    std::printf(
        "calibrate: %llu paired samples in %zu repetitions (%llu skipped: stale or incomplete "
        "input)\n",
        static_cast<unsigned long long>(samples_), dataset_.motions.size(),
        static_cast<unsigned long long>(skipped_));
    if (samples_ == 0) throw std::runtime_error("no paired samples were recorded");
    const fs::path out(cfg_.out_dir);
    fs::create_directories(out);
    if (auto r = learning::save_dataset(out / "dataset.pb", dataset_); !r)
      throw std::runtime_error(r.error().message);
    learning::TrainConfig tc;
    tc.trainers.clear();
    for (const auto& t : cfg_.trainers) tc.trainers.push_back(*learning::parse_trainer(t));
    tc.fit.hidden = static_cast<uint32_t>(cfg_.hidden);
    tc.fit.pso.particles = static_cast<uint32_t>(cfg_.particles);
    tc.fit.pso.generations = static_cast<uint32_t>(cfg_.generations);
    tc.window = static_cast<uint32_t>(cfg_.window);
    for (const auto& [joint, inputs] : script_.learn) tc.joints.push_back({joint, inputs});
    learning::HeldoutSpec held;
    held.repetition_fraction = cfg_.heldout_fraction;
    std::printf("calibrate: training %zu joints x %zu trainers ...\n", tc.joints.size(),
                tc.trainers.size());
    std::fflush(stdout);
    auto result =
        learning::train_and_evaluate(dataset_, held, tc, [](const learning::JointProgress& p) {
          std::printf("  [%zu/%zu] %-16s %-4s train error %5.2f %% of range (%.2f s)\n", p.done,
                      p.total, p.joint.c_str(),
                      std::string(learning::trainer_name(p.trainer)).c_str(), p.train_error_pct,
                      p.seconds);
          std::fflush(stdout);
        });
    if (!result) throw std::runtime_error("training failed: " + result.error().message);
    if (auto r = learning::save_model(out / "model.pb", result->model); !r)
      throw std::runtime_error(r.error().message);
    std::ofstream(out / "report.json") << learning::to_json(result->report);
    const std::string table = learning::to_table(result->report);
    std::ofstream(out / "report.txt") << table;
    auto plots = learning::write_joint_plots(*result, out / "plots");
    if (!plots) log().warn("calibrate: plots: {}", plots.error().message);
    write_learned_mapping(out);
    std::printf("%s\n", table.c_str());
    for (const auto& s : result->report.summary)
      std::printf("calibrate: %s held-out mean error %.2f %% of joint range (seed 000: 5.55 %%)\n",
                  s.trainer.c_str(), s.mean_heldout_error_pct.value_or(NAN));
    std::printf(
        "calibrate: wrote %s/{dataset.pb, model.pb, report.json, report.txt, plots/, "
        "retarget_learned.yaml}\n",
        out.string().c_str());
    std::fflush(stdout);
    ctx.set_counter("samples", samples_);
  }

  // A mapping file = the robot's default mapping with the learned joints switched to the model.
  void write_learned_mapping(const fs::path& out) {
    YAML::Node m = YAML::LoadFile(retargeter::default_mapping_path(*profile_));
    for (const auto& [joint, inputs] : script_.learn) {
      YAML::Node src;
      src["source"] = "learned";
      m["body_pose"][joint] = src;
    }
    m["model"] = "model.pb";
    std::ofstream f(out / "retarget_learned.yaml");
    f << "# written by mimic calibrate: the default mapping of " << profile_->id()
      << " with the calibrated joints learned\n"
      << m << "\n";
  }

  Config cfg_;
  std::optional<robot_model::RobotProfile> profile_;
  CalibrationScript script_;
  std::vector<Event> events_;
  size_t next_event_ = 0;
  double timeline_end_ = 0;
  std::unique_ptr<dds::Writer<msg::JointTarget>> target_out_;
  std::unique_ptr<dds::Writer<msg::Speech>> speech_out_;
  std::unique_ptr<dds::Writer<msg::ModeRequest>> mode_out_;
  std::unique_ptr<dds::Reader<msg::JointState>> state_in_;
  std::unique_ptr<dds::Reader<msg::BodyPose>> body_in_;
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> status_in_;
  bool enabled_ = false, status_seen_ = false;  // the safety filter's: the robot can move
  std::string status_reason_;
  msg::JointTarget target_msg_;
  retargeter::BodyInput body_;
  std::vector<double> state_q_, commanded_, move_from_;
  std::vector<size_t> learned_index_;
  learning::Dataset dataset_;
  int64_t state_at_ = 0, body_at_ = 0, start_ = 0, wait_until_ = 0, rep_start_ = 0, move_start_ = 0,
          next_sample_ = 0;
  size_t current_motion_ = SIZE_MAX;
  bool playing_ = false;
  uint64_t samples_ = 0, skipped_ = 0;
};

}  // namespace

int calibrate_main(int argc, char** argv) { return run<CalibrateNode>(argc, argv); }

}  // namespace mimic::cli
