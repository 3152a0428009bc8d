#pragma once
// A small IPv4 UDP socket for the MVN stream: bind + batched non-blocking receive (recvmmsg) with
// kernel receive stamps (SO_TIMESTAMPNS, CLOCK_REALTIME), and send. Used by the gateway and by
// mimic_replay (stream, record, capture replay).
#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::mvn_gateway {

// Parses "a.b.c.d" + port; fails on anything else (names are not resolved).
Expected<sockaddr_in> ipv4_endpoint(const std::string& address, int port);
std::string to_string(const sockaddr_in& a);

// Datagrams received by one receive_batch() call.
struct ReceiveBatch {
  static constexpr size_t kMax = 16;
  static constexpr size_t kBufferBytes = 65536;  // > the largest UDP payload: never truncated
  ReceiveBatch() : storage(kMax * kBufferBytes) {}
  size_t count = 0;
  std::vector<uint8_t> storage;
  std::array<size_t, kMax> size{};
  std::array<int64_t, kMax> stamp_ns{};  // kernel receive time, wall clock (0 if unavailable)
  std::array<bool, kMax> truncated{};
  std::array<uint32_t, kMax> source_be{};  // sender IPv4 address, network byte order
  const uint8_t* data(size_t i) const { return storage.data() + i * kBufferBytes; }
  uint8_t* data(size_t i) { return storage.data() + i * kBufferBytes; }
};

class UdpSocket {
 public:
  // A socket bound to address:port (port 0: an ephemeral port, see port()). receive_buffer_bytes
  // sets SO_RCVBUF (the kernel caps it at net.core.rmem_max; see receive_buffer_bytes()).
  static Expected<UdpSocket> bind(const std::string& address, int port, int receive_buffer_bytes);
  // An unbound socket for sending.
  static Expected<UdpSocket> sender(int send_buffer_bytes = 1 << 20);

  UdpSocket(UdpSocket&& o) noexcept;
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  int fd() const { return fd_; }
  uint16_t port() const;             // local port
  int receive_buffer_bytes() const;  // effective SO_RCVBUF as the kernel reports it
  // Waits until a datagram is readable or timeout_ms passes; false on timeout (or EINTR).
  bool wait_readable(int timeout_ms) const;
  // Receives up to ReceiveBatch::kMax queued datagrams without blocking; returns how many.
  size_t receive_batch(ReceiveBatch& batch);
  // Sends one datagram; false (errno kept) when the kernel refused it.
  bool send_to(const sockaddr_in& to, const uint8_t* data, size_t size);

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace mimic::mvn_gateway
