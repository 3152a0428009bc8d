#pragma once
// A bound, non-blocking IPv4 UDP socket.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "mimic/core/expected.hpp"

namespace mimic::headset_gateway {

// Parses a dotted IPv4 address into network byte order; nullopt if it is not one.
std::optional<uint32_t> parse_ipv4(const std::string& s);

class UdpReceiver {
 public:
  // Binds address:port (port 0 = an ephemeral port, see port()).
  static Expected<UdpReceiver> bind(const std::string& address, uint16_t port);
  UdpReceiver(UdpReceiver&& o) noexcept;
  UdpReceiver& operator=(UdpReceiver&& o) noexcept;
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;
  ~UdpReceiver();

  uint16_t port() const { return port_; }
  // Waits up to timeout_ms for a datagram; true when one is ready.
  bool wait(int timeout_ms) const;

  struct Datagram {
    size_t size = 0;         // the datagram's real size (may exceed the buffer: then truncated)
    uint32_t source_be = 0;  // sender IPv4, network byte order
  };
  // Takes one datagram without blocking; nullopt when none is queued.
  std::optional<Datagram> receive(std::span<uint8_t> buffer) const;

 private:
  UdpReceiver(int fd, uint16_t port) : fd_(fd), port_(port) {}
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace mimic::headset_gateway
