// mimic_interop_peer: echoes every mimic message type and every ROS 2 type through the facade, for
// the wire tests. Protocol (shared with the C program c_echo.c; topics.hpp): read "<base>/ping",
// write the sample unchanged (header included) to "<base>/pong"; QoS command; print "ready" when
// all endpoints exist. Usage: mimic_interop_peer --domain N --vendor fast|cyclone [--timeout S]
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
#include "topics.hpp"

namespace {

std::mutex g_mutex;
std::condition_variable g_cv;
bool g_pending = false;
volatile std::sig_atomic_t g_stop = 0;

template <class T>
std::function<size_t()> make_echo(mimic::dds::Participant& p, std::string ping = {},
                                  std::string pong = {}) {
  const std::string base = mimic::interop::topic_base<T>();
  if (ping.empty()) ping = base + "/ping";
  if (pong.empty()) pong = base + "/pong";
  std::shared_ptr<mimic::dds::Reader<T>> in = p.reader<T>(ping, mimic::dds::Qos::command());
  std::shared_ptr<mimic::dds::Writer<T>> out = p.writer<T>(pong, mimic::dds::Qos::command());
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
void make_all(mimic::dds::Participant& p, mimic::msg::TypeList<Ts...>,
              std::vector<std::function<size_t()>>& out) {
  (out.push_back(make_echo<Ts>(p)), ...);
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
  std::vector<std::function<size_t()>> echoes;
  make_all(**participant, mimic::msg::EveryMessage{}, echoes);
  echoes.push_back(make_echo<sensor_msgs::msg::dds_::JointState_>(
      **participant, mimic::interop::kJointStates, mimic::interop::kJointStatesEcho));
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
