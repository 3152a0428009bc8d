#pragma once
// When gamepad states go out, and the loop the node runs. No DDS: states go to a sink (the node's
// sink writes operator/gamepad; tests may give their own writer).
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "mimic/gamepad_gateway/mapping.hpp"
#include "mimic/gamepad_gateway/sdl_gamepads.hpp"

namespace mimic::gamepad_gateway {

struct ScheduleOptions {
  int64_t period_ns = 16'666'667;  // periodic message per pad (rate_hz)
  double change_threshold = 0.02;  // stick/trigger movement that counts as a change
};

// Per pad: a message every period, and at once when its input changed (input_changed()).
class PublishSchedule {
 public:
  explicit PublishSchedule(ScheduleOptions o) : opt_(o) {}
  // True when s should be published now; then s is remembered as the last published state.
  bool due(const PadState& s, int64_t now_mono_ns);
  void forget(uint32_t pad_id) { last_.erase(pad_id); }

 private:
  struct Last {
    PadState state;
    int64_t at_ns = 0;
  };
  ScheduleOptions opt_;
  std::unordered_map<uint32_t, Last> last_;
};

class GamepadGateway {
 public:
  using Sink = std::function<void(const PadState&)>;
  GamepadGateway(SdlGamepads& pads, ScheduleOptions o, Sink sink)
      : pads_(pads), schedule_(o), sink_(std::move(sink)) {}

  // One cycle: polls SDL, publishes connected = false once for every pad that went away, and
  // each connected pad's state when the schedule says so.
  void step(int64_t now_mono_ns, int64_t now_wall_ns);
  // Publishes connected = false (neutral inputs) for every connected pad: the safe state a
  // reader (deadman) sees when the gateway stops.
  void release_all(int64_t now_wall_ns);
  uint64_t published() const { return published_; }

 private:
  void emit(const PadState& s);
  SdlGamepads& pads_;
  PublishSchedule schedule_;
  Sink sink_;
  std::vector<PadState> removed_;
  uint64_t published_ = 0;
};

}  // namespace mimic::gamepad_gateway
