#pragma once
// The interface each DDS vendor implements behind the facade.
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/dds.hpp"
#include "mimic/core/type_support_def.hpp"
#include "mimic/security/identity.hpp"

namespace mimic::dds {

class Participant::Backend {
 public:
  virtual ~Backend() = default;
  virtual std::unique_ptr<detail::WriterImpl> make_writer(const TypeSupport& ts,
                                                          const std::string& topic,
                                                          const Qos& qos) = 0;
  virtual std::unique_ptr<detail::ReaderImpl> make_reader(
      const TypeSupport& ts, const std::string& topic, const Qos& qos,
      std::shared_ptr<detail::Signal> signal) = 0;
  virtual std::vector<DiscoveredParticipant> participants() const = 0;
  virtual std::vector<DiscoveredEndpoint> endpoints() const = 0;
  virtual uint64_t malformed() const = 0;            // sum over every reader ever created
  virtual std::array<uint8_t, 16> guid() const = 0;  // the participant's GUID (entity id 0x1c1)
};

// The participant's USER_DATA with dds.ros2_graph on: what ROS 2 participants carry.
constexpr const char* kRos2UserData = "enclave=/;";

// `security`: the checked DDS-Security files (absolute paths), or null when dds.security is off.
Expected<std::unique_ptr<Participant::Backend>> make_fast_backend(
    const DdsConfig& cfg, const std::string& name, const security::IdentityFiles* security);
Expected<std::unique_ptr<Participant::Backend>> make_cyclone_backend(
    const DdsConfig& cfg, const std::string& name, const security::IdentityFiles* security);
// "file://<absolute path>": the URI form both vendors' security plugins accept
inline std::string file_uri(const std::string& path) { return "file://" + path; }

// Network helpers shared by both backends.
// Resolves an interface name ("lo", "eth0") or an IPv4 address to an IPv4 address string.
Expected<std::string> interface_address(const std::string& name_or_address);
// RTPS well-known ports (DDSI-RTPS 2.x, section 9.6.1.1): PB=7400, DG=250, PG=2, d1=10, d3=11.
inline int metatraffic_unicast_port(int domain, int participant_index) {
  return 7400 + 250 * domain + 10 + 2 * participant_index;
}
std::string hex(const uint8_t* data, size_t n);
// The socket buffer size the kernel will grant (net.core.rmem_max / wmem_max, the smaller), and a
// warning in the log when the configured size is above it.
int effective_socket_buffer(int requested);
uint64_t hash_bytes(const uint8_t* data, size_t n);

}  // namespace mimic::dds
