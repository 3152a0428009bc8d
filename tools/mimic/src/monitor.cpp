// `mimic monitor`: watches a running pipeline (operator/body_pose -> robot/joint_target ->
// robot/joint_command -> robot/joint_state, safety/status, mimic/health) and reports what a lab
// asks of a run: samples in and out per stage, drops, latency from the source stamp to each
// stage's publish stamp (p50/p99/max), limit violations of commands and robot state (positions,
// and velocity / acceleration from finite differences over the publish stamps:
// finite_difference.hpp), safety interventions; optionally as JSON and a PNG of operator targets vs
// robot joints.
#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "decimated_trace.hpp"
#include "finite_difference.hpp"
#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/core/wakeup.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/plot/plot.hpp"
#include "mimic/robot_model/profile.hpp"
#include "stage_stats.hpp"

namespace mimic::cli {
namespace {

struct MonitorConfig {
  std::string robot = "nao_v5";
  double duration_s = 0;
  double idle_exit_s = 0;
  std::string summary_json;
  std::string plot_png;
  std::vector<std::string> plot_joints{"LShoulderPitch", "RShoulderPitch", "LElbowRoll", "HeadYaw"};
  double velocity_tolerance = 0.01;
  double acceleration_tolerance = 0.05;
  double stamp_jitter_s = 0.0005;
  double acceleration_window_s = 0.008;
  double state_tolerance_rad = 0.02;
  double estop_window_s = 0.25;
  std::vector<std::string> gate{"command_position", "nan_commands", "robot_state"};
  double progress_period_s = 0;
  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot profile whose limits commands and states are checked against");
    v("duration_s", duration_s, "stop after this long (0 = until stopped or idle)",
      config::Range{0, 1e6});
    v("idle_exit_s", idle_exit_s,
      "stop once operator/body_pose was seen and then stayed silent this long (0 = never)",
      config::Range{0, 3600});
    v("summary_json", summary_json, "write the summary here as JSON (\"\" = no file)");
    v("plot_png", plot_png, "write operator targets vs robot joints here (\"\" = no plot)");
    v("plot_joints", plot_joints, "joints in the plot, one panel each");
    v("velocity_tolerance", velocity_tolerance,
      "relative tolerance of the velocity check (finite differences of positions over publish "
      "stamps vs the URDF "
      "velocity limit)",
      config::Range{0, 1});
    v("acceleration_tolerance", acceleration_tolerance,
      "relative tolerance of the acceleration check (finite differences vs the profile's "
      "acceleration limit)",
      config::Range{0, 10});
    v("stamp_jitter_s", stamp_jitter_s,
      "how far the interval between two publish stamps may differ from the interval the publisher "
      "moved in; the "
      "safety filter and the robot adapter stamp with the time of the step that computed the "
      "sample, so this "
      "only covers the clocks; a finite difference is a violation only if no timing within this of "
      "the stamps "
      "satisfies the limit",
      config::Range{0, 0.1});
    v("acceleration_window_s", acceleration_window_s,
      "accelerations are differenced from velocities over intervals at least this long (> "
      "stamp_jitter_s)",
      config::Range{1e-4, 1});
    v("state_tolerance_rad", state_tolerance_rad,
      "a measured joint this far past a URDF limit counts as a robot-state violation (simulated "
      "and real joints "
      "overshoot their limits slightly under load)",
      config::Range{0, 1});
    v("estop_window_s", estop_window_s,
      "velocity / acceleration violations of samples stamped within this long after an e-stop "
      "engage (safety/estop "
      "publish stamp) are counted apart, as stops at an e-stop (the e-stop stops at once, by "
      "design: "
      "docs/safety.md); 0 = count them as violations",
      config::Range{0, 10});
    v("progress_period_s", progress_period_s,
      "print a progress line (samples per stage) to stderr this often (0 = none)",
      config::Range{0, 3600});
    v("gate", gate,
      "the violation counts that make a run fail: their sum is summary_json's gated_violations "
      "(the main job, CI, "
      "the deployment and multi-host tests fail when it is not 0); the others are reported. "
      "Checks: "
      "command_position, command_velocity, command_acceleration, nan_commands, robot_state, "
      "state_velocity, "
      "state_acceleration");
  }
};

struct Stage {
  std::string topic;
  uint64_t received = 0;
  LogHistogram
      latency_us;  // publish stamp - source stamp, first sample of each source stamp (fixed size)
  FirstPerSource first;
  void add(int64_t source, int64_t publish) {
    ++received;
    // holding / periodic samples repeat the newest source stamp: only the first one is latency
    if (first.accept(source) && publish >= source)
      latency_us.add(static_cast<double>(publish - source) * 1e-3);
  }
};

// nearest rank within the histogram's error (0.39 % + 1 ns); p 100 = the exact max
double pct(const LogHistogram& h, double p) { return h.percentile(p); }

class MonitorNode {
 public:
  static constexpr const char* kName = "monitor";
  static constexpr const char* kDescription =
      "mimic monitor: per-stage sample counts, drops, latency (source stamp -> publish stamp), "
      "limit violations "
      "and safety interventions of a running pipeline; JSON summary and a PNG of operator vs robot "
      "joints.";
  using Config = MonitorConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    auto p = robot_model::RobotProfile::load_by_id(cfg.robot);
    if (!p) throw config::ConfigError("robot: " + p.error().message);
    profile_ = std::move(*p);
    for (const auto& g : cfg.gate) {
      if (violation(g) == nullptr)
        throw config::ConfigError("gate: '" + g + "' is not a violation check");
    }
    if (!(cfg.acceleration_window_s > cfg.stamp_jitter_s))
      throw config::ConfigError("acceleration_window_s must be larger than stamp_jitter_s");
    fd_.jitter_s = cfg.stamp_jitter_s;
    fd_.velocity_tolerance = cfg.velocity_tolerance;
    fd_.acceleration_tolerance = cfg.acceleration_tolerance;
    fd_.window_s = cfg.acceleration_window_s;
    cmd_fd_.streams.resize(profile_->joints().size());
    state_fd_.streams.resize(profile_->joints().size());
    auto& part = ctx.participant();
    const dds::Qos deep{"monitor", dds::Qos::Reliability::best_effort,
                        dds::Qos::Durability::volatile_, 4096};
    body_ = part.reader<msg::BodyPose>("operator/body_pose", deep);
    target_ = part.reader<msg::JointTarget>("robot/joint_target", deep);
    command_ = part.reader<msg::JointCommand>("robot/joint_command", deep);
    state_ = part.reader<msg::JointState>("robot/joint_state", deep);
    status_ = part.reader<msg::SafetyStatus>(
        "safety/status", dds::Qos{"monitor_status", dds::Qos::Reliability::reliable,
                                  dds::Qos::Durability::transient_local, 64});
    estop_ = part.reader<msg::EStop>("safety/estop",
                                     dds::Qos{"monitor_estop", dds::Qos::Reliability::reliable,
                                              dds::Qos::Durability::transient_local, 256});
    health_ = part.reader<msg::Health>("mimic/health",
                                       dds::Qos{"monitor_health", dds::Qos::Reliability::reliable,
                                                dds::Qos::Durability::transient_local, 256});
    wakeup_.attach(*body_, *target_, *command_, *state_);
    for (const char* t :
         {"operator/body_pose", "robot/joint_target", "robot/joint_command", "robot/joint_state"}) {
      stages_.emplace_back();
      stages_.back().topic = t;
    }
    for (const auto& j : cfg.plot_joints)
      if (!profile_->index(j))
        throw config::ConfigError("plot_joints: robot " + profile_->id() + " has no joint '" + j +
                                  "'");
  }
  void activate(Context&) { start_ = mono_now_ns(); }

