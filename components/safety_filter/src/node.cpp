#include "node.hpp"
#include "mimic/core/clock.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <array>
#include <chrono>

namespace mimic::safety_filter {
namespace {

constexpr int64_t kMaxWaitNs = 50'000'000;        // step() returns at least this often
constexpr int64_t kReportPeriodNs = 100'000'000;  // counters to the health message
constexpr size_t kMaxSamplesPerStep = 512;

uint8_t health_status(uint8_t code) {
  switch (code) {
    case kOk:
    case kLimited: return msg::STATUS_OK;
    case kStale: return msg::STATUS_STALE;
    case kFault: return msg::STATUS_ERROR;
    default: return msg::STATUS_DEGRADED;
  }
}

}  // namespace

void SafetyFilterNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  start_wall_ns_ =
      wall_now_ns();  // before the e-stop reader exists: what it receives is newer or history
  auto profile = robot_model::RobotProfile::load_by_id(cfg.robot);
  if (!profile) throw config::ConfigError("robot: " + profile.error().message);
  profile_ = std::make_unique<robot_model::RobotProfile>(std::move(*profile));
  auto filter = SafetyFilter::create(*profile_, cfg);
  if (!filter) throw config::ConfigError(filter.error().message);
  filter_ = std::move(*filter);
  for (const auto& c : filter_->missing_chains()) {
    log().info("jump.chains: profile {} has no chain '{}': its tip is not checked", profile_->id(),
               c);
  }
  // The e-stop latch survives restarts: a latched state file means we start latched; a file we
  // cannot read means we start latched too (fail safe); either way we start disabled.
  auto store =
      EStopStore::open(cfg.state_dir, ctx.participant().config().topic_namespace + ctx.instance());
  if (!store) throw config::ConfigError(store.error().message);
  store_ = std::move(*store);
  std::string err;
  const auto st = store_->load_fail_safe(&err);
  if (!err.empty()) log().error("e-stop state unreadable ({}): starting LATCHED", err);
  if (st.latched) {
    log().warn(
        "E-STOP latched before this start (by '{}'{}; {}): holding until a reset and an enable",
        st.source, st.reason.empty() ? "" : ": " + st.reason, store_->path());
    filter_->restore_estop(true, st.source, st.reason);
  }
  period_ns_ = seconds_to_ns(1.0 / cfg.command_rate_hz);
  status_period_ns_ = seconds_to_ns(1.0 / cfg.status_rate_hz);

  auto& p = ctx.participant();
  target_in_ = p.reader<msg::JointTarget>("robot/joint_target", dds::Qos::sensor_stream());
  walk_in_ = p.reader<msg::WalkCommand>("robot/walk_target", dds::Qos::sensor_stream());
  state_in_ = p.reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream());
  estop_in_ = p.reader<msg::EStop>("safety/estop", dds::Qos::event_latched());
  gamepad_in_ = p.reader<msg::GamepadState>("operator/gamepad", dds::Qos::sensor_stream());
  command_out_ = p.writer<msg::JointCommand>(
      "robot/joint_command", dds::Qos::sensor_stream().with_lifespan(cfg.command_lifespan_s));
  walk_out_ = p.writer<msg::WalkCommand>("robot/walk_command", dds::Qos::sensor_stream());
  status_out_ = p.writer<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
  // Targets, e-stops, gamepads and walk targets run the step at once (the command latency path).
  driver_.configure(ctx.gate(), parse_step_thread(cfg.step_thread),
                    [this, &ctx] { return work(ctx); });
  driver_.attach(*target_in_, *estop_in_, *gamepad_in_, *walk_in_);
  command_msg_.robot(profile_->id());
  command_msg_.names(filter_->joint_names());
  command_msg_.positions().assign(filter_->joint_names().size(), 0.0);
  command_msg_.velocities().assign(filter_->joint_names().size(), 0.0);
  walk_msg_.robot(profile_->id());
  status_msg_.robot(profile_->id());
  log().info(
      "safety filter for {} ({} joints): moving average N={}, Kalman {}{}, command period {:.1f} "
      "ms, "
      "deadman '{}'",
      profile_->id(), filter_->joint_names().size(), filter_->moving_average_window(),
      cfg.kalman.enabled ? "on" : "off",
      cfg.kalman.enabled && cfg.kalman.constrained ? " (constrained)" : "",
      1e3 / cfg.command_rate_hz, cfg.deadman.button);
  report(ctx, mono_now_ns(), true);
}

void SafetyFilterNode::activate(Context& ctx) {
  const int64_t now = mono_now_ns();
  next_status_ns_ = now;
  const bool latched = filter_->estop_latched();
  filter_->start(now, start_wall_ns_);
  ctx.set_status(msg::STATUS_STALE, "waiting for robot/joint_state");
  log().info("e-stop state {} ({}); motion needs an operator's enable",
             latched ? "LATCHED" : "clear", store_->path());
}

