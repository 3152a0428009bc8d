// mimic_interop_peer: echoes every mimic message type through the facade, for the wire tests.
// Protocol (shared with the C program c_echo.c): read "interop/<Type>/ping", write the sample
// unchanged (header included) to "interop/<Type>/pong"; QoS command; print "ready" when all
// endpoints exist. Usage: mimic_interop_peer --domain N --vendor fast|cyclone [--timeout S]
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "mimic/core/dds.hpp"
#include "mimic/msg/introspect.hpp"

namespace {

std::mutex g_mutex;
std::condition_variable g_cv;
bool g_pending = false;
volatile std::sig_atomic_t g_stop = 0;

template <class T>
std::function<size_t()> make_echo(mimic::dds::Participant& p) {
  const std::string shortname =
      std::string(mimic::msg::TypeName<T>::value).substr(std::strlen("mimic::msg::"));
  std::shared_ptr<mimic::dds::Reader<T>> in =
      p.reader<T>("interop/" + shortname + "/ping", mimic::dds::Qos::command());
  std::shared_ptr<mimic::dds::Writer<T>> out =
      p.writer<T>("interop/" + shortname + "/pong", mimic::dds::Qos::command());
  in->on_data([] {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_pending = true;
    g_cv.notify_one();
  });
  return [in, out] {
    size_t n = 0;
    T sample;
    while (in->take_next(sample)) {
      out->write_verbatim(sample);
      ++n;
    }
    return n;
  };
}

template <class... Ts>
std::vector<std::function<size_t()>> make_all(mimic::dds::Participant& p,
                                              mimic::msg::TypeList<Ts...>) {
  return {make_echo<Ts>(p)...};
}

}  // namespace

int main(int argc, char** argv) {
  mimic::dds::DdsConfig cfg;
  double timeout_s = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--domain") == 0)
      cfg.domain_id = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--vendor") == 0)
      cfg.vendor = argv[i + 1];
    else if (std::strcmp(argv[i], "--timeout") == 0)
      timeout_s = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s --domain N --vendor fast|cyclone [--timeout S]\n", argv[0]);
      return 2;
    }
  }
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  std::signal(SIGINT, [](int) { g_stop = 1; });
  auto participant = mimic::dds::Participant::create(cfg, "mimic_interop_peer");
  if (!participant) {
    std::fprintf(stderr, "peer: %s\n", participant.error().message.c_str());
    return 3;
  }
  auto echoes = make_all(**participant, mimic::msg::AllMessages{});
  std::printf("ready\n");
  std::fflush(stdout);
  size_t echoed = 0;
  const int64_t until = mimic::mono_now_ns() + static_cast<int64_t>(timeout_s * 1e9);
  while (g_stop == 0 && mimic::mono_now_ns() < until) {
    {
      std::unique_lock<std::mutex> lock(g_mutex);
      g_cv.wait_for(lock, std::chrono::milliseconds(50), [] { return g_pending; });
      g_pending = false;
    }
    for (auto& e : echoes) echoed += e();
  }
  std::fprintf(stderr, "peer: echoed %zu\n", echoed);
  return 0;
}