  StepResult step(Context& ctx) {
    wakeup_.wait_for(std::chrono::milliseconds(50));
    const int64_t now = mono_now_ns();
    const double t = ns_to_seconds(now - start_);
    msg::BodyPose b;
    while (body_->take_next(b)) {
      stages_[0].add(b.header().source_stamp_ns(), b.header().publish_stamp_ns());
      last_body_ = now;
    }
    msg::JointTarget jt;
    while (target_->take_next(jt)) {
      stages_[1].add(jt.header().source_stamp_ns(), jt.header().publish_stamp_ns());
      // a malformed target (fewer positions than names) is traced as far as it goes
      for (size_t k = 0; k < jt.names().size() && k < jt.positions().size(); ++k)
        trace("target", jt.names()[k], t, jt.positions()[k]);
    }
    msg::JointCommand c;
    while (command_->take_next(c)) {
      stages_[2].add(c.header().source_stamp_ns(), c.header().publish_stamp_ns());
      check_command(c);
      for (size_t k = 0; k < c.names().size() && k < c.positions().size(); ++k)
        trace("command", c.names()[k], t, c.positions()[k]);
    }
    msg::JointState s;
    while (state_->take_next(s)) {
      stages_[3].add(s.header().source_stamp_ns(), s.header().publish_stamp_ns());
      bool skipped = false;
      for (size_t k = 0; k < s.names().size() && k < s.positions().size(); ++k) {
        const auto idx = profile_->index(s.names()[k]);
        const double q = s.positions()[k];
        if (idx) {
          const auto& j = profile_->joints()[*idx];
          if (std::isfinite(q))
            skipped |= differentiate(state_fd_, *idx, s.header().publish_stamp_ns(), q);
          const double excess =
              !std::isfinite(q) ? INFINITY : std::max(j.lower_rad - q, q - j.upper_rad);
          if (excess > worst_state_excess_) {
            worst_state_excess_ = excess;
            worst_state_joint_ = j.name;
          }
          if (excess > cfg_.state_tolerance_rad) ++state_violations_;
          if (std::isfinite(q)) {
            auto it = state_range_.try_emplace(j.name, q, q).first;
            it->second.first = std::min(it->second.first, q);
            it->second.second = std::max(it->second.second, q);
          }
        }
        trace("robot", s.names()[k], t, q);
      }
      state_fd_.skipped += skipped;
    }
    msg::SafetyStatus st;
    while (status_->take_next(st)) {
      last_status_ = st;
      max_code_ = std::max<int>(max_code_, st.code());
    }
    msg::Health h;
    while (health_->take_next(h)) health_by_[h.instance()] = h;
    msg::EStop e;
    while (estop_->take_next(e))
      if (e.engage()) engages_.push_back(e.header().publish_stamp_ns());
    ctx.set_counter("commands", stages_[2].received);
    ctx.set_counter("states", stages_[3].received);
    if (cfg_.progress_period_s > 0 && now >= next_progress_) {
      next_progress_ = now + seconds_to_ns(cfg_.progress_period_s);
      std::fprintf(stderr,
                   "monitor: %5.1f s  body poses %llu  targets %llu  commands %llu  states %llu  "
                   "gated violations %llu\n",
                   t, ull(stages_[0].received), ull(stages_[1].received), ull(stages_[2].received),
                   ull(stages_[3].received), ull(gated()));
    }
    if (cfg_.duration_s > 0 && t >= cfg_.duration_s) return finish();
    if (cfg_.idle_exit_s > 0 && last_body_ != 0 &&
        now - last_body_ > seconds_to_ns(cfg_.idle_exit_s))
      return finish();
    return StepResult::running;
  }
  void deactivate(Context&) {
    if (!finished_) finish();
  }

