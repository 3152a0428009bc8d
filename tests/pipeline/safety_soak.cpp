// safety_soak: an adversarial operator for the safety chain's soak (docs/safety.md, "Proof at
// scale"). It plays the retargeter, the operator's e-stop tool and a gamepad at once, on the real
// topics of a running safety_filter + robot_adapter: robot/joint_target at `rate_hz` (smooth
// motion, fast reversals, goals beyond the position limits, sustained steps, random jumps, stale
// gaps, and per target at random: NaN/inf, one-frame spikes, wrong sizes, unknown joints, another
// robot, low confidence, two persons, duplicate / old / future source stamps, NaN velocities),
// safety/estop (engage -> reset -> enable every cycle) and operator/gamepad (deadman toggles in
// gamepad mode, pad disconnects). `mimic monitor` is the oracle (finite differences of
// robot/joint_command and robot/joint_state); this program only says what it sent, by kind.
//
// Every `cycle_s` (10 s of wall time) the stream runs the same schedule (fractions of the cycle):
//   0.00-0.20 smooth, with a stale gap (no targets for gap_s) at 0.10   0.20-0.30 reversals
//   0.30-0.40 beyond limits   0.40-0.50 sustained step   0.50-0.65 gamepad mode, deadman toggling
//   0.65-0.80 random targets (jumps)   0.80-1.00 smooth, with an e-stop engage at 0.85, its reset
//   estop_reset_after_s (0.3 s) and the enable estop_enable_after_s (0.5 s) after it. (The monitor
//   counts the stop at the engage apart for estop_window_s, 0.25 s: the reset comes after that.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/msg/buttons.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::soak {
namespace {

struct SoakConfig {
  std::string robot = "nao_v5";
  uint64_t targets = 1'000'000;
  double rate_hz = 4000;
  double cycle_s = 10;
  double gap_s = 0.3;
  double estop_reset_after_s = 0.3;
  double estop_enable_after_s = 0.5;
  uint32_t seed = 1;
  double injection_probability = 0.02;
  std::string deadman_button = "right_shoulder";
  double wait_s = 30;
  std::string summary_json;
  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot profile the targets are for");
    v("targets", targets, "stop after publishing this many joint targets", config::Range{1, 1e9});
    v("rate_hz", rate_hz, "joint targets per second (outside the stale gaps)",
      config::Range{1, 50000});
    v("cycle_s", cycle_s,
      "length of one pass through the schedule (smooth, reversals, beyond limits, step, gamepad, "
      "gap, random, smooth + e-stop)",
      config::Range{1, 600});
    v("gap_s", gap_s,
      "the stale gap of each cycle (no targets; the filter holds after its watchdog.hold_after_s)",
      config::Range{0, 60});
    v("estop_reset_after_s", estop_reset_after_s,
      "the reset follows each engage this long after it", config::Range{0.01, 60});
    v("estop_enable_after_s", estop_enable_after_s,
      "the enable follows each engage this long after it", config::Range{0.02, 60});
    v("seed", seed, "random seed (the same seed, the same stream)");
    v("injection_probability", injection_probability,
      "probability per target of one random fault (NaN, spike, wrong size, unknown joint, other "
      "robot, low "
      "confidence, two persons, duplicate/old/future stamp, NaN velocity)",
      config::Range{0, 1});
    v("deadman_button", deadman_button,
      "the safety filter's deadman button (toggled in the gamepad phase)",
      config::OneOf{msg::button_names(false)});
    v("wait_s", wait_s, "wait this long for the safety filter and the robot adapter to match",
      config::Range{0, 600});
    v("summary_json", summary_json, "write what was sent, by kind, here (\"\" = no file)");
  }
};

