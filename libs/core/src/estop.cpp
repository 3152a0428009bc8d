#include "mimic/core/estop.hpp"

#include "mimic/core/clock.hpp"
#include "mimic/core/log.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace mimic {

void EStopLatch::restore(bool latched, std::string source, std::string reason) {
  latched_ = latched;
  enabled_ = false;
  source_ = std::move(source);
  reason_ = std::move(reason);
}

EStopLatch::Change EStopLatch::on_event(const EStopEvent& e) {
  if (e.engage) {
    ++engages_;
    source_ = std::string(e.source);
    reason_ = std::string(e.reason);
    enabled_ = false;
    if (latched_) return Change::none;
    latched_ = true;
    return Change::engaged;
  }
  if (!e.reset && !e.enable) return Change::none;
  if (e.publish_stamp_ns <= 0 || e.publish_stamp_ns < start_wall_ns_) {
    ++history_;
    return Change::history_ignored;
  }
  Change c = Change::none;
  if (e.reset && latched_) {
    latched_ = false;
    ++resets_;
    c = Change::reset;
  }
  if (e.enable) {
    if (latched_) {
      ++refused_;
      return Change::enable_refused;
    }
    if (!enabled_) {
      enabled_ = true;
      ++enables_;
      c = Change::enabled;
    }
  }
  return c;
}

const char* EStopLatch::change_name(Change c) {
  switch (c) {
    case Change::none: return "none";
    case Change::engaged: return "engaged";
    case Change::reset: return "reset";
    case Change::enabled: return "enabled";
    case Change::enable_refused: return "enable_refused";
    case Change::history_ignored: return "history_ignored";
  }
  return "?";
}

namespace {

std::string errno_text() { return std::strerror(errno); }

Expected<void> fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return fail(path + ": " + errno_text());
  const int r = ::fsync(fd);
  const std::string err = r != 0 ? errno_text() : "";
  ::close(fd);
  if (r != 0) return fail(path + ": fsync: " + err);
  return {};
}

}  // namespace

std::string EStopStore::resolve_dir(const std::string& state_dir) {
  if (!state_dir.empty()) return state_dir;
  if (const char* d = std::getenv("MIMIC_STATE_DIR"); d != nullptr && *d != '\0') return d;
  if (const char* x = std::getenv("XDG_STATE_HOME"); x != nullptr && *x != '\0')
    return std::string(x) + "/mimic";
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0')
    return std::string(h) + "/.local/state/mimic";
  return "/var/lib/mimic";
}

Expected<EStopStore> EStopStore::open(const std::string& state_dir, const std::string& file_stem) {
  EStopStore s;
  s.dir_ = resolve_dir(state_dir);
  std::string stem = file_stem;
  for (char& c : stem) {
    if (c == '/') c = '_';
  }
  s.path_ = s.dir_ + "/" + stem + ".estop.yaml";
  std::error_code ec;
  std::filesystem::create_directories(s.dir_, ec);
  if (ec) return fail("state_dir " + s.dir_ + ": cannot create it: " + ec.message());
  if (::access(s.dir_.c_str(), W_OK) != 0)
    return fail("state_dir " + s.dir_ + ": not writable: " + errno_text());
  return s;
}

Expected<EStopStore::State> EStopStore::load() const {
  State st;
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return st;
  try {
    const YAML::Node n = YAML::LoadFile(path_);
    if (!n.IsMap() || !n["latched"]) return fail(path_ + ": no 'latched' key");
    st.latched = n["latched"].as<bool>();
    if (n["source"]) st.source = n["source"].as<std::string>();
    if (n["reason"]) st.reason = n["reason"].as<std::string>();
    if (n["since_wall_ns"]) st.since_wall_ns = n["since_wall_ns"].as<int64_t>();
  } catch (const std::exception& e) {
    return fail(path_ + ": " + e.what());
  }
  return st;
}

EStopStore::State EStopStore::load_fail_safe(std::string* error) const {
  auto st = load();
  if (st) return *st;
  if (error != nullptr) *error = st.error().message;
  State s;
  s.latched = true;
  s.source = "state file";
  s.reason = "unreadable e-stop state: " + st.error().message;
  return s;
}

Expected<void> EStopStore::save(const EStopLatch& l) const {
  State s;
  s.latched = l.latched();
  s.source = l.source();
  s.reason = l.reason();
  s.since_wall_ns = wall_now_ns();
  return save(s);
}

bool EStopStore::persist(const EStopLatch& l) const {
  if (auto r = save(l); !r) {
    log().error("e-stop state NOT persisted: {} (a restart would forget it)", r.error().message);
    return false;
  }
  return true;
}

Expected<void> EStopStore::save(const State& s) const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "latched" << YAML::Value << s.latched;
  out << YAML::Key << "source" << YAML::Value << YAML::DoubleQuoted << s.source;
  out << YAML::Key << "reason" << YAML::Value << YAML::DoubleQuoted << s.reason;
  out << YAML::Key << "since_wall_ns" << YAML::Value << s.since_wall_ns;
  out << YAML::EndMap;
  const std::string text =
      std::string("# mimic e-stop latch (written on every change; docs/safety.md)\n") +
      out.c_str() + "\n";
  const std::string tmp = path_ + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(tmp + ": " + errno_text());
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string err = errno_text();
      ::close(fd);
      return fail(tmp + ": write: " + err);
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0) {
    const std::string err = errno_text();
    ::close(fd);
    return fail(tmp + ": fsync: " + err);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path_.c_str()) != 0) return fail(path_ + ": rename: " + errno_text());
  return fsync_path(dir_, O_RDONLY | O_DIRECTORY);
}

}  // namespace mimic