void SafetyFilterNode::log_rejection(Verdict v) {
  static std::array<RateLimit, 8> limits{RateLimit(2.0), RateLimit(2.0), RateLimit(2.0),
                                         RateLimit(2.0), RateLimit(2.0), RateLimit(2.0),
                                         RateLimit(2.0), RateLimit(2.0)};
  const size_t k = static_cast<size_t>(v);
  if (k < limits.size() && limits[k].ready()) {
    log().warn("joint_target rejected ({}): {} [{} rejected so far]", verdict_name(v),
               filter_->last_rejection(), targets_received_ - targets_accepted_);
  }
}

void SafetyFilterNode::on_estop_message(Context& ctx, int64_t now, bool& command_now,
                                        bool& walk_now) {
  ++estops_received_;
  const EStopEvent e{estop_.engage(), estop_.reset(),  estop_.enable(),
                     estop_.source(), estop_.reason(), estop_.header().publish_stamp_ns()};
  using C = EStopLatch::Change;
  const C c = filter_->on_estop(e, now);
  if (e.engage) log().warn("E-STOP engage from '{}': {}", estop_.source(), estop_.reason());
  switch (c) {
    case C::engaged:
    case C::reset:
      persist(ctx);
      if (c == C::reset)
        log().warn("e-stop reset by '{}': holding until an operator's enable", estop_.source());
      break;
    case C::enabled:
      log().warn("enabled by '{}': following targets (activation ramp)", estop_.source());
      break;
    case C::enable_refused:
      log().warn("enable from '{}' refused: the e-stop is latched (by '{}'); reset it first",
                 estop_.source(), filter_->estop().source());
      break;
    case C::history_ignored:
      log().info("{} from '{}' ignored: published before this process started",
                 e.reset ? "reset" : "enable", estop_.source());
      break;
    case C::none: break;
  }
  if (c != C::none) {
    command_now = true;
    walk_now = true;
  }
}

void SafetyFilterNode::persist(Context& ctx) {
  persist_failed_ = !store_->persist(filter_->estop());
  if (persist_failed_)
    ctx.set_status(msg::STATUS_ERROR, "e-stop state not persisted to " + store_->path());
}

void SafetyFilterNode::drain(Context& ctx, int64_t now, bool& command_now, bool& walk_now) {
  for (size_t i = 0; i < kMaxSamplesPerStep && estop_in_->take_next(estop_); ++i) {
    on_estop_message(ctx, now, command_now, walk_now);
  }
  for (size_t i = 0; i < kMaxSamplesPerStep && gamepad_in_->take_next(pad_); ++i) {
    ++gamepads_received_;
    filter_->on_gamepad(pad_.pad_id(), pad_.connected(), pad_.buttons(), now);
  }
  for (size_t i = 0; i < kMaxSamplesPerStep && state_in_->take_next(state_); ++i) {
    ++states_received_;
    const bool first = !filter_->has_robot_state();
    if (!filter_->on_joint_state(
            {state_.robot(), state_.names(), state_.positions(), state_.velocities()}, now)) {
      static RateLimit rl(2.0);
      if (rl.ready()) log().warn("joint_state rejected: {}", filter_->last_rejection());
    } else if (first) {
      log().info("first robot/joint_state: commanding from the measured state");
      command_now = true;
    }
  }
  for (size_t i = 0; i < kMaxSamplesPerStep && walk_in_->take_next(walk_target_); ++i) {
    if (filter_->on_walk_target(walk_target_.robot(), walk_target_.forward_mps(),
                                walk_target_.side_mps(), walk_target_.turn_radps(),
                                walk_target_.header().source_stamp_ns(), now)) {
      walk_now = true;
    } else {
      static RateLimit rl(2.0);
      if (rl.ready()) log().warn("walk_target rejected: {}", filter_->last_rejection());
    }
  }
  for (size_t i = 0; i < kMaxSamplesPerStep && target_in_->take_next(target_); ++i) {
    ++targets_received_;
    const Verdict v = filter_->on_target(
        {target_.robot(), target_.names(), target_.positions(), target_.velocities(),
         target_.tracking_confidence(), target_.persons_in_view(),
         target_.header().source_stamp_ns(), target_.mode()},
        now);
    if (v == Verdict::accepted) {
      ++targets_accepted_;
      command_now = true;
    } else {
      log_rejection(v);
    }
  }
}

StepResult SafetyFilterNode::step(Context&) {
  driver_.run(kMaxWaitNs);
  return StepResult::running;
}

int64_t SafetyFilterNode::work(Context& ctx) {
  // the commands' publish stamp: the instant of the step they were computed for
  const ClockPair clocks = clock_pair_now();
  const int64_t now = clocks.mono_ns;
  const int64_t now_wall = clocks.wall_ns;
  bool command_now = false, walk_now = false;
  drain(ctx, now, command_now, walk_now);

  if (command_now || now - last_command_ns_ >= period_ns_) {
    const Command* c = filter_->command(now);
    last_command_ns_ = now;
    if (c != nullptr) publish_command(*c, now_wall);
  }
  if (walk_now || now - last_walk_ns_ >= period_ns_) {
    if (auto w = filter_->walk(now)) {
      publish_walk(*w);
      last_walk_ns_ = now;
    }
  }
  if (filter_->mode() != last_mode_) {
    log().info("mode {} -> {}: {}", mode_name(last_mode_), mode_name(filter_->mode()),
               filter_->reason(now));
    last_mode_ = filter_->mode();
  }
  if (static_cast<int>(filter_->code()) != last_code_ || now >= next_status_ns_) {
    publish_status(now);
    if (static_cast<int>(filter_->code()) != last_code_) {
      last_code_ = filter_->code();
      if (!persist_failed_) {
        ctx.set_status(health_status(filter_->code()),
                       filter_->code() == kOk ? "" : filter_->reason(now));
      }
      report(ctx, now, true);
    }
    next_status_ns_ = now + status_period_ns_;
  }
  report(ctx, now, false);
  return std::min(next_status_ns_, last_command_ns_ + period_ns_);
}