 private:
  void trace(const char* kind, const std::string& joint, double t, double q) {
    if (std::find(cfg_.plot_joints.begin(), cfg_.plot_joints.end(), joint) ==
        cfg_.plot_joints.end())
      return;
    decimated_.try_emplace(std::string(kind) + ":" + joint, kTracePoints).first->second.add(t, q);
  }

  // Velocity / acceleration of one stream (topic), per joint, from positions and publish stamps.
  // The facade does not tell writers apart, so two writers on one topic interleave here (and show
  // as violations: two sources commanding one robot).
  struct FdStream {
    std::vector<JointDifferencer> streams;  // by profile joint index
    uint64_t velocity = 0, acceleration = 0;
    uint64_t skipped =
        0;  // messages whose stamp was not after the previous one (of a joint they carry)
    // stamps of the violating samples (classified at the end: an e-stop engage may arrive after the
    // commands it caused), and what was classified as a stop at an e-stop
    struct Violation {
      int64_t stamp_ns;
      double ratio;
      size_t joint;
    };
    std::vector<Violation> velocity_at, acceleration_at;
    uint64_t estop_velocity = 0, estop_acceleration = 0;
    double worst_velocity = 0, worst_acceleration = 0;  // observed / allowed
    std::string worst_velocity_joint, worst_acceleration_joint;
  };
  // Returns true when the sample's stamp was not after the joint's previous one.
  bool differentiate(FdStream& f, size_t idx, int64_t stamp_ns, double q) {
    const auto& j = profile_->joints()[idx];
    const FdResult r =
        f.streams[idx].add(stamp_ns, q, j.velocity_radps, j.acceleration_radps2, fd_);
    f.velocity += r.velocity;
    f.acceleration += r.acceleration;
    // a violation's ratio joins the worst once it is known not to be a stop at an e-stop (finish())
    constexpr size_t kMaxKept = 1 << 20;
    if (r.velocity && f.velocity_at.size() < kMaxKept)
      f.velocity_at.push_back({stamp_ns, r.velocity_ratio, idx});
    if (r.acceleration && f.acceleration_at.size() < kMaxKept)
      f.acceleration_at.push_back({stamp_ns, r.acceleration_ratio, idx});
    if (!r.velocity) worst(f.worst_velocity, f.worst_velocity_joint, r.velocity_ratio, idx);
    if (!r.acceleration)
      worst(f.worst_acceleration, f.worst_acceleration_joint, r.acceleration_ratio, idx);
    return r.skipped;
  }
  void worst(double& w, std::string& joint, double ratio, size_t idx) const {
    if (ratio > w) {
      w = ratio;
      joint = profile_->joints()[idx].name;
    }
  }

