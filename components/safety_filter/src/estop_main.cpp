// safety_estop: engages, resets or enables through safety/estop and waits until the safety filter
// (or the robot adapter) confirms it (docs/safety.md, "E-stop").
//   safety_estop                          engage, wait for the confirmation, exit 0
//   safety_estop --set action=reset       reset the latch (motion stays disabled)
//   safety_estop --set action=enable      enable motion (refused while latched)
//   safety_estop --set hold=true          engage and keep the latched message alive until Ctrl-C
//   --set confirm=[robot_adapter]         confirmed by the adapter's health (no safety filter
//   running)
//   --set confirm=[safety_filter,robot_adapter]   by both (what an operator's enable should wait
//   for)
// Exit codes: 0 confirmed, 2 bad configuration, 3 start-up failed, 4 not confirmed within wait_s.
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/fmt/fmt.h>
#include <spdlog/fmt/ranges.h>

#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::safety_filter {

struct EstopToolConfig {
  std::string action = "engage";
  std::string source = "safety_estop";
  std::string reason;
  double wait_s = 5.0;
  bool hold = false;
  std::vector<std::string> confirm{"safety_filter"};
  template <class V>
  void visit(V& v) {
    v("action", action,
      "engage | reset (clears the latch; motion stays disabled) | enable (arms motion)",
      config::OneOf{{"engage", "reset", "enable"}});
    v("source", source, "EStop.source: who engages or resets");
    v("reason", reason, "EStop.reason (free text)");
    v("wait_s", wait_s, "give up (exit 4) if no safety filter confirms within this time",
      config::Range{0.1, 600});
    v("hold", hold,
      "engage: keep running (the latched message stays available to late joiners) until stopped");
    v("confirm", confirm,
      "who must confirm, all of: safety_filter (safety/status), robot_adapter (its mimic/health "
      "counters); "
      "[] = nobody (send and wait wait_s for late joiners)");
  }
};

