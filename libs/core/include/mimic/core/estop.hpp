#pragma once
// The e-stop contract every process that can move the robot obeys (safety_filter, robot_adapter;
// docs/safety.md, "E-stop"). No DDS here: the node feeds it what arrives on safety/estop.
//
//   engage   latches (from any source, at any time, also replayed from a writer's history) and
//            disables; counted and remembered with its source.
//   reset    clears the latch; it does NOT re-enable (ISO 13850: resetting an e-stop must not by
//            itself restart the machine).
//   enable   arms motion; refused while latched.
// A process starts disabled (HOLD until an operator's enable). Resets and enables published before
// this process started (the transient-local history a restarted process is handed) are ignored,
// so nothing old clears a latch or arms a restarted robot; engages from the history are honoured.
// The latch survives a restart through EStopStore: a state file written atomically (temp file,
// fsync, rename, fsync of the directory) on every change, read at start.
#include <cstdint>
#include <string>
#include <string_view>

#include "mimic/core/expected.hpp"

namespace mimic {

struct EStopEvent {
  bool engage = false;
  bool reset = false;
  bool enable = false;
  std::string_view source;
  std::string_view reason;
  int64_t publish_stamp_ns = 0;  // wall clock, set by the writer's facade
};

class EStopLatch {
 public:
  enum class Change : uint8_t {
    none,             // nothing changed (a repeated engage, a reset while not latched, ...)
    engaged,          // the latch closed
    reset,            // the latch opened (still disabled)
    enabled,          // motion armed
    enable_refused,   // enable while latched
    history_ignored,  // a reset / enable published before this process started (or unstamped)
  };
  // start_wall_ns: this process's start (wall clock); older resets/enables are history.
  explicit EStopLatch(int64_t start_wall_ns = 0) : start_wall_ns_(start_wall_ns) {}
  // Moves the start (e.g. configure -> activate); the latch, its source and the counters stay.
  void set_start_wall(int64_t start_wall_ns) { start_wall_ns_ = start_wall_ns; }

  // The persisted state at start: latched (disabled) or not (still disabled: needs an enable).
  void restore(bool latched, std::string source, std::string reason);
  // For a message with several flags: engage wins; reset then enable otherwise. Returns the
  // last change made.
  Change on_event(const EStopEvent& e);

  bool latched() const { return latched_; }
  bool enabled() const { return enabled_; }
  const std::string& source() const { return source_; }
  const std::string& reason() const { return reason_; }
  uint64_t engages() const { return engages_; }  // engage messages (every one)
  uint64_t resets() const { return resets_; }    // resets that opened the latch
  uint64_t enables() const { return enables_; }  // enables that armed motion
  uint64_t refused() const { return refused_; }  // enables refused (latched)
  uint64_t history() const { return history_; }  // resets/enables ignored as history
  static const char* change_name(Change c);

 private:
  int64_t start_wall_ns_;
  bool latched_ = false, enabled_ = false;
  std::string source_, reason_;
  uint64_t engages_ = 0, resets_ = 0, enables_ = 0, refused_ = 0, history_ = 0;
};

// Where the latch is kept: <dir>/<file_stem>.estop.yaml, dir = the configured state_dir, else
// $MIMIC_STATE_DIR, else $XDG_STATE_HOME/mimic, else $HOME/.local/state/mimic.
class EStopStore {
 public:
  struct State {
    bool latched = false;
    std::string source, reason;
    int64_t since_wall_ns = 0;
  };
  // Creates the directory if needed and checks it is writable (a store that cannot persist is a
  // start-up error, not a silent in-memory latch).
  static Expected<EStopStore> open(const std::string& state_dir, const std::string& file_stem);
  static std::string resolve_dir(const std::string& state_dir);

  const std::string& path() const { return path_; }
  // The persisted state; a missing file is "never latched"; an unreadable or corrupt one is an
  // error (the caller starts latched: fail safe).
  Expected<State> load() const;
  Expected<void> save(const State& s) const;
  // What a process restores at start: load(), or latched if the file cannot be read (fail safe;
  // *error says why).
  State load_fail_safe(std::string* error) const;
  // Persists the latch as it is now.
  Expected<void> save(const EStopLatch& l) const;
  // save(l), and on failure the error line every process logs ("e-stop state NOT persisted: ...");
  // false then (the caller reports it in its health).
  bool persist(const EStopLatch& l) const;

 private:
  std::string dir_, path_;
};

}  // namespace mimic
