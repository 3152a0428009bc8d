#include "mimic/core/runtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <thread>

#include "common.h"  // mimic::msg::Health (IDL-generated)
#include "mimic/core/step_driver.hpp"

namespace mimic {

bool set_log_level(const std::string& level) {
  const auto l = spdlog::level::from_str(level);
  if (l == spdlog::level::off && level != "off") return false;
  spdlog::set_level(l);
  return true;
}

namespace config {

YAML::Node parse_set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set expects key=value, got '" + assignment + "'");
  }
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + key + ": " + e.what());
  }
  if (!value || value.IsNull()) value = YAML::Node(std::string());
  // Build {a: {b: {c: value}}} from the innermost key outwards.
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node node = value;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    if (it->empty()) throw ConfigError("--set: empty key segment in '" + key + "'");
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = node;
    node = parent;
  }
  return node;
}

YAML::Node load_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError("cannot read config file '" + path + "'");
  try {
    YAML::Node n = YAML::Load(f);
    if (n.IsNull()) return YAML::Node(YAML::NodeType::Map);
    return n;
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": " + e.what());
  }
}

}  // namespace config

Context::Context() : gate_(std::make_shared<StepGate>()) {}

void Context::set_status(uint8_t status, const std::string& last_error) {
  status_ = status;
  if (!last_error.empty()) last_error_ = last_error;
}

void Context::set_counter(const std::string& name, uint64_t value) { counters_[name] = value; }

namespace {

std::atomic<bool> g_stop{false};

// Blocks SIGINT/SIGTERM in every thread (call before any thread starts) and waits for them in a
// dedicated thread, which only sets an atomic.
class SignalWatcher {
 public:
  SignalWatcher() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    thread_ = std::thread([this] {
      while (!done_.load()) {
        timespec timeout{0, 50'000'000};
        const int sig = sigtimedwait(&set_, nullptr, &timeout);
        if (sig == SIGINT || sig == SIGTERM) {
          signal_ = sig;
          g_stop.store(true);
        }
      }
    });
  }
  ~SignalWatcher() {
    done_.store(true);
    thread_.join();
  }
  int signal() const { return signal_.load(); }
  pthread_t native_handle() { return thread_.native_handle(); }

 private:
  sigset_t set_{};
  std::atomic<bool> done_{false};
  std::atomic<int> signal_{0};
  std::thread thread_;
};

// The realtime section, applied to the calling thread before the participant starts its threads
// (they inherit policy, priority and affinity), to the threads already running (`others`: the
// signal watcher) and to the process's memory.
void apply_realtime(const RealtimeConfig& r, const std::vector<pthread_t>& others) {
  if (!r.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    std::string list;
    for (int c : r.cpus) {
      CPU_SET(c, &set);
      list += (list.empty() ? "" : ",") + std::to_string(c);
    }
    int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    for (pthread_t t : others) rc = rc != 0 ? rc : pthread_setaffinity_np(t, sizeof set, &set);
    if (rc != 0) {
      throw StartError("realtime.cpus [" + list + "]: sched_setaffinity: " + std::strerror(rc) +
                       " (this machine has CPUs 0.." +
                       std::to_string(std::thread::hardware_concurrency() - 1) + ")");
    }
    log().info("CPU affinity: {}", list);
  }
  if (r.priority > 0) {
    sched_param p{};
    p.sched_priority = r.priority;
    int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    for (pthread_t t : others) rc = rc != 0 ? rc : pthread_setschedparam(t, SCHED_FIFO, &p);
    if (rc != 0) {
      throw StartError("realtime.priority " + std::to_string(r.priority) +
                       ": SCHED_FIFO not allowed: " + std::strerror(rc) +
                       " (needs CAP_SYS_NICE, or an rtprio limit >= the priority: ulimit -r; "
                       "compose: cap_add SYS_NICE, ulimits rtprio)");
    }
    log().info("scheduling: SCHED_FIFO priority {}", r.priority);
  }
  if (r.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      throw StartError(std::string("realtime.lock_memory: mlockall: ") + std::strerror(errno) +
                       " (needs CAP_IPC_LOCK or a memlock limit: ulimit -l unlimited; compose: "
                       "ulimits memlock -1)");
    }
    log().info("memory locked (mlockall)");
  }
}

std::string hostname() {
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

}  // namespace

RuntimeCore::RuntimeCore(const char* name, const char* description, const char* positional,
                         RuntimeConfig& rt)
    : name_(name), description_(description), positional_(positional), rt_(rt) {}

