#include "mimic/latency/ddsperf.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "mimic/core/clock.hpp"
#include "mimic/core/exec_path.hpp"
#include "mimic/core/log.hpp"

extern char** environ;

namespace mimic::latency {

using nlohmann::json;

std::optional<DdsperfStats> parse_ddsperf(const std::string& text, int size) {
  struct Window {
    double p50, p90, p99, max, mean;
    long cnt;
  };
  std::vector<Window> w;
  std::istringstream in(text);
  std::string line;
  const std::string key = " size " + std::to_string(size) + " mean ";
  while (std::getline(in, line)) {
    if (line.find(key) == std::string::npos) continue;
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    Window x{NAN, NAN, NAN, NAN, NAN, 0};
    for (size_t i = 0; i + 1 < tok.size(); ++i) {
      const double v = std::atof(tok[i + 1].c_str());  // "26.390us" -> 26.39
      if (tok[i] == "50%")
        x.p50 = v;
      else if (tok[i] == "90%")
        x.p90 = v;
      else if (tok[i] == "99%")
        x.p99 = v;
      else if (tok[i] == "max")
        x.max = v;
      else if (tok[i] == "mean")
        x.mean = v;
      else if (tok[i] == "cnt")
        x.cnt = std::atol(tok[i + 1].c_str());
    }
    if (std::isfinite(x.p50) && x.cnt > 0) w.push_back(x);
  }
  if (w.empty()) return std::nullopt;
  const size_t lo = w.size() > 1 ? 1 : 0;
  auto med = [&](double Window::*f) {
    std::vector<double> v;
    for (size_t i = lo; i < w.size(); ++i) v.push_back(2 * (w[i].*f));
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
  };
  DdsperfStats s;
  double mx = 0;
  for (size_t i = lo; i < w.size(); ++i) {
    s.roundtrips += w[i].cnt;
    mx = std::max(mx, 2 * w[i].max);
  }
  s.windows = w.size() - lo;
  s.rtt_p50_us = med(&Window::p50);
  s.rtt_p90_us = med(&Window::p90);
  s.rtt_p99_us = med(&Window::p99);
  s.rtt_max_us = mx;
  s.rtt_mean_us = med(&Window::mean);
  return s;
}

json to_json(const DdsperfStats& s) {
  return {{"windows", s.windows},
          {"roundtrips", s.roundtrips},
          {"rtt_us",
           {{"p50", s.rtt_p50_us},
            {"p90", s.rtt_p90_us},
            {"p99", s.rtt_p99_us},
            {"max", s.rtt_max_us},
            {"mean", s.rtt_mean_us}}}};
}

std::vector<std::string> ddsperf_ping_args(const std::string& exe_path, const DdsperfPing& p) {
  std::vector<std::string> args{
      exe_path, "-i", std::to_string(p.domain_id), "-D", std::to_string(p.duration_s), "ping"};
  if (p.rate_hz > 0) args.push_back(std::to_string(p.rate_hz) + "Hz");
  args.insert(args.end(), {"size", std::to_string(p.size)});
  return args;
}

std::string no_roundtrip_note(const std::string& output) {
  std::string tail = output.size() > 300 ? output.substr(output.size() - 300) : output;
  for (char& ch : tail)
    if (ch == '\n') ch = ' ';
  return "ddsperf measured no round trip (is `ddsperf pong` running on the peer, same domain and "
         "config?): " +
         tail;
}

void DdsperfRun::start(const DdsperfPing& p) {
  ping_ = p;
  result_ = {
      {"enabled", true}, {"size", p.size}, {"rate_hz", p.rate_hz}, {"domain_id", p.domain_id}};
  const auto exe = find_on_path(p.exe);
  if (!exe) {
    note("ddsperf not found ('" + p.exe +
         "'; Debian package cyclonedds-tools): no raw DDS baseline in this run");
    return;
  }
  result_["exe"] = *exe;
  char xml_path[] = "/tmp/mimic_latency_ddsperf_XXXXXX";
  const int xfd = mkstemp(xml_path);
  char log_path[] = "/tmp/mimic_latency_ddsperf_log_XXXXXX";
  const int lfd = mkstemp(log_path);
  if (xfd < 0 || lfd < 0) {
    note(std::string("cannot create temporary files: ") + std::strerror(errno));
    if (xfd >= 0) close(xfd), unlink(xml_path);
    if (lfd >= 0) close(lfd), unlink(log_path);
    return;
  }
  const std::string& xml = p.cyclone_xml;
  if (write(xfd, xml.data(), xml.size()) != static_cast<ssize_t>(xml.size()))
    log().warn("ddsperf: short write");
  close(xfd);
  xml_path_ = xml_path;
  log_path_ = log_path;
  std::vector<std::string> args = ddsperf_ping_args(*exe, p);
  std::string cmd;
  for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + a;
  result_["command"] = cmd;
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, "CYCLONEDDS_URI=", 15) != 0) env.emplace_back(*e);
  env.push_back("CYCLONEDDS_URI=file://" + xml_path_);
  std::vector<char*> av, ev;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  for (auto& e : env) ev.push_back(e.data());
  ev.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, lfd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, lfd, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  const int rc = posix_spawn(&pid_, exe->c_str(), &fa, nullptr, av.data(), ev.data());
  posix_spawn_file_actions_destroy(&fa);
  close(lfd);
  if (rc != 0) {
    pid_ = -1;
    note(std::string("cannot start ddsperf: ") + std::strerror(rc));
    return;
  }
  start_mono_ = mono_now_ns();
  log().info("ddsperf baseline: {}", cmd);
}

json DdsperfRun::finish() {
  if (pid_ > 0) {
    const int64_t deadline = start_mono_ + seconds_to_ns((ping_.duration_s + 10));
    int st = 0;
    bool done = false;
    while (mono_now_ns() < deadline) {
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        done = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!done) {
      note("ddsperf did not stop in time: killed");
      stop();
    } else {
      pid_ = -1;
      result_["exit_code"] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    std::ifstream f(log_path_);
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    const auto stats = parse_ddsperf(text, ping_.size);
    if (!stats) {
      note(no_roundtrip_note(text));
    } else {
      result_.update(to_json(*stats));
      result_["ran"] = true;
    }
  }
  cleanup_files();
  if (!result_.contains("ran")) result_["ran"] = false;
  return result_;
}

void DdsperfRun::stop() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int st = 0;
    for (int i = 0; i < 100 && waitpid(pid_, &st, WNOHANG) != pid_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (waitpid(pid_, &st, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &st, 0);
    }
    pid_ = -1;
  }
  cleanup_files();
}

void DdsperfRun::note(const std::string& s) {
  log().warn("{}", s);
  result_["note"] = s;
}

void DdsperfRun::cleanup_files() {
  if (!xml_path_.empty()) unlink(xml_path_.c_str());
  if (!log_path_.empty()) unlink(log_path_.c_str());
  xml_path_.clear();
  log_path_.clear();
}

}  // namespace mimic::latency
