#include "mimic/mvn_gateway/udp.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace mimic::mvn_gateway {

Expected<sockaddr_in> ipv4_endpoint(const std::string& address, int port) {
  if (port < 0 || port > 65535)
    return fail("port " + std::to_string(port) + " is outside 0..65535");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    return fail("'" + address + "' is not an IPv4 address (a.b.c.d)");
  }
  return a;
}

std::string to_string(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

Expected<UdpSocket> UdpSocket::bind(const std::string& address, int port,
                                    int receive_buffer_bytes) {
  auto ep = ipv4_endpoint(address, port);
  if (!ep) return fail(ep.error().message);
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(std::string("socket: ") + std::strerror(errno));
  UdpSocket s(fd);
  if (receive_buffer_bytes > 0) {
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
  }
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&*ep), sizeof *ep) != 0) {
    return fail("cannot bind UDP " + to_string(*ep) + ": " + std::strerror(errno));
  }
  return s;
}

Expected<UdpSocket> UdpSocket::sender(int send_buffer_bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(std::string("socket: ") + std::strerror(errno));
  if (send_buffer_bytes > 0)
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &send_buffer_bytes, sizeof send_buffer_bytes);
  return UdpSocket(fd);
}

UdpSocket::UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}
UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

uint16_t UdpSocket::port() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return ntohs(a.sin_port);
}

int UdpSocket::receive_buffer_bytes() const {
  int v = 0;
  socklen_t len = sizeof v;
  ::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &v, &len);
  return v;
}

bool UdpSocket::wait_readable(int timeout_ms) const {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) > 0 && (p.revents & POLLIN) != 0;
}

size_t UdpSocket::receive_batch(ReceiveBatch& b) {
  constexpr size_t kCtl = CMSG_SPACE(sizeof(timespec));
  std::array<mmsghdr, ReceiveBatch::kMax> msgs{};
  std::array<iovec, ReceiveBatch::kMax> iov{};
  alignas(cmsghdr) std::array<std::array<uint8_t, kCtl>, ReceiveBatch::kMax> ctl{};
  std::array<sockaddr_in, ReceiveBatch::kMax> from{};
  for (size_t i = 0; i < ReceiveBatch::kMax; ++i) {
    msgs[i].msg_hdr.msg_name = &from[i];
    msgs[i].msg_hdr.msg_namelen = sizeof from[i];
    iov[i].iov_base = b.data(i);
    iov[i].iov_len = ReceiveBatch::kBufferBytes;
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = ctl[i].data();
    msgs[i].msg_hdr.msg_controllen = kCtl;
  }
  const int n = ::recvmmsg(fd_, msgs.data(), ReceiveBatch::kMax, MSG_DONTWAIT, nullptr);
  b.count = n > 0 ? static_cast<size_t>(n) : 0;
  for (size_t i = 0; i < b.count; ++i) {
    b.size[i] = msgs[i].msg_len;
    b.truncated[i] = (msgs[i].msg_hdr.msg_flags & MSG_TRUNC) != 0;
    b.source_be[i] = from[i].sin_addr.s_addr;
    b.stamp_ns[i] = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msgs[i].msg_hdr); c != nullptr;
         c = CMSG_NXTHDR(&msgs[i].msg_hdr, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        b.stamp_ns[i] = static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
      }
    }
  }
  return b.count;
}

bool UdpSocket::send_to(const sockaddr_in& to, const uint8_t* data, size_t size) {
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  return n == static_cast<ssize_t>(size);
}

}  // namespace mimic::mvn_gateway
