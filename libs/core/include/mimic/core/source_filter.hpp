#pragma once
// Which senders a plain-UDP input accepts (the MVN stream, headset poses): a list of IPv4
// addresses and CIDR blocks ("127.0.0.0/8", "192.168.10.20"), checked for every datagram before it
// is decoded. One implementation for every UDP input (docs/security.md, "Plain-UDP inputs").
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic {

class SourceFilter {
 public:
  // An empty list accepts every sender. Fails naming the entry that is not an address or block.
  static Expected<SourceFilter> parse(const std::vector<std::string>& entries);
  // addr_be: the sender's IPv4 address in network byte order (sockaddr_in::sin_addr.s_addr).
  bool allows(uint32_t addr_be) const {
    if (blocks_.empty()) return true;
    for (const auto& b : blocks_)
      if ((addr_be & b.mask_be) == b.net_be) return true;
    return false;
  }
  bool accepts_any() const { return blocks_.empty(); }
  std::string describe() const;  // "127.0.0.0/8, 192.168.10.20/32" or "any"

 private:
  struct Block {
    uint32_t net_be, mask_be;
    int prefix;
  };
  std::vector<Block> blocks_;
};

std::string format_ipv4(uint32_t addr_be);

}  // namespace mimic
