#pragma once
// Child processes for integration tests: spawn, wait for a line on stdout, signal, reap.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/clock.hpp"

extern char** environ;

namespace mimic::test {

class Process {
 public:
  // Starts argv[0] with argv; extra_env entries ("K=V") are added to the environment.
  // With merge_stderr, the child's stderr goes to the same pipe as its stdout.
  // Unless the caller sets MIMIC_STATE_DIR, every child of one test process shares a state
  // directory of its own (state_dir(): the persisted e-stop latch), so tests never see each
  // other's latches, nor the user's.
  Process(const std::vector<std::string>& argv, std::vector<std::string> extra_env = {},
          bool merge_stderr = false) {
    bool has_state = false;
    for (const auto& x : extra_env) has_state = has_state || x.rfind("MIMIC_STATE_DIR=", 0) == 0;
    if (!has_state) extra_env.push_back("MIMIC_STATE_DIR=" + state_dir());
    int out[2];
    if (pipe(out) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    if (merge_stderr) posix_spawn_file_actions_adddup2(&fa, out[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    std::vector<std::string> env;
    for (char** e = environ; *e != nullptr; ++e) {
      bool overridden = false;
      for (const auto& x : extra_env) {
        const auto k = x.substr(0, x.find('=') + 1);
        if (std::strncmp(*e, k.c_str(), k.size()) == 0) overridden = true;
      }
      if (!overridden) env.emplace_back(*e);
    }
    env.insert(env.end(), extra_env.begin(), extra_env.end());
    std::vector<char*> cargv, cenv;
    for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
    cargv.push_back(nullptr);
    for (const auto& a : env) cenv.push_back(const_cast<char*>(a.c_str()));
    cenv.push_back(nullptr);
    if (posix_spawn(&pid_, cargv[0], &fa, nullptr, cargv.data(), cenv.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(out[1]);
    out_fd_ = out[0];
    fcntl(out_fd_, F_SETFL, O_NONBLOCK);
  }
  // A child still running is asked to stop (SIGTERM, so it can release /dev/shm and unregister
  // from DDS), and killed only if it has not exited after 3 s.
  ~Process() {
    if (pid_ > 0 && !exit_code_) {
      kill(pid_, SIGTERM);
      if (!wait(std::chrono::milliseconds(3000))) {
        kill(pid_, SIGKILL);
        int st = 0;
        waitpid(pid_, &st, 0);
      }
    }
    if (out_fd_ >= 0) close(out_fd_);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // The state directory children of this test process get by default.
  static std::string state_dir() {
    const char* t = std::getenv("TMPDIR");
    return std::string(t != nullptr && *t != '\0' ? t : "/tmp") + "/mimic-test-state-" +
           std::to_string(getpid());
  }

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

  // Reads stdout until a line containing `needle` appears; false on timeout or EOF.
  bool wait_for_line(const std::string& needle, std::chrono::milliseconds timeout) {
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (true) {
      if (output_.find(needle) != std::string::npos) return true;
      const int64_t left_ms = (deadline - mono_now_ns()) / 1'000'000;
      if (left_ms <= 0) return false;
      pollfd p{out_fd_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left_ms)) <= 0) continue;
      char buf[4096];
      const ssize_t n = read(out_fd_, buf, sizeof buf);
      if (n == 0) return output_.find(needle) != std::string::npos;
      if (n > 0) output_.append(buf, static_cast<size_t>(n));
    }
  }
  // Everything read from stdout so far (call drain() to read the rest).
  const std::string& output() const { return output_; }
  void drain() {
    char buf[4096];
    ssize_t n;
    while ((n = read(out_fd_, buf, sizeof buf)) > 0) output_.append(buf, static_cast<size_t>(n));
  }

  void signal(int sig) {
    if (pid_ > 0) kill(pid_, sig);
  }
  // Waits for exit; returns the exit code (128+signal if killed), nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    if (exit_code_) return exit_code_;
    const int64_t deadline = mono_now_ns() + timeout.count() * 1'000'000LL;
    while (true) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        exit_code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        drain();
        return exit_code_;
      }
      if (mono_now_ns() > deadline) return std::nullopt;
      usleep(2000);
      drain();
    }
  }

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string output_;
  std::optional<int> exit_code_;
};

// The default state directory goes when the test process ends.
struct StateDirCleanup {
  ~StateDirCleanup() {
    std::error_code ec;
    std::filesystem::remove_all(Process::state_dir(), ec);
  }
};
inline StateDirCleanup state_dir_cleanup;

}  // namespace mimic::test
