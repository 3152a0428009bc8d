#pragma once
// Finding an executable the way a shell does (posix_spawn does not search PATH): used where mimic
// starts or checks for an external program (ddsperf for `mimic latency`, Xvfb / xwd in tests).
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>

namespace mimic {

// A regular file this process may execute.
inline bool is_executable_file(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

// `name` itself if it contains a '/', else the first PATH entry holding it (PATH unset:
// /usr/local/bin:/usr/bin:/bin); nullopt if there is none.
inline std::optional<std::string> find_on_path(const std::string& name) {
  if (name.empty()) return std::nullopt;
  if (name.find('/') != std::string::npos)
    return is_executable_file(name) ? std::optional<std::string>(name) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && is_executable_file(dir + "/" + name)) return dir + "/" + name;
  return std::nullopt;
}

}  // namespace mimic