class SafetyEstopNode {
 public:
  static constexpr const char* kName = "safety_estop";
  static constexpr const char* kDescription =
      "safety_estop: engages (default) or resets the latching e-stop on safety/estop, or enables "
      "motion, and "
      "waits for the safety filter's (or the robot adapter's) confirmation.";
  using Config = EstopToolConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    out_ = ctx.participant().writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    for (const auto& c : cfg.confirm) {
      if (c == "safety_filter") {
        filter_ok_ = false;
        status_ =
            ctx.participant().reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
      } else if (c == "robot_adapter") {
        adapter_ok_ = false;
        // every process publishes health on this one keyless topic: a depth-1 reader holds only the
        // newest sample of all of them and could miss the adapter's for as long as it likes
        health_ = ctx.participant().reader<msg::Health>(
            "mimic/health", dds::Qos{"estop_health", dds::Qos::Reliability::reliable,
                                     dds::Qos::Durability::transient_local, 64});
      } else {
        throw config::ConfigError("confirm: '" + c +
                                  "' is neither safety_filter nor robot_adapter");
      }
    }
  }
  void activate(Context&) {
    msg_.engage(cfg_.action == "engage");
    msg_.reset(cfg_.action == "reset");
    msg_.enable(cfg_.action == "enable");
    msg_.source(cfg_.source);
    msg_.reason(cfg_.reason);
    deadline_ = mono_now_ns() + seconds_to_ns(cfg_.wait_s);
    if (cfg_.action == "engage") send();  // at once: late joiners get it from the history
  }
  // Resets and enables are sent once a reader has matched: a process ignores resets and enables
  // published before it started, so one sent into the void would be history to everyone.
  void send() {
    msg_.header().source_stamp_ns(wall_now_ns());
    out_->write(msg_);
    sent_wall_ns_ = msg_.header().publish_stamp_ns();
    sent_ = true;
    next_resend_ = mono_now_ns() + 200'000'000;
    log().info("{} sent on safety/estop; waiting for: {}", cfg_.action,
               fmt::join(cfg_.confirm, ", "));
  }
  // Does a state (latched, enabled) confirm the action?
  bool confirms(bool latched, bool enabled) const {
    if (cfg_.action == "engage") return latched;
    if (cfg_.action == "reset") return !latched;
    return enabled;
  }
  StepResult step(Context& ctx) {
    const bool engage = cfg_.action == "engage";
    if (!sent_) {
      // Everyone who must confirm is running (its status or active health heard): it started before
      // this message, so the message is not history to it, even if its reader matches only later.
      if (status_ && !filter_up_ && status_->wait(std::chrono::milliseconds(20)))
        filter_up_ = !status_->take_all().empty();
      if (health_ && !adapter_up_ && health_->wait(std::chrono::milliseconds(20))) {
        for (const auto& h : health_->take_all()) {
          adapter_up_ = adapter_up_ ||
                        (h.node_name() == "robot_adapter" && h.state() == msg::LIFECYCLE_ACTIVE);
        }
      }
      const bool up = (!status_ || filter_up_) && (!health_ || adapter_up_);
      if (up && out_->wait_for_readers(1, std::chrono::milliseconds(20))) {
        send();
      } else if (mono_now_ns() > deadline_) {
        throw std::runtime_error(fmt::format("not sent within {:g} s: {}", cfg_.wait_s,
                                             !up ? "not every process in 'confirm' is running"
                                                 : "no reader of safety/estop appeared"));
      }
      return StepResult::running;
    }
    if (filter_ok_ && adapter_ok_ && !cfg_.confirm.empty()) {
      if (!confirmed_) {
        confirmed_ = true;
        ctx.set_status(msg::STATUS_OK);
      }
      if (!cfg_.hold) return StepResult::done;
    }
    if (status_ && status_->wait(std::chrono::milliseconds(50))) {
      for (const auto& s : status_->take_all()) {
        if (s.header().publish_stamp_ns() < sent_wall_ns_ || filter_ok_)
          continue;  // from before our message
        if (confirms(s.estop_latched(), s.enabled())) {
          filter_ok_ = true;
          log().info("confirmed by the safety filter for {}: {}", s.robot(), s.reason());
        } else if (cfg_.action == "enable" && s.estop_latched()) {
          throw std::runtime_error("enable refused: the e-stop is latched (" + s.reason() +
                                   "); reset it first");
        }
      }
    }
    if (health_ && health_->wait(std::chrono::milliseconds(status_ ? 1 : 50))) {
      for (const auto& h : health_->take_all()) {
        if (h.node_name() != "robot_adapter" || h.header().publish_stamp_ns() < sent_wall_ns_ ||
            adapter_ok_)
          continue;
        int latched = -1, enabled = -1;
        for (const auto& c : h.counters()) {
          if (c.name() == "estop_latched") latched = static_cast<int>(c.value());
          if (c.name() == "enabled") enabled = static_cast<int>(c.value());
        }
        if (latched >= 0 && enabled >= 0 && confirms(latched == 1, enabled == 1)) {
          adapter_ok_ = true;
          log().info("confirmed by robot_adapter '{}'", h.instance());
        } else if (cfg_.action == "enable" && latched == 1) {
          throw std::runtime_error("enable refused by robot_adapter '" + h.instance() +
                                   "': its e-stop is latched");
        }
      }
    }
    if (!status_ && !health_) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const int64_t now = mono_now_ns();
    // An engage is repeated until confirmed (idempotent); a reset or an enable never is: repeating
    // it could clear an e-stop someone engaged meanwhile, or arm motion after it. Late readers get
    // the message from the writer's history (transient local) while this tool runs.
    if (!confirmed_ && engage && now >= next_resend_) {
      out_->write(msg_);
      next_resend_ = now + 200'000'000;
    }
    if (cfg_.confirm.empty() && now > deadline_) {  // sent, and available to late joiners meanwhile
      return cfg_.hold ? StepResult::running : StepResult::done;
    }
    if (!confirmed_ && now > deadline_) {
      throw std::runtime_error(fmt::format("not confirmed within {:g} s by: {}{}", cfg_.wait_s,
                                           filter_ok_ ? "" : "safety_filter ",
                                           adapter_ok_ ? "" : "robot_adapter"));
    }
    return StepResult::running;
  }
  void deactivate(Context&) { out_->flush(std::chrono::milliseconds(500)); }

 private:
  Config cfg_;
  std::unique_ptr<dds::Writer<msg::EStop>> out_;
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> status_;
  std::unique_ptr<dds::Reader<msg::Health>> health_;
  msg::EStop msg_;
  int64_t deadline_ = 0, next_resend_ = 0, sent_wall_ns_ = 0;
  bool sent_ = false;
  bool filter_ok_ = true, adapter_ok_ = true;    // false while that confirmation is still needed
  bool filter_up_ = false, adapter_up_ = false;  // heard from (before a reset / an enable is sent)
  bool confirmed_ = false;
};

}  // namespace mimic::safety_filter

int main(int argc, char** argv) {
  return mimic::run<mimic::safety_filter::SafetyEstopNode>(argc, argv);
}
