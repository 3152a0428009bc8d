#pragma once
// A tool the console runs for the operator (mimic_record for a recording, `mimic calibrate` for a
// calibration session): started with posix_spawn, its stdout+stderr read line by line without
// blocking, stopped with SIGINT (the tools finish their file on it), SIGKILL if it lingers.
#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::console {

class Child {
 public:
  Child() = default;
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  Expected<void> start(const std::vector<std::string>& argv);
  // New complete output lines since the last call (at most max_lines kept between calls).
  std::vector<std::string> poll(size_t max_lines = 200);
  bool running();
  std::optional<int> exit_code() const { return exit_code_; }  // once it has ended
  // SIGINT; SIGKILL after grace_s if still running (checked by poll()/running()).
  void stop(double grace_s = 5.0);
  pid_t pid() const { return pid_; }

 private:
  void reap(bool block);
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string partial_;
  std::optional<int> exit_code_;
  int64_t kill_at_mono_ = 0;
};

}  // namespace mimic::console
