// Fast DDS 2.9 backend of the facade.
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <set>

#include "mimic/core/backend.hpp"

namespace mimic::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

std::string prefix_hex(const frtps::GuidPrefix_t& p) { return hex(p.value, 12); }

std::array<uint8_t, 16> guid_bytes(const frtps::GUID_t& g) {
  std::array<uint8_t, 16> out{};
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

uint64_t writer_id_of(const fdds::SampleInfo& info) {
  return hash_bytes(info.publication_handle.value, sizeof(info.publication_handle.value));
}

// Owns the DomainParticipant; shared by the participant and every endpoint it created.
class FastCore : public fdds::DomainParticipantListener {
 public:
  ~FastCore() override {
    if (participant_ != nullptr) {
      participant_->set_listener(nullptr);
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  void on_participant_discovery(fdds::DomainParticipant*,
                                frtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string key = prefix_hex(info.info.m_guid.guidPrefix);
    if (info.status == frtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.status == frtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
      const auto& ud = info.info.m_userData;
      participants_[key] = {info.info.m_participantName.to_string(),
                            std::string(ud.begin(), ud.end())};
    } else {
      participants_.erase(key);
      for (auto it = endpoints_.begin(); it != endpoints_.end();) {
        it = it->second.participant_key == key ? endpoints_.erase(it) : std::next(it);
      }
    }
  }
  void on_publisher_discovery(fdds::DomainParticipant*,
                              frtps::WriterDiscoveryInfo&& info) override {
    endpoint_event(info.info.guid(), info.info.topicName().to_string(),
                   info.info.typeName().to_string(), true,
                   info.status == frtps::WriterDiscoveryInfo::REMOVED_WRITER);
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               frtps::ReaderDiscoveryInfo&& info) override {
    endpoint_event(info.info.guid(), info.info.topicName().to_string(),
                   info.info.typeName().to_string(), false,
                   info.status == frtps::ReaderDiscoveryInfo::REMOVED_READER);
  }

  fdds::Topic* topic(const TypeSupport& ts, const std::string& name) {
    std::lock_guard<std::mutex> lock(entities_mutex_);
    if (registered_.insert(ts.name).second) {
      fdds::TypeSupport type(ts.make_fast_type());
      if (type.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        throw StartError(std::string("cannot register type ") + ts.name);
      }
    }
    if (auto it = topics_.find(name); it != topics_.end()) {
      if (it->second->get_type_name() != ts.name) {
        throw StartError("topic '" + name + "' is already used with type " +
                         it->second->get_type_name());
      }
      return it->second;
    }
    fdds::Topic* t = participant_->create_topic(name, ts.name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw StartError("cannot create topic '" + name + "'");
    topics_[name] = t;
    return t;
  }

  std::vector<DiscoveredParticipant> participants() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<DiscoveredParticipant> out;
    for (const auto& [k, n] : participants_) out.push_back({k, n.first, n.second});
    return out;
  }
  std::vector<DiscoveredEndpoint> endpoints() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<DiscoveredEndpoint> out;
    for (const auto& [k, e] : endpoints_) out.push_back(e);
    return out;
  }

  fdds::DomainParticipant* participant_ = nullptr;
  std::atomic<uint64_t> malformed_{0};  // all readers of this participant
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;

 private:
  void endpoint_event(const frtps::GUID_t& guid, std::string topic, std::string type, bool writer,
                      bool removed) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string key = prefix_hex(guid.guidPrefix) + hex(guid.entityId.value, 4);
    if (removed) {
      endpoints_.erase(key);
    } else {
      endpoints_[key] = DiscoveredEndpoint{std::move(topic), std::move(type), writer,
                                           prefix_hex(guid.guidPrefix)};
    }
  }
  mutable std::mutex mutex_;
  std::map<std::string, std::pair<std::string, std::string>> participants_;  // name, user data
  std::map<std::string, DiscoveredEndpoint> endpoints_;
  std::mutex entities_mutex_;
  std::set<std::string> registered_;
  std::map<std::string, fdds::Topic*> topics_;
};

void apply_qos(const Qos& q, fdds::ReliabilityQosPolicy& rel, fdds::DurabilityQosPolicy& dur,
               fdds::HistoryQosPolicy& hist) {
  rel.kind = q.reliability == Qos::Reliability::reliable ? fdds::RELIABLE_RELIABILITY_QOS
                                                         : fdds::BEST_EFFORT_RELIABILITY_QOS;
  dur.kind = q.durability == Qos::Durability::transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                              : fdds::VOLATILE_DURABILITY_QOS;
  hist.kind = fdds::KEEP_LAST_HISTORY_QOS;
  hist.depth = q.depth;
}

class FastWriter final : public detail::WriterImpl {
 public:
  FastWriter(std::shared_ptr<FastCore> core, fdds::DataWriter* w) : core_(std::move(core)), w_(w) {}
  ~FastWriter() override { core_->publisher_->delete_datawriter(w_); }
  bool write(const void* sample) override { return w_->write(const_cast<void*>(sample)); }
  bool wait_for_acks(int64_t timeout_ns) override {
    return w_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<double>(timeout_ns) / 1e9)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  size_t matched() const override {
    fdds::PublicationMatchedStatus st;
    w_->get_publication_matched_status(st);
    return static_cast<size_t>(st.current_count);
  }
  std::array<uint8_t, 16> guid() const override { return guid_bytes(w_->guid()); }

 private:
  std::shared_ptr<FastCore> core_;
  fdds::DataWriter* w_;
};

class FastReader final : public detail::ReaderImpl, public fdds::DataReaderListener {
 public:
  FastReader(std::shared_ptr<FastCore> core, std::shared_ptr<detail::Signal> signal)
      : core_(std::move(core)), signal_(std::move(signal)) {}
  ~FastReader() override {
    if (r_ != nullptr) {
      r_->set_listener(nullptr);
      core_->subscriber_->delete_datareader(r_);
    }
  }
  void on_data_available(fdds::DataReader*) override { signal_->notify(); }

  // The registered type (CheckedPubSubType) records failed deserialisations on this thread: they
  // are counted, and a sample whose deserialisation failed is skipped should take return it.
  bool take_one(void* sample, uint64_t& writer_id) override {
    fdds::SampleInfo info;
    FastDecodeFailures& failed = fast_decode_failures();
    while (true) {
      const uint64_t before = failed.count;
      failed.last_sample = nullptr;
      const bool took = r_->take_next_sample(sample, &info) ==
                        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
      if (failed.count != before) {
        malformed_ += failed.count - before;
        core_->malformed_ += failed.count - before;
      }
      if (!took) return false;
      if (info.valid_data && failed.last_sample != sample) {
        writer_id = writer_id_of(info);
        return true;
      }
    }
  }
  uint64_t malformed() const override { return malformed_.load(); }
  bool has_data() override { return r_->get_unread_count() > 0; }
  size_t matched() const override {
    fdds::SubscriptionMatchedStatus st;
    r_->get_subscription_matched_status(st);
    return static_cast<size_t>(st.current_count);
  }
  std::array<uint8_t, 16> guid() const override { return guid_bytes(r_->guid()); }
  fdds::DataReader* r_ = nullptr;

 private:
  std::shared_ptr<FastCore> core_;
  std::shared_ptr<detail::Signal> signal_;
  std::atomic<uint64_t> malformed_{0};
};

class FastBackend final : public Participant::Backend {
 public:
  explicit FastBackend(std::shared_ptr<FastCore> core) : core_(std::move(core)) {}

  std::unique_ptr<detail::WriterImpl> make_writer(const TypeSupport& ts, const std::string& topic,
                                                  const Qos& qos) override {
    fdds::Topic* t = core_->topic(ts, topic);
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    apply_qos(qos, wq.reliability(), wq.durability(), wq.history());
    if (qos.lifespan_s > 0) wq.lifespan().duration = eprosima::fastrtps::Duration_t(qos.lifespan_s);
    wq.endpoint().history_memory_policy = frtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    wq.data_sharing().off();
    // Synchronous publication keeps latency low; large samples are fragmented by the transport.
    wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
    fdds::DataWriter* w = core_->publisher_->create_datawriter(t, wq, nullptr);
    if (w == nullptr) throw StartError("fast: cannot create writer on '" + topic + "'");
    return std::make_unique<FastWriter>(core_, w);
  }

  std::unique_ptr<detail::ReaderImpl> make_reader(const TypeSupport& ts, const std::string& topic,
                                                  const Qos& qos,
                                                  std::shared_ptr<detail::Signal> signal) override {
    fdds::Topic* t = core_->topic(ts, topic);
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    apply_qos(qos, rq.reliability(), rq.durability(), rq.history());
    if (qos.lifespan_s > 0) rq.lifespan().duration = eprosima::fastrtps::Duration_t(qos.lifespan_s);
    rq.endpoint().history_memory_policy = frtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    rq.data_sharing().off();
    auto reader = std::make_unique<FastReader>(core_, std::move(signal));
    reader->r_ = core_->subscriber_->create_datareader(t, rq, reader.get(),
                                                       fdds::StatusMask::data_available());
    if (reader->r_ == nullptr) throw StartError("fast: cannot create reader on '" + topic + "'");
    return reader;
  }

  std::vector<DiscoveredParticipant> participants() const override { return core_->participants(); }
  std::vector<DiscoveredEndpoint> endpoints() const override { return core_->endpoints(); }
  uint64_t malformed() const override { return core_->malformed_.load(); }
  std::array<uint8_t, 16> guid() const override { return guid_bytes(core_->participant_->guid()); }

 private:
  std::shared_ptr<FastCore> core_;
};

Expected<frtps::Locator_t> udp_locator(const std::string& host_port, uint16_t default_port) {
  std::string host = host_port;
  uint16_t port = default_port;
  if (auto colon = host_port.rfind(':'); colon != std::string::npos) {
    host = host_port.substr(0, colon);
    try {
      port = static_cast<uint16_t>(std::stoi(host_port.substr(colon + 1)));
    } catch (const std::exception&) {
      return fail("bad port in '" + host_port + "'");
    }
  }
  frtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  auto addr = interface_address(host);
  if (!addr) {
    // a host name: resolve it
    auto ips = eprosima::fastrtps::rtps::IPLocator::resolveNameDNS(host);
    if (ips.first.empty()) return fail("cannot resolve peer '" + host + "'");
    addr = *ips.first.begin();
  }
  eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, *addr);
  loc.port = port;
  return loc;
}

}  // namespace