class SoakNode {
 public:
  static constexpr const char* kName = "safety_soak";
  static constexpr const char* kDescription =
      "safety_soak: an adversarial operator (joint targets, e-stops, gamepad deadman) for a "
      "running safety_filter + "
      "robot_adapter; mimic monitor is the oracle.";
  using Config = SoakConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    gap_ = cfg.gap_s / cfg.cycle_s;
    if (gap_ > 0.12) throw config::ConfigError("gap_s: at most 12 % of cycle_s");
    if (!(cfg.estop_enable_after_s > cfg.estop_reset_after_s))
      throw config::ConfigError("estop_enable_after_s must be larger than estop_reset_after_s");
    if (0.85 * cfg.cycle_s + cfg.estop_enable_after_s >= cfg.cycle_s)
      throw config::ConfigError(
          "estop_enable_after_s: the enable must come within the cycle (engage at 0.85 cycle_s)");
    auto p = robot_model::RobotProfile::load_by_id(cfg.robot);
    if (!p) throw config::ConfigError("robot: " + p.error().message);
    profile_ = std::make_unique<robot_model::RobotProfile>(std::move(*p));
    auto q0 = profile_->posture();
    if (!q0) throw config::ConfigError("robot: " + q0.error().message);
    q0_ = *q0;
    deadman_bit_ = *msg::button_bit(cfg.deadman_button);
    rng_.seed(cfg.seed);
    std::uniform_real_distribution<double> f(0.2, 1.2), ph(0, 2 * M_PI);
    for (size_t i = 0; i < q0_.size(); ++i) {
      freq_.push_back(f(rng_));
      phase_.push_back(ph(rng_));
    }
    auto& part = ctx.participant();
    targets_ = part.writer<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
    estop_ = part.writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    pad_ = part.writer<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
  }

  void activate(Context&) {
    const auto wait = std::chrono::milliseconds(static_cast<int64_t>(cfg_.wait_s * 1e3));
    // the filter and the adapter read safety/estop; the filter reads the targets
    if (!estop_->wait_for_readers(2, wait) || !targets_->wait_for_readers(1, wait))
      throw std::runtime_error("no safety_filter + robot_adapter matched within wait_s");
    t0_ = mono_now_ns();
    t0_wall_ = wall_now_ns();
    next_ns_ = t0_;
    send_estop(false, false, true, "soak start");  // the operator enables
    std::printf("soak: %llu targets at %.0f Hz, cycle %.1f s, seed %u\n",
                static_cast<unsigned long long>(cfg_.targets), cfg_.rate_hz, cfg_.cycle_s,
                cfg_.seed);
    std::fflush(stdout);
  }

  StepResult step(Context& ctx) {
    const int64_t now = mono_now_ns();
    const double t = static_cast<double>(now - t0_) * 1e-9;
    const auto cycle = static_cast<uint64_t>(t / cfg_.cycle_s);
    const double u = std::fmod(t, cfg_.cycle_s) / cfg_.cycle_s;  // where in the schedule
    events(cycle, u, now);
    gamepad(now, u);
    if (u >= 0.10 && u < 0.10 + gap_) {  // stale gap
      if (gap_cycle_ != cycle) ++counts_["stale_gaps"];
      gap_cycle_ = cycle;
      next_ns_ = now;
      const double end = (static_cast<double>(cycle) + 0.10 + gap_) * cfg_.cycle_s;
      sleep_until(std::min(now + 10'000'000, t0_ + static_cast<int64_t>(end * 1e9)));
      return StepResult::running;
    }
    const auto period = static_cast<int64_t>(1e9 / cfg_.rate_hz);
    for (int n = 0; n < 64 && next_ns_ <= now && sent_ < cfg_.targets; ++n, next_ns_ += period)
      publish(t, cycle, u);
    if (next_ns_ < now - 100'000'000) next_ns_ = now;  // fell far behind (a stall): do not burst
    ctx.set_counter("targets_sent", sent_);
    if (sent_ >= cfg_.targets) return finish();
    if (progress_ns_ <= now) {
      progress_ns_ = now + 5'000'000'000;
      std::fprintf(stderr, "soak: %6.1f s  %llu targets sent\n", t,
                   static_cast<unsigned long long>(sent_));
    }
    sleep_until(std::min(next_ns_, now + 2'000'000));
    return StepResult::running;
  }

  void deactivate(Context&) {}

 private:
  static void sleep_until(int64_t mono_ns) {
    const int64_t d = mono_ns - mono_now_ns();
    if (d > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(d));
  }

  void send_estop(bool engage, bool reset, bool enable, const char* reason) {
    msg::EStop e;
    e.engage(engage);
    e.reset(reset);
    e.enable(enable);
    e.source("safety_soak");
    e.reason(reason);
    estop_->write(e);
    ++counts_[engage ? "estop_engage" : reset ? "estop_reset" : "estop_enable"];
  }

  // The e-stop cycle, once per schedule pass.
  void events(uint64_t cycle, double u, int64_t now) {
    if (cycle != estop_cycle_) {
      estop_cycle_ = cycle;
      estop_phase_ = 0;
    }
    const double since_engage = static_cast<double>(now - engaged_at_ns_) * 1e-9;
    if (estop_phase_ == 0 && u >= 0.85) {
      send_estop(true, false, false, "soak engage");
      engaged_at_ns_ = now;
      estop_phase_ = 1;
    } else if (estop_phase_ == 1 && since_engage >= cfg_.estop_reset_after_s) {
      send_estop(false, true, false, "soak reset");
      estop_phase_ = 2;
    } else if (estop_phase_ == 2 && since_engage >= cfg_.estop_enable_after_s) {
      send_estop(false, false, true, "soak enable");
      estop_phase_ = 3;
    }
  }

  // A pad at 100 Hz; in the gamepad phase the deadman is held and released every 0.35 s of wall
  // time, and the pad disconnects now and then.
  void gamepad(int64_t now, double u) {
    if (now < next_pad_ns_) return;
    next_pad_ns_ = now + 10'000'000;
    msg::GamepadState g;
    g.pad_id(1);
    g.name("soak pad");
    g.kind("pro");
    const bool phase = u >= 0.50 && u < 0.65;
    const bool held =
        phase && (static_cast<int64_t>(static_cast<double>(now - t0_) * 1e-9 / 0.35) % 2 == 0);
    const bool disconnected = phase && std::uniform_real_distribution<double>(0, 1)(rng_) < 0.02;
    g.connected(!disconnected);
    g.buttons(held ? (1u << deadman_bit_) : 0u);
    pad_->write(g);
    ++counts_[!phase         ? "pad_idle"
              : disconnected ? "pad_disconnected"
              : held         ? "pad_deadman_held"
                             : "pad_deadman_released"];
  }

  void publish(double t, uint64_t cycle, double u) {
    const size_t n = q0_.size();
    std::vector<double> q(n), v(n, 0.0);
    const char* kind = "smooth";
    const bool beyond = u >= 0.30 && u < 0.40;
    for (size_t i = 0; i < n; ++i) {
      const auto& j = profile_->joints()[i];
      const double w = 2 * M_PI * freq_[i];
      double a = 0.3 * j.range(), x = std::sin(w * t + phase_[i]),
             dx = w * std::cos(w * t + phase_[i]);
      if (u >= 0.20 && u < 0.30) {  // triangle wave at 3 Hz: reversals at ~3.6 rad/s
        kind = "reversal";
        a = std::min(0.3, 0.3 * j.range());
        const double s = std::fmod(3.0 * t + phase_[i] / (2 * M_PI), 1.0);
        x = s < 0.5 ? 4 * s - 1 : 3 - 4 * s;
        dx = (s < 0.5 ? 4.0 : -4.0) * 3.0;
      } else if (beyond) {
        kind = "beyond_limits";
        a = 0.9 * j.range();
      }
      const double mid = 0.5 * (j.lower_rad + j.upper_rad);
      q[i] = beyond ? mid + a * x : j.clamp(q0_[i] + a * x);
      v[i] = a * dx;
    }
    if (u >= 0.40 &&
        u < 0.50) {  // a sustained step of 0.7 rad on one joint (more than the jump threshold)
      kind = "sustained_step";
      const size_t i = cycle % n;
      const auto& j = profile_->joints()[i];
      q[i] = q[i] + 0.7 <= j.upper_rad ? q[i] + 0.7 : q[i] - 0.7;
    } else if (u >= 0.65 && u < 0.80) {
      kind = "random";
      for (size_t i = 0; i < n; ++i) {
        const auto& j = profile_->joints()[i];
        q[i] = std::uniform_real_distribution<double>(j.lower_rad, j.upper_rad)(rng_);
      }
    }
    msg::JointTarget m;
    m.robot(profile_->id());
    m.names(profile_->joint_names());
    m.tracking_confidence(1.0f);
    m.persons_in_view(1);
    m.mode(u >= 0.50 && u < 0.65 ? msg::MODE_GAMEPAD : msg::MODE_FULL_BODY);
    int64_t stamp = wall_now_ns();
    std::uniform_real_distribution<double> uni(0, 1);
    if (uni(rng_) < cfg_.injection_probability) {
      const size_t i = std::uniform_int_distribution<size_t>(0, n - 1)(rng_);
      switch (std::uniform_int_distribution<int>(0, 11)(rng_)) {
        case 0:
          q[i] = NAN;
          kind = "nan";
          break;
        case 1:
          q[i] = (uni(rng_) < 0.5 ? 1 : -1) * INFINITY;
          kind = "inf";
          break;
        case 2:
          q[i] += 0.8;
          kind = "spike";
          break;
        case 3:
          q.resize(n - 1);
          kind = "wrong_size";
          break;
        case 4:
          m.names()[i] = "NoSuchJoint";
          kind = "unknown_joint";
          break;
        case 5:
          m.robot("another_robot");
          kind = "other_robot";
          break;
        case 6:
          m.tracking_confidence(0.2f);
          kind = "low_confidence";
          break;
        case 7:
          m.persons_in_view(2);
          kind = "two_persons";
          break;
        case 8:
          stamp = last_stamp_;
          kind = "duplicate_stamp";
          break;
        case 9:
          stamp -= 200'000'000;
          kind = "old_stamp";
          break;
        case 10:
          stamp += 5'000'000'000;
          kind = "future_stamp";
          break;
        default:
          v[i] = NAN;
          kind = "nan_velocity";
          break;
      }
    }
    m.positions(q);
    m.velocities(v);
    m.header().source_stamp_ns(stamp);
    last_stamp_ = stamp;
    targets_->write(m);
    ++sent_;
    ++counts_[std::string("target_") + kind];
  }

  StepResult finish() {
    const double s = static_cast<double>(mono_now_ns() - t0_) * 1e-9;
    std::printf("soak: %llu targets in %.1f s (%.0f per second)\n",
                static_cast<unsigned long long>(sent_), s, static_cast<double>(sent_) / s);
    for (const auto& [k, n] : counts_)
      std::printf("  %-28s %llu\n", k.c_str(), static_cast<unsigned long long>(n));
    if (!cfg_.summary_json.empty()) {
      std::ofstream o(cfg_.summary_json);
      o << "{\"targets\": " << sent_ << ", \"seconds\": " << s
        << ", \"start_wall_ns\": " << t0_wall_ << ", \"cycle_s\": " << cfg_.cycle_s
        << ", \"sent\": {";
      bool first = true;
      for (const auto& [k, n] : counts_) {
        o << (first ? "" : ", ") << "\"" << k << "\": " << n;
        first = false;
      }
      o << "}}\n";
    }
    std::fflush(stdout);
    return StepResult::done;
  }

  Config cfg_;
  std::unique_ptr<robot_model::RobotProfile> profile_;
  std::vector<double> q0_, freq_, phase_;
  uint32_t deadman_bit_ = 0;
  std::mt19937 rng_;
  std::unique_ptr<dds::Writer<msg::JointTarget>> targets_;
  std::unique_ptr<dds::Writer<msg::EStop>> estop_;
  std::unique_ptr<dds::Writer<msg::GamepadState>> pad_;
  int64_t t0_wall_ = 0;
  int64_t t0_ = 0, next_ns_ = 0, next_pad_ns_ = 0, progress_ns_ = 0, last_stamp_ = 0;
  double gap_ = 0;  // gap_s as a fraction of the cycle
  uint64_t sent_ = 0, estop_cycle_ = ~0ull, gap_cycle_ = ~0ull;
  int estop_phase_ = 0;
  int64_t engaged_at_ns_ = 0;
  std::map<std::string, uint64_t> counts_;
};

}  // namespace
}  // namespace mimic::soak

int main(int argc, char** argv) { return mimic::run<mimic::soak::SoakNode>(argc, argv); }