  void check_command(const msg::JointCommand& c) {
    bool skipped = false;
    for (size_t k = 0; k < c.names().size() && k < c.positions().size(); ++k) {
      const auto idx = profile_->index(c.names()[k]);
      if (!idx) {
        ++unknown_joints_;
        continue;
      }
      const auto& j = profile_->joints()[*idx];
      const double q = c.positions()[k];
      // the velocity field is the publisher's claim: only its finiteness is checked here
      const bool finite_v = k >= c.velocities().size() || std::isfinite(c.velocities()[k]);
      if (!std::isfinite(q) || !finite_v) ++nan_commands_;
      if (!std::isfinite(q)) continue;
      if (q < j.lower_rad - 1e-9 || q > j.upper_rad + 1e-9) ++position_violations_;
      skipped |= differentiate(cmd_fd_, *idx, c.header().publish_stamp_ns(), q);
    }
    cmd_fd_.skipped += skipped;
  }

  // The counter of a violation check by its summary_json name; nullptr for no such check.
  const uint64_t* violation(const std::string& name) const {
    if (name == "command_position") return &position_violations_;
    if (name == "command_velocity") return &cmd_fd_.velocity;
    if (name == "command_acceleration") return &cmd_fd_.acceleration;
    if (name == "nan_commands") return &nan_commands_;
    if (name == "robot_state") return &state_violations_;
    if (name == "state_velocity") return &state_fd_.velocity;
    if (name == "state_acceleration") return &state_fd_.acceleration;
    return nullptr;
  }
  uint64_t gated() const {
    uint64_t n = 0;
    for (const auto& g : cfg_.gate) n += *violation(g);
    return n;
  }

  // Moves the violations stamped within estop_window_s after an engage to the e-stop counts.
  void classify_estop_stops() {
    std::sort(engages_.begin(), engages_.end());
    const auto window = seconds_to_ns(cfg_.estop_window_s);
    auto at_estop = [&](int64_t t) {
      if (window <= 0) return false;
      auto it = std::upper_bound(engages_.begin(), engages_.end(), t);  // the first engage after t
      return it != engages_.begin() && t - *std::prev(it) <= window;
    };
    for (FdStream* f : {&cmd_fd_, &state_fd_}) {
      const char* stream = f == &cmd_fd_ ? "command" : "state";
      // one check's violations: stops at an e-stop counted apart, the others join the worst
      auto classify = [&](const std::vector<FdStream::Violation>& at, const char* check,
                          uint64_t& count, uint64_t& at_stop, double& worst_ratio,
                          std::string& worst_joint) {
        for (const auto& v : at) {
          if (at_estop(v.stamp_ns)) {
            ++at_stop;
          } else {
            worst(worst_ratio, worst_joint, v.ratio, v.joint);
            keep_example(stream, check, v);
          }
        }
        count -= at_stop;
      };
      classify(f->velocity_at, "velocity", f->velocity, f->estop_velocity, f->worst_velocity,
               f->worst_velocity_joint);
      classify(f->acceleration_at, "acceleration", f->acceleration, f->estop_acceleration,
               f->worst_acceleration, f->worst_acceleration_joint);
    }
  }