Expected<std::unique_ptr<Participant::Backend>> make_fast_backend(
    const DdsConfig& cfg, const std::string& name, const security::IdentityFiles* security) {
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name(name);
  if (cfg.ros2_graph && security == nullptr) {
    const std::string ud = kRos2UserData;
    pq.user_data().setValue(std::vector<frtps::octet>(ud.begin(), ud.end()));
  }
  if (security != nullptr) {
    // the builtin plugins of Fast DDS 2.9 (docs/security.md)
    auto& props = pq.properties().properties();
    const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
    const std::string access = "dds.sec.access.builtin.Access-Permissions.";
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back(auth + "identity_ca", file_uri(security->identity_ca));
    props.emplace_back(auth + "identity_certificate", file_uri(security->certificate));
    props.emplace_back(auth + "identity_crl", file_uri(security->crl));
    props.emplace_back(auth + "private_key", file_uri(security->private_key));
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back(access + "permissions_ca", file_uri(security->permissions_ca));
    props.emplace_back(access + "governance", file_uri(security->governance));
    props.emplace_back(access + "permissions", file_uri(security->permissions));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  auto& builtin = pq.wire_protocol().builtin;

  const auto buffer = static_cast<uint32_t>(effective_socket_buffer(cfg.socket_buffer_bytes));
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->sendBufferSize = buffer;
  udp->receiveBufferSize = buffer;
  udp->maxMessageSize = static_cast<uint32_t>(cfg.max_message_bytes);
  for (const auto& itf : cfg.interfaces) {
    auto addr = interface_address(itf);
    if (!addr) return fail(addr.error().message);
    udp->interfaceWhiteList.push_back(*addr);
  }
  // A discovery server on this host reaches its clients through loopback (Fast DDS sends to a
  // local address over 127.0.0.1): without loopback in the white list the clients next to the
  // server are never discovered (seen across two namespaces; the peers mode is not affected).
  if (!cfg.discovery_server.empty() && !udp->interfaceWhiteList.empty() &&
      std::find(udp->interfaceWhiteList.begin(), udp->interfaceWhiteList.end(), "127.0.0.1") ==
          udp->interfaceWhiteList.end()) {
    udp->interfaceWhiteList.push_back("127.0.0.1");
  }
  pq.transport().use_builtin_transports = false;
  if (cfg.shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    pq.transport().user_transports.push_back(shm);
  }
  pq.transport().user_transports.push_back(udp);
  pq.transport().send_socket_buffer_size = buffer;
  pq.transport().listen_socket_buffer_size = buffer;

  // liveliness of participants: announce three times per lease
  builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(cfg.lease_duration_s);
  builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(cfg.lease_duration_s / 3);
  if (!cfg.discovery_server.empty()) {
    auto loc = udp_locator(cfg.discovery_server, 11811);
    if (!loc) return fail(loc.error().message);
    // Fast DDS 2.9 aborts (an assertion in its output traffic manager) when a server outside
    // loopback is to be reached through a loopback-only white list: refuse that here
    const bool loopback_only =
        !cfg.interfaces.empty() &&
        std::all_of(udp->interfaceWhiteList.begin(), udp->interfaceWhiteList.end(),
                    [](const std::string& a) { return a.rfind("127.", 0) == 0; });
    if (loopback_only && !eprosima::fastrtps::rtps::IPLocator::isLocal(*loc)) {
      return fail(
          "dds.discovery_server " + cfg.discovery_server +
          " is not on loopback but dds.interfaces only allow loopback: add this host's address "
          "on the server's network to dds.interfaces");
    }
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    server.metatrafficUnicastLocatorList.push_back(*loc);
    builtin.discovery_config.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  } else {
    for (const auto& peer : cfg.peers) {
      for (int i = 0; i < cfg.max_participants_per_peer; ++i) {
        auto loc =
            udp_locator(peer, static_cast<uint16_t>(metatraffic_unicast_port(cfg.domain_id, i)));
        if (!loc) return fail(loc.error().message);
        builtin.initialPeersList.push_back(*loc);
      }
    }
  }
  if (!cfg.multicast) {
    // An explicit unicast metatraffic locator (port 0 = the well-known port of this participant)
    // keeps Fast DDS from adding its default multicast locators.
    frtps::Locator_t any;
    any.kind = LOCATOR_KIND_UDPv4;
    any.port = 0;
    builtin.metatrafficUnicastLocatorList.push_back(any);
    pq.wire_protocol().default_unicast_locator_list.push_back(any);
  }

  auto core = std::make_shared<FastCore>();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  core->participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(cfg.domain_id), pq,
                                                   core.get(), fdds::StatusMask::none());
  if (core->participant_ == nullptr)
    return fail(security != nullptr
                    ? "cannot create participant: the DDS-Security plugins refused the files "
                      "(they passed mimic's checks; Fast DDS logs no reason)"
                    : "cannot create participant (see transport settings)");
  core->publisher_ = core->participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  core->subscriber_ = core->participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core->publisher_ == nullptr || core->subscriber_ == nullptr) {
    return fail("cannot create publisher/subscriber");
  }
  return std::unique_ptr<Participant::Backend>(new FastBackend(std::move(core)));
}

}  // namespace mimic::dds
