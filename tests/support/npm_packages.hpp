#pragma once
// The tests that check mimic against npm packages (Foxglove's libraries): a shell command's
// output, and `npm ci` of a pinned package-lock.json into a build directory.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace mimic::test {

// Runs cmd through the shell; its stdout, and its exit code in `code` (-1: not run / killed).
inline std::string run_capture(const std::string& cmd, int& code) {
  std::string out;
  FILE* f = popen(cmd.c_str(), "r");
  if (f == nullptr) {
    code = -1;
    return out;
  }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const int st = pclose(f);
  code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

// `npm ci` in `modules` (which holds the package.json and package-lock.json CMake copied there):
// installs exactly the locked versions, again whenever the lock changes, under a file lock (ctest
// -j runs several tests that need them at once). Empty on success, else npm's log.
inline std::string npm_ci(const std::string& modules, const std::string& npm) {
  const std::string lock = slurp(modules + "/package-lock.json");
  if (lock.empty()) return modules + "/package-lock.json missing (configure copies it)";
  const int fd = open((modules + "/.install.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0 || flock(fd, LOCK_EX) != 0) {
    if (fd >= 0) close(fd);
    return "cannot lock " + modules + "/.install.lock";
  }
  std::string error;
  if (slurp(modules + "/installed-package-lock.json") != lock) {
    int code = 0;
    const std::string log =
        run_capture("cd '" + modules + "' && '" + npm + "' ci --no-audit --no-fund 2>&1", code);
    if (code != 0)
      error = "npm ci of the pinned packages in " + modules + " failed:\n" + log;
    else
      std::ofstream(modules + "/installed-package-lock.json") << lock;
  }
  close(fd);
  return error;
}

}  // namespace mimic::test
