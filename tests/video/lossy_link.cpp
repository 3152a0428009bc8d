// lossy_link: a point-to-point IPv4 link between two network namespaces made of two TUN devices
// and this forwarder, which drops packets at random. netns_loss.sh uses it where iptables (the
// `-m statistic --mode random` rule of the issue) is not installed.
//
//   lossy_link --ns-a A --dev-a mvid_a --ns-b B --dev-b mvid_b --loss-ab 0.05 [--loss-ba 0]
//              [--unit datagram|packet] [--seed N] [--max-seconds S]
//
// --unit datagram (default) decides once per IP datagram: every fragment of a datagram shares
// its fate, which is what an iptables INPUT rule sees (the kernel reassembles fragments before
// the INPUT hook). --unit packet drops each IP packet (fragment) independently, like loss on a
// radio link. The devices live as long as this process (non-persistent TUN): killing it removes
// them. Prints "ready" when both exist, and a JSON line of counters on exit (SIGINT/SIGTERM or
// --max-seconds).
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <tuple>

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int open_tun_in(const std::string& ns, const std::string& dev) {
  const std::string path = "/run/netns/" + ns;
  const int nsfd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (nsfd < 0) {
    std::fprintf(stderr, "lossy_link: cannot open %s: %s\n", path.c_str(), std::strerror(errno));
    return -1;
  }
  if (setns(nsfd, CLONE_NEWNET) != 0) {
    std::fprintf(stderr, "lossy_link: setns %s: %s\n", ns.c_str(), std::strerror(errno));
    close(nsfd);
    return -1;
  }
  close(nsfd);
  const int fd = open("/dev/net/tun", O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    std::fprintf(stderr, "lossy_link: /dev/net/tun: %s\n", std::strerror(errno));
    return -1;
  }
  ifreq ifr{};
  ifr.ifr_flags = IFF_TUN | IFF_NO_PI;
  std::strncpy(ifr.ifr_name, dev.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, TUNSETIFF, &ifr) != 0) {
    std::fprintf(stderr, "lossy_link: TUNSETIFF %s in %s: %s\n", dev.c_str(), ns.c_str(),
                 std::strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}

struct Direction {
  double loss = 0;
  uint64_t packets = 0, dropped = 0, datagrams = 0, datagrams_dropped = 0;
  // datagram mode: fate of fragmented datagrams, by (src, dst, protocol, id)
  std::map<std::tuple<uint32_t, uint32_t, uint8_t, uint16_t>, std::pair<bool, int64_t>> fate;
};

int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// True when the packet is to be dropped.
bool decide(Direction& d, const uint8_t* p, ssize_t n, bool per_datagram, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ++d.packets;
  bool frag = false, first = true;
  std::tuple<uint32_t, uint32_t, uint8_t, uint16_t> key{};
  if (n >= 20 && (p[0] >> 4) == 4) {
    const uint16_t flags_off = static_cast<uint16_t>((p[6] << 8) | p[7]);
    const bool more = (flags_off & 0x2000) != 0;
    const uint16_t offset = flags_off & 0x1fff;
    frag = more || offset != 0;
    uint32_t src, dst;
    std::memcpy(&src, p + 12, 4);
    std::memcpy(&dst, p + 16, 4);
    key = {src, dst, p[9], static_cast<uint16_t>((p[4] << 8) | p[5])};
    first = offset == 0;
  }
  bool drop;
  if (per_datagram && frag) {
    auto it = d.fate.find(key);
    if (it == d.fate.end()) {
      drop = u(rng) < d.loss;
      d.fate[key] = {drop, now_ms()};
      ++d.datagrams;
      d.datagrams_dropped += drop ? 1 : 0;
    } else {
      drop = it->second.first;
    }
    if (d.fate.size() > 4096) {  // forget datagrams older than 2 s
      const int64_t t = now_ms();
      for (auto i = d.fate.begin(); i != d.fate.end();)
        i = t - i->second.second > 2000 ? d.fate.erase(i) : std::next(i);
    }
  } else {
    drop = u(rng) < d.loss;
    if (first || !per_datagram) {
      ++d.datagrams;
      d.datagrams_dropped += drop ? 1 : 0;
    }
  }
  d.dropped += drop ? 1 : 0;
  return drop;
}

void print_dir(const char* name, const Direction& d, bool comma) {
  std::printf(
      "\"%s\":{\"loss\":%g,\"packets\":%llu,\"dropped\":%llu,\"datagrams\":%llu,\"datagrams_"
      "dropped\":%llu}%s",
      name, d.loss, static_cast<unsigned long long>(d.packets),
      static_cast<unsigned long long>(d.dropped), static_cast<unsigned long long>(d.datagrams),
      static_cast<unsigned long long>(d.datagrams_dropped), comma ? "," : "");
}

}  // namespace

int main(int argc, char** argv) {
  std::string ns_a, ns_b, dev_a = "mvid_a", dev_b = "mvid_b", unit = "datagram";
  Direction ab, ba;
  uint64_t seed =
      static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  double max_seconds = 3600;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--ns-a")
      ns_a = v;
    else if (k == "--ns-b")
      ns_b = v;
    else if (k == "--dev-a")
      dev_a = v;
    else if (k == "--dev-b")
      dev_b = v;
    else if (k == "--loss-ab")
      ab.loss = std::atof(v.c_str());
    else if (k == "--loss-ba")
      ba.loss = std::atof(v.c_str());
    else if (k == "--unit")
      unit = v;
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--max-seconds")
      max_seconds = std::atof(v.c_str());
    else {
      std::fprintf(stderr, "lossy_link: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (ns_a.empty() || ns_b.empty() || (unit != "datagram" && unit != "packet") ||
      !(ab.loss >= 0 && ab.loss <= 1) || !(ba.loss >= 0 && ba.loss <= 1) || !(max_seconds > 0)) {
    std::fprintf(
        stderr,
        "usage: lossy_link --ns-a A --ns-b B [--dev-a D] [--dev-b D] [--loss-ab P] [--loss-ba P] "
        "[--unit datagram|packet] [--seed N] [--max-seconds S]\n");
    return 2;
  }
  const int fa = open_tun_in(ns_a, dev_a);
  if (fa < 0) return 3;
  const int fb = open_tun_in(ns_b, dev_b);
  if (fb < 0) return 3;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::printf("ready\n");
  std::fflush(stdout);

  std::mt19937_64 rng(seed);
  const bool per_datagram = unit == "datagram";
  const int64_t end = now_ms() + static_cast<int64_t>(max_seconds * 1000);
  static uint8_t buf[65536];
  while (g_stop == 0 && now_ms() < end) {
    pollfd p[2] = {{fa, POLLIN, 0}, {fb, POLLIN, 0}};
    if (poll(p, 2, 200) <= 0) continue;
    for (int k = 0; k < 2; ++k) {
      if ((p[k].revents & POLLIN) == 0) continue;
      const ssize_t n = read(p[k].fd, buf, sizeof buf);
      if (n <= 0) continue;
      Direction& d = k == 0 ? ab : ba;
      if (decide(d, buf, n, per_datagram, rng)) continue;
      const ssize_t w = write(k == 0 ? fb : fa, buf, static_cast<size_t>(n));
      (void)w;
    }
  }
  std::printf("{\"unit\":\"%s\",", unit.c_str());
  print_dir("a_to_b", ab, true);
  print_dir("b_to_a", ba, false);
  std::printf("}\n");
  close(fa);
  close(fb);
  return 0;
}