void SafetyFilterNode::publish_command(const Command& c, int64_t stamp_wall_ns) {
  command_msg_.header().source_stamp_ns(c.source_stamp_ns);
  auto& pos = command_msg_.positions();
  auto& vel = command_msg_.velocities();
  std::copy(c.positions.begin(), c.positions.end(), pos.begin());
  std::copy(c.velocities.begin(), c.velocities.end(), vel.begin());
  command_out_->write(command_msg_, stamp_wall_ns);
  ++commands_published_;
}

void SafetyFilterNode::publish_walk(const WalkOutput& w) {
  walk_msg_.header().source_stamp_ns(w.source_stamp_ns);
  walk_msg_.forward_mps(w.forward_mps);
  walk_msg_.side_mps(w.side_mps);
  walk_msg_.turn_radps(w.turn_radps);
  walk_out_->write(walk_msg_);
  ++walks_published_;
}

void SafetyFilterNode::publish_status(int64_t now) {
  status_msg_.header().source_stamp_ns(wall_now_ns());
  status_msg_.code(filter_->code());
  status_msg_.reason(filter_->reason(now));
  status_msg_.estop_latched(filter_->estop_latched());
  status_msg_.enabled(filter_->enabled());
  status_msg_.interventions(filter_->interventions());
  auto& cs = status_msg_.counters();
  cs.resize(kKindCount);
  for (size_t k = 0; k < kKindCount; ++k) {
    cs[k].name(kind_name(static_cast<Kind>(k)));
    cs[k].value(filter_->counters()[k]);
  }
  status_out_->write(status_msg_);
  ++statuses_published_;
}

void SafetyFilterNode::report(Context& ctx, int64_t now, bool force) {
  if (!force && now < next_report_ns_) return;
  next_report_ns_ = now + kReportPeriodNs;
  for (size_t k = 0; k < kKindCount; ++k)
    ctx.set_counter(kind_name(static_cast<Kind>(k)), filter_->counters()[k]);
  ctx.set_counter("interventions", filter_->interventions());
  ctx.set_counter("targets_received", targets_received_);
  ctx.set_counter("targets_accepted", targets_accepted_);
  ctx.set_counter("target_gaps", target_in_ ? target_in_->gaps() : 0);
  ctx.set_counter("joint_states_received", states_received_);
  ctx.set_counter("commands_published", commands_published_);
  ctx.set_counter("walk_published", walks_published_);
  ctx.set_counter("status_published", statuses_published_);
  ctx.set_counter("estop_messages", estops_received_);
  ctx.set_counter("gamepad_messages", gamepads_received_);
  ctx.set_counter("estop_latched", filter_->estop_latched() ? 1 : 0);
  ctx.set_counter("enabled", filter_->enabled() ? 1 : 0);
  ctx.set_counter("estop_engages", filter_->estop().engages());
  ctx.set_counter("estop_resets", filter_->estop().resets());
  ctx.set_counter("enables", filter_->estop().enables());
  ctx.set_counter("enables_refused", filter_->estop().refused());
  ctx.set_counter("estop_history_ignored", filter_->estop().history());
  ctx.set_counter("safety_code", filter_->code());
  ctx.set_counter("steps_dds", driver_.dds_steps());
  ctx.set_counter("steps_node", driver_.node_steps());
}

void SafetyFilterNode::deactivate(Context& ctx) {
  const int64_t now = mono_now_ns();
  if (filter_ && filter_->has_robot_state()) {
    // Last word: stay where the last command was, at rest, and stop walking.
    Command last;
    last.positions = command_msg_.positions();
    last.velocities.assign(last.positions.size(), 0.0);
    last.source_stamp_ns = command_msg_.header().source_stamp_ns();
    if (commands_published_ > 0) publish_command(last, wall_now_ns());
    WalkOutput zero;
    publish_walk(zero);
  }
  if (filter_) {
    status_msg_.header().source_stamp_ns(wall_now_ns());
    status_msg_.code(kHolding);
    status_msg_.reason("safety_filter stopped: no more commands");
    status_msg_.estop_latched(filter_->estop_latched());
    status_msg_.enabled(false);
    status_out_->write(status_msg_);
    status_out_->flush(std::chrono::milliseconds(200));
    report(ctx, now, true);
  }
}

}  // namespace mimic::safety_filter