int RuntimeCore::run(int argc, char** argv, const Hooks& hooks) {
  SignalWatcher watcher;
  spdlog::set_pattern(std::string("[%H:%M:%S.%e] [") + name_ + "] [%^%l%$] %v");

  CLI::App app{description_, name_};
  std::vector<std::string> config_files;
  std::vector<std::string> sets;
  bool print_config = false;
  std::string log_level;
  std::string positional_value;
  app.add_option("--config,-c", config_files, "YAML config file; repeatable, later files win")
      ->check(CLI::ExistingFile)
      ->allow_extra_args(false);  // one file per --config: a positional after it stays a positional
  app.add_option("--set,-s", sets,
                 "override one key: --set dds.domain_id=3 (repeatable, applied last)")
      ->allow_extra_args(false);
  app.add_flag("--print-config", print_config,
               "print the effective configuration as YAML and exit");
  app.add_option("--log-level", log_level, "trace | debug | info | warn | error | off");
  if (positional_ != nullptr) {
    app.add_option(positional_, positional_value,
                   std::string("same as --set ") + positional_ + "=...");
  }
  app.footer(
      "Exit codes: 0 ok, 2 bad configuration or arguments, 3 start-up failed, 4 runtime fault.\n"
      "DDS vendor: --set dds.vendor=fast|cyclone, or the MIMIC_DDS environment variable.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadConfig;
  }

  try {
    for (const auto& f : config_files) hooks.apply(config::load_file(f));
    if (!positional_value.empty())
      hooks.apply(config::parse_set(std::string(positional_) + "=" + positional_value));
    for (const auto& s : sets) hooks.apply(config::parse_set(s));
    if (!log_level.empty()) hooks.apply(config::parse_set("log_level=" + log_level));
  } catch (const config::ConfigError& e) {
    std::cerr << name_ << ": bad configuration: " << e.what() << "\n";
    return kExitBadConfig;
  }
  if (print_config) {
    std::cout << hooks.dump();
    return kExitOk;
  }
  set_log_level(rt_.log_level);
  if (rt_.name.empty()) rt_.name = name_;

  Context ctx;
  ctx.stop_ = &g_stop;
  ctx.instance_ = rt_.name;
  const int64_t start_ns = mono_now_ns();
  std::unique_ptr<dds::Writer<msg::Health>> health;
  auto publish_health = [&](uint8_t state) {
    if (!health) return;
    // a step may run on a DDS delivery thread (StepDriver) and write the counters meanwhile
    std::lock_guard<std::mutex> gate(ctx.gate_->mutex());
    msg::Health h;
    h.header().source_stamp_ns(wall_now_ns());
    h.node_name(name_);
    h.instance(rt_.name);
    h.host(hostname());
    h.pid(static_cast<uint32_t>(getpid()));
    h.state(state);
    h.status(ctx.status_);
    h.last_error(ctx.last_error_);
    h.uptime_ns(mono_now_ns() - start_ns);
    auto counters = ctx.counters_;
    // samples the facade dropped because they did not deserialise (any reader of the node)
    counters["dds_malformed"] = ctx.participant_->malformed_samples();
    counters["realtime_priority"] = static_cast<uint64_t>(rt_.realtime.priority);
    for (const auto& [k, v] : counters) {
      msg::Counter c;
      c.name(k);
      c.value(v);
      h.counters().push_back(c);
    }
    health->write(h);
  };

  try {
    apply_realtime(rt_.realtime, {watcher.native_handle()});
    auto participant = dds::Participant::create(rt_.dds, rt_.name);
    if (!participant) throw StartError("DDS: " + participant.error().message);
    ctx.participant_ = *participant;
    health = ctx.participant_->writer<msg::Health>("mimic/health", dds::Qos::state_latched());
    log().info("{} starting on {} DDS, domain {}", rt_.name,
               dds::to_string(ctx.participant_->vendor()), rt_.dds.domain_id);
    hooks.configure(ctx);
    publish_health(msg::LIFECYCLE_INACTIVE);
    hooks.activate(ctx);
  } catch (const config::ConfigError& e) {
    log().error("bad configuration: {}", e.what());
    return kExitBadConfig;
  } catch (const std::exception& e) {
    log().error("start-up failed: {}", e.what());
    return kExitStartFailed;
  }

  int code = kExitOk;
  const auto health_period_ns = seconds_to_ns(rt_.health_period_s);
  int64_t next_health = mono_now_ns();
  try {
    while (!g_stop.load()) {
      if (mono_now_ns() >= next_health) {
        publish_health(msg::LIFECYCLE_ACTIVE);
        next_health += health_period_ns;
      }
      if (hooks.step(ctx) == StepResult::done) break;
    }
  } catch (const std::exception& e) {
    log().error("runtime fault: {}", e.what());
    ctx.set_status(msg::STATUS_ERROR, e.what());
    code = kExitRuntimeFault;
  }
  ctx.gate_->close();  // no step runs after this, on any thread (StepDriver)
  if (watcher.signal() != 0) log().info("signal {} received, stopping", watcher.signal());
  try {
    hooks.deactivate(ctx);
  } catch (const std::exception& e) {
    log().error("deactivate failed: {}", e.what());
    code = kExitRuntimeFault;
  }
  publish_health(msg::LIFECYCLE_FINALIZED);
  if (health) health->flush(std::chrono::milliseconds(200));  // let the last word reach its readers
  const int64_t stop_ns = mono_now_ns();
  hooks.destroy();
  health.reset();
  ctx.participant_.reset();
  log().debug("node and participant closed in {:.1f} ms",
              static_cast<double>(mono_now_ns() - stop_ns) / 1e6);
  return code;
}

}  // namespace mimic