  // The first violations (of the finite-difference checks), to find where they happened.
  void keep_example(const char* stream, const char* check, const FdStream::Violation& v) {
    if (examples_.size() >= 20) return;
    examples_.push_back(fmt::format(
        "{{\"stream\": \"{}\", \"check\": \"{}\", \"joint\": \"{}\", \"publish_stamp_ns\": {}, "
        "\"ratio\": {:.3f}}}",
        stream, check, profile_->joints()[v.joint].name, v.stamp_ns, v.ratio));
  }

  StepResult finish() {
    finished_ = true;
    classify_estop_stops();
    std::printf("== pipeline summary (%s, %.1f s)\n", profile_->id().c_str(),
                ns_to_seconds(mono_now_ns() - start_));
    std::printf("%-22s %9s %7s %10s %10s %10s   (latency: source stamp -> stage publish, us)\n",
                "stage", "samples", "gaps", "p50", "p99", "max");
    const std::vector<uint64_t> gaps{body_->gaps(), target_->gaps(), command_->gaps(),
                                     state_->gaps()};
    for (size_t i = 0; i < stages_.size(); ++i) {
      const auto& s = stages_[i];
      std::printf("%-22s %9llu %7llu %10.1f %10.1f %10.1f\n", s.topic.c_str(),
                  static_cast<unsigned long long>(s.received),
                  static_cast<unsigned long long>(gaps[i]), pct(s.latency_us, 50),
                  pct(s.latency_us, 99), s.latency_us.max());
    }
    std::printf(
        "limit violations: command position %llu, command velocity %llu, command acceleration "
        "%llu, "
        "NaN commands %llu, robot state %llu (beyond %.3f rad), state velocity %llu, state "
        "acceleration %llu\n",
        ull(position_violations_), ull(cmd_fd_.velocity), ull(cmd_fd_.acceleration),
        ull(nan_commands_), ull(state_violations_), cfg_.state_tolerance_rad,
        ull(state_fd_.velocity), ull(state_fd_.acceleration));
    std::printf(
        "  finite differences over publish stamps (jitter %.1f ms, window %.1f ms): worst of "
        "allowed: command "
        "velocity %.2f (%s), acceleration %.2f (%s); state velocity %.2f (%s), acceleration %.2f "
        "(%s); "
        "stamps not increasing: command %llu, state %llu\n",
        cfg_.stamp_jitter_s * 1e3, cfg_.acceleration_window_s * 1e3, cmd_fd_.worst_velocity,
        cmd_fd_.worst_velocity_joint.c_str(), cmd_fd_.worst_acceleration,
        cmd_fd_.worst_acceleration_joint.c_str(), state_fd_.worst_velocity,
        state_fd_.worst_velocity_joint.c_str(), state_fd_.worst_acceleration,
        state_fd_.worst_acceleration_joint.c_str(), ull(cmd_fd_.skipped), ull(state_fd_.skipped));
    if (!engages_.empty())
      std::printf(
          "  e-stop engages %zu; stops at an e-stop (within %.2f s of an engage, not violations): "
          "command "
          "velocity %llu, acceleration %llu; state velocity %llu, acceleration %llu\n",
          engages_.size(), cfg_.estop_window_s, ull(cmd_fd_.estop_velocity),
          ull(cmd_fd_.estop_acceleration), ull(state_fd_.estop_velocity),
          ull(state_fd_.estop_acceleration));
    {
      std::string keys;
      for (const auto& g : cfg_.gate) keys += (keys.empty() ? "" : ", ") + g;
      std::printf("  gated (these fail the run): %llu of %s\n", ull(gated()), keys.c_str());
    }
    if (unknown_joints_ > 0)
      std::printf("  command entries naming joints robot %s lacks: %llu\n", profile_->id().c_str(),
                  ull(unknown_joints_));
    if (worst_state_excess_ > 0)
      std::printf("  measured joints past a limit by at most %.4f rad (%s)\n", worst_state_excess_,
                  worst_state_joint_.c_str());
    if (const auto most = largest_motion(); most.second > 0)
      std::printf(
          "robot motion: joints moved up to %.3f rad (%s, range of the measured position)\n",
          most.second, most.first.c_str());
    uint64_t interventions = last_status_ ? last_status_->interventions() : 0;
    std::printf("safety: interventions %llu, strongest status code %d%s\n", ull(interventions),
                max_code_, last_status_ ? (", last: " + last_status_->reason()).c_str() : "");
    if (last_status_)
      for (const auto& k : last_status_->counters())
        if (k.value() > 0) std::printf("  %-24s %llu\n", k.name().c_str(), ull(k.value()));
    std::string drops;
    for (const auto& [inst, h] : health_by_)
      for (const auto& k : h.counters())
        if ((k.name().find("drop") != std::string::npos ||
             k.name().find("gap") != std::string::npos ||
             k.name().find("lost") != std::string::npos) &&
            k.value() > 0)
          drops += "  " + inst + "." + k.name() + " = " + std::to_string(k.value()) + "\n";
    std::printf("drops reported by the processes:%s\n%s", drops.empty() ? " none" : "",
                drops.c_str());
    if (!cfg_.summary_json.empty()) write_json(gaps, interventions);
    if (!cfg_.plot_png.empty()) write_plot();
    std::fflush(stdout);
    return StepResult::done;
  }
  static unsigned long long ull(uint64_t v) { return static_cast<unsigned long long>(v); }
  std::pair<std::string, double> largest_motion() const {
    std::pair<std::string, double> most{"", 0.0};
    for (const auto& [name, r] : state_range_)
      if (r.second - r.first > most.second) most = {name, r.second - r.first};
    return most;
  }

