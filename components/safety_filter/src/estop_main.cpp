// safety_estop: engages or resets the latching e-stop (safety/estop) and waits until the safety
// filter confirms it on safety/status (docs/safety.md, "E-stop").
//   safety_estop                          engage, wait for the confirmation, exit 0
//   safety_estop --set action=reset       reset
//   safety_estop --set hold=true          engage and keep the latched message alive until Ctrl-C
// Exit codes: 0 confirmed, 2 bad configuration, 3 start-up failed, 4 not confirmed within wait_s.
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::safety_filter {

struct EstopToolConfig {
  std::string action = "engage";
  std::string source = "safety_estop";
  std::string reason;
  double wait_s = 5.0;
  bool hold = false;
  template <class V>
  void visit(V& v) {
    v("action", action, "engage | reset", config::OneOf{{"engage", "reset"}});
    v("source", source, "EStop.source: who engages or resets");
    v("reason", reason, "EStop.reason (free text)");
    v("wait_s", wait_s, "give up (exit 4) if no safety filter confirms within this time", config::Range{0.1, 600});
    v("hold", hold, "engage: keep running (the latched message stays available to late joiners) until stopped");
  }
};

class EstopTool {
 public:
  static constexpr const char* kName = "safety_estop";
  static constexpr const char* kDescription =
      "safety_estop: engages (default) or resets the latching e-stop on safety/estop and waits for the safety "
      "filter's confirmation on safety/status.";
  using Config = EstopToolConfig;

  void configure(const Config& cfg, Context& ctx) {
    cfg_ = cfg;
    out_ = ctx.participant().writer<msg::EStop>("safety/estop", dds::Qos::event_latched());
    status_ = ctx.participant().reader<msg::SafetyStatus>("safety/status", dds::Qos::state_latched());
  }
  void activate(Context&) {
    const bool engage = cfg_.action == "engage";
    msg_.header().source_stamp_ns(wall_now_ns());
    msg_.engage(engage);
    msg_.reset(!engage);
    msg_.source(cfg_.source);
    msg_.reason(cfg_.reason);
    out_->write(msg_);
    deadline_ = mono_now_ns() + static_cast<int64_t>(cfg_.wait_s * 1e9);
    next_resend_ = mono_now_ns() + 200'000'000;
    log().info("{} sent on safety/estop; waiting for the safety filter", cfg_.action);
  }
  StepResult step(Context& ctx) {
    const bool engage = cfg_.action == "engage";
    if (confirmed_) {
      if (!cfg_.hold) return StepResult::kDone;
      status_->wait(std::chrono::milliseconds(100));
      status_->take_all();
      return StepResult::kContinue;
    }
    if (status_->wait(std::chrono::milliseconds(50))) {
      for (const auto& s : status_->take_all()) {
        if (s.estop_latched() == engage) {
          confirmed_ = true;
          log().info("confirmed by the safety filter for {}: {}", s.robot(), s.reason());
          ctx.set_status(msg::STATUS_OK);
        }
      }
    }
    const int64_t now = mono_now_ns();
    // An engage is repeated until confirmed (idempotent); a reset never is: repeating it could clear an
    // e-stop someone engaged meanwhile. Late readers get the reset from the latched (transient
    // local) sample while this tool runs.
    if (!confirmed_ && engage && now >= next_resend_) {
      out_->write(msg_);
      next_resend_ = now + 200'000'000;
    }
    if (!confirmed_ && now > deadline_) {
      throw std::runtime_error("no safety filter confirmed the " + cfg_.action + " within " +
                               std::to_string(cfg_.wait_s) + " s");
    }
    return StepResult::kContinue;
  }
  void deactivate(Context&) { out_->flush(std::chrono::milliseconds(500)); }

 private:
  Config cfg_;
  std::unique_ptr<dds::Writer<msg::EStop>> out_;
  std::unique_ptr<dds::Reader<msg::SafetyStatus>> status_;
  msg::EStop msg_;
  int64_t deadline_ = 0, next_resend_ = 0;
  bool confirmed_ = false;
};

}  // namespace mimic::safety_filter

int main(int argc, char** argv) { return mimic::run<mimic::safety_filter::EstopTool>(argc, argv); }
