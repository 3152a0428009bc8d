#include "mimic/console/child.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "mimic/core/clock.hpp"

extern char** environ;

namespace mimic::console {

Child::~Child() {
  if (pid_ > 0 && !exit_code_) {
    kill(pid_, SIGINT);
    for (int i = 0; i < 150 && !exit_code_; ++i) {  // 3 s: a recorder completes its file
      reap(false);
      if (!exit_code_) usleep(20000);
    }
    if (!exit_code_) {
      kill(pid_, SIGKILL);
      reap(true);
    }
  }
  if (fd_ >= 0) close(fd_);
}

Expected<void> Child::start(const std::vector<std::string>& argv) {
  if (argv.empty()) return fail("no command");
  if (pid_ > 0 && !exit_code_) return fail("already running");
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  partial_.clear();
  exit_code_.reset();
  kill_at_mono_ = 0;
  int p[2];
  if (pipe2(p, O_CLOEXEC) != 0) return fail(std::string("pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, p[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, p[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  // nothing else of the console's (its listening socket, its clients' sockets) goes to the tool
  posix_spawn_file_actions_addclosefrom_np(&fa, 3);
  // the tool starts with no signal blocked and SIGINT / SIGTERM at their defaults (the console's
  // runtime blocks them for its signal thread)
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, deflt;
  sigemptyset(&none);
  sigemptyset(&deflt);
  sigaddset(&deflt, SIGINT);
  sigaddset(&deflt, SIGTERM);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &deflt);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close(p[1]);
  if (rc != 0) {
    close(p[0]);
    return fail("cannot start " + argv[0] + ": " + std::strerror(rc));
  }
  fcntl(p[0], F_SETFL, fcntl(p[0], F_GETFL) | O_NONBLOCK);
  fd_ = p[0];
  pid_ = pid;
  return {};
}

std::vector<std::string> Child::poll(size_t max_lines) {
  std::vector<std::string> lines;
  if (fd_ >= 0) {
    char buf[4096];
    for (;;) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      partial_.append(buf, static_cast<size_t>(n));
      size_t nl;
      while ((nl = partial_.find('\n')) != std::string::npos) {
        lines.push_back(partial_.substr(0, nl));
        partial_.erase(0, nl + 1);
        if (lines.size() > max_lines) lines.erase(lines.begin());
      }
      if (partial_.size() > 64 * 1024) partial_.clear();  // a line without end: not kept
    }
  }
  reap(false);
  return lines;
}

bool Child::running() {
  reap(false);
  return pid_ > 0 && !exit_code_;
}

void Child::stop(double grace_s) {
  if (pid_ <= 0 || exit_code_) return;
  kill(pid_, SIGINT);
  kill_at_mono_ = mono_now_ns() + static_cast<int64_t>(grace_s * 1e9);
}

void Child::reap(bool block) {
  if (pid_ <= 0 || exit_code_) return;
  if (kill_at_mono_ != 0 && mono_now_ns() > kill_at_mono_) kill(pid_, SIGKILL);
  int st = 0;
  const pid_t r = waitpid(pid_, &st, block ? 0 : WNOHANG);
  if (r == pid_) exit_code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

}  // namespace mimic::console