  void write_json(const std::vector<uint64_t>& gaps, uint64_t interventions) {
    std::ostringstream o;
    o << "{\n  \"robot\": \"" << profile_->id() << "\",\n  \"stages\": [\n";
    for (size_t i = 0; i < stages_.size(); ++i) {
      const auto& s = stages_[i];
      auto num = [](double v) {
        return std::isfinite(v) ? std::to_string(v) : std::string("null");
      };
      o << "    {\"topic\": \"" << s.topic << "\", \"samples\": " << s.received
        << ", \"gaps\": " << gaps[i] << ", \"latency_p50_us\": " << num(pct(s.latency_us, 50))
        << ", \"latency_p99_us\": " << num(pct(s.latency_us, 99))
        << ", \"latency_max_us\": " << num(s.latency_us.max()) << "}"
        << (i + 1 < stages_.size() ? "," : "") << "\n";
    }
    auto num = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("null"); };
    o << "  ],\n  \"gated_violations\": " << gated() << ", \"gate\": [";
    for (size_t i = 0; i < cfg_.gate.size(); ++i)
      o << (i ? ", " : "") << "\"" << cfg_.gate[i] << "\"";
    o << "],\n  \"violations\": {\"command_position\": " << position_violations_
      << ", \"command_velocity\": " << cmd_fd_.velocity
      << ", \"command_acceleration\": " << cmd_fd_.acceleration
      << ", \"nan_commands\": " << nan_commands_ << ", \"robot_state\": " << state_violations_
      << ", \"state_velocity\": " << state_fd_.velocity
      << ", \"state_acceleration\": " << state_fd_.acceleration
      << ", \"robot_state_worst_excess_rad\": " << num(worst_state_excess_) << "},\n";
    o << "  \"violation_examples\": [";
    for (size_t i = 0; i < examples_.size(); ++i) o << (i ? ", " : "") << examples_[i];
    o << "],\n";
    o << "  \"estop\": {\"engages\": " << engages_.size()
      << ", \"window_s\": " << cfg_.estop_window_s
      << ", \"command_velocity\": " << cmd_fd_.estop_velocity
      << ", \"command_acceleration\": " << cmd_fd_.estop_acceleration
      << ", \"state_velocity\": " << state_fd_.estop_velocity
      << ", \"state_acceleration\": " << state_fd_.estop_acceleration << "},\n";
    // observed / allowed of the worst finite difference (<= 1: within the limit), and the settings
    o << "  \"finite_differences\": {\"stamp_jitter_s\": " << cfg_.stamp_jitter_s
      << ", \"acceleration_window_s\": " << cfg_.acceleration_window_s
      << ", \"velocity_tolerance\": " << cfg_.velocity_tolerance
      << ", \"acceleration_tolerance\": " << cfg_.acceleration_tolerance;
    for (const auto& [name, f] :
         {std::pair<const char*, const FdStream*>{"command", &cmd_fd_}, {"state", &state_fd_}})
      o << ", \"" << name << "_stamps_not_increasing\": " << f->skipped << ", \"" << name
        << "_worst_velocity_ratio\": " << num(f->worst_velocity) << ", \"" << name
        << "_worst_velocity_joint\": \"" << f->worst_velocity_joint << "\", \"" << name
        << "_worst_acceleration_ratio\": " << num(f->worst_acceleration) << ", \"" << name
        << "_worst_acceleration_joint\": \"" << f->worst_acceleration_joint << "\"";
    o << "},\n  \"safety_interventions\": " << interventions << ",\n  \"safety_counters\": {";
    if (last_status_)  // the safety filter's interventions by kind (its last safety/status)
      for (size_t i = 0; i < last_status_->counters().size(); ++i)
        o << (i ? ", " : "") << "\"" << last_status_->counters()[i].name()
          << "\": " << last_status_->counters()[i].value();
    o << "},\n  \"safety_max_code\": " << max_code_ << ",\n  \"robot_motion_rad\": {";
    // how far each measured joint moved (max - min over the run): did the robot follow at all
    bool first = true;
    for (const auto& [name, r] : state_range_) {
      o << (first ? "" : ", ") << "\"" << name << "\": " << (r.second - r.first);
      first = false;
    }
    o << "}\n}\n";
    std::ofstream(cfg_.summary_json) << o.str();
    std::printf("summary: %s\n", cfg_.summary_json.c_str());
  }

  void write_plot() {
    std::vector<plot::Raster> panels;
    for (const auto& j : cfg_.plot_joints) {
      plot::Plot p(1000, 260);
      p.set_title(j + ": operator target vs robot").set_x_label("time [s]").set_y_label("rad");
      const auto& jt = profile_->joints()[*profile_->index(j)];
      for (const char* kind : {"target", "command", "robot"}) {
        auto it = decimated_.find(std::string(kind) + ":" + j);
        if (it == decimated_.end()) continue;
        const auto [ts, qs] = it->second.points();  // the whole run, decimated
        const std::string k = kind;
        if (!ts.empty())
          p.add_series(k == "target" ? "retargeted operator (joint_target)"
                                     : (k == "command" ? "safety filter (joint_command)"
                                                       : "robot (joint_state)"),
                       ts, qs);
      }
      plot::SeriesStyle dashed;
      dashed.line = plot::LineStyle::dashed;
      dashed.color = plot::Color{120, 120, 120};
      p.add_hline(jt.lower_rad, "URDF limits", dashed).add_hline(jt.upper_rad, "", dashed);
      auto r = p.render();
      if (!r) {
        log().warn("monitor: plot {}: {}", j, r.error().message);
        continue;
      }
      panels.push_back(std::move(*r));
    }
    if (panels.empty()) return;
    if (auto ok = plot::write_png_column(cfg_.plot_png, panels))
      std::printf("plot: %s\n", cfg_.plot_png.c_str());
    else
      log().error("monitor: {}", ok.error().message);
  }

  Config cfg_;
  std::optional<robot_model::RobotProfile> profile_;
  std::unique_ptr<dds::Reader<msg::BodyPose>> body_;
  std::unique_ptr<dds::Reader<msg::JointTarget>> target_;
  std::unique_ptr<dds::Reader<msg::JointCommand>> command_;
  std::unique_ptr<dds::Reader<msg::JointState>> state_;
  std::map<std::string, std::pair<double, double>> state_range_;  // joint -> measured min, max
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> status_;
  std::unique_ptr<dds::Reader<msg::Health>> health_;
  std::unique_ptr<dds::Reader<msg::EStop>> estop_;
  std::vector<int64_t> engages_;       // publish stamps of the e-stop engages seen
  std::vector<std::string> examples_;  // the first finite-difference violations, as JSON objects
  Wakeup wakeup_;
  std::vector<Stage> stages_;
  static constexpr size_t kTracePoints = 4096;  // per "kind:joint" trace, whatever the run length
  std::map<std::string, DecimatedTrace> decimated_;  // "kind:joint" -> plot points
  std::map<std::string, msg::Health> health_by_;
  std::optional<msg::SafetyStatus> last_status_;
  int max_code_ = 0;
  double worst_state_excess_ = 0;
  std::string worst_state_joint_;
  int64_t start_ = 0, last_body_ = 0, next_progress_ = 0;
  FdSettings fd_;
  FdStream cmd_fd_, state_fd_;  // robot/joint_command, robot/joint_state
  uint64_t position_violations_ = 0, nan_commands_ = 0, state_violations_ = 0, unknown_joints_ = 0;
  bool finished_ = false;
};

}  // namespace

int monitor_main(int argc, char** argv) { return run<MonitorNode>(argc, argv); }

}  // namespace mimic::cli
