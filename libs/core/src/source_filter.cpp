#include "mimic/core/source_filter.hpp"

#include <arpa/inet.h>

namespace mimic {

Expected<SourceFilter> SourceFilter::parse(const std::vector<std::string>& entries) {
  SourceFilter f;
  for (const auto& e : entries) {
    const auto slash = e.find('/');
    const std::string addr = e.substr(0, slash);
    int prefix = 32;
    if (slash != std::string::npos) {
      const std::string p = e.substr(slash + 1);
      if (p.empty() || p.size() > 2 || p.find_first_not_of("0123456789") != std::string::npos ||
          std::stoi(p) > 32)
        return fail("'" + e + "' is not an IPv4 address or a.b.c.d/prefix block (prefix 0..32)");
      prefix = std::stoi(p);
    }
    in_addr a{};
    if (inet_pton(AF_INET, addr.c_str(), &a) != 1)
      return fail("'" + e + "' is not an IPv4 address or a.b.c.d/prefix block");
    const uint32_t mask = prefix == 0 ? 0u : ~0u << (32 - prefix);
    const uint32_t mask_be = htonl(mask);
    if ((a.s_addr & ~mask_be) != 0)
      return fail("'" + e + "': host bits set below the prefix (did you mean " +
                  format_ipv4(a.s_addr & mask_be) + "/" + std::to_string(prefix) + "?)");
    f.blocks_.push_back({a.s_addr & mask_be, mask_be, prefix});
  }
  return f;
}

std::string SourceFilter::describe() const {
  if (blocks_.empty()) return "any";
  std::string s;
  for (const auto& b : blocks_)
    s += (s.empty() ? "" : ", ") + format_ipv4(b.net_be) + "/" + std::to_string(b.prefix);
  return s;
}

std::string format_ipv4(uint32_t addr_be) {
  char buf[INET_ADDRSTRLEN] = {};
  in_addr a{};
  a.s_addr = addr_be;
  inet_ntop(AF_INET, &a, buf, sizeof buf);
  return buf;
}

}  // namespace mimic
