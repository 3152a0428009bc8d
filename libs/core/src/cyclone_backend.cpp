// Cyclone DDS 0.10 backend of the facade.
//
// Cyclone's C API has no notion of fastddsgen's C++ classes, so mimic registers its own
// ddsi_sertype whose serdata is just the CDR bytes (encapsulation header included) produced and
// consumed by Fast CDR through TypeSupport. Writing hands Cyclone a RawSample (pointer + size of
// already serialised bytes); reading uses dds_takecdr and deserialises the serdata's bytes. The
// wire format is plain XCDR1, identical to what Fast DDS and Cyclone's own idlc-generated code
// send.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>

#include <arpa/inet.h>

#include <atomic>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <sstream>

#include "mimic/core/backend.hpp"
#include "mimic/core/xml_escape.hpp"

namespace mimic::dds {
namespace {

struct RawSample {
  const uint8_t* data;
  size_t size;
};

struct MimicSertype {
  ddsi_sertype base;  // must be first
  const TypeSupport* ts;
};

struct MimicSerdata {
  ddsi_serdata base;           // must be first
  std::vector<uint8_t> bytes;  // padded with zeros to a multiple of 4
  uint32_t size = 0;           // serialised size, encapsulation header included
};

const MimicSertype* as_type(const ddsi_sertype* t) {
  return reinterpret_cast<const MimicSertype*>(t);
}
MimicSerdata* as_data(ddsi_serdata* d) { return reinterpret_cast<MimicSerdata*>(d); }
const MimicSerdata* as_data(const ddsi_serdata* d) {
  return reinterpret_cast<const MimicSerdata*>(d);
}

extern const ddsi_serdata_ops kSerdataOps;

MimicSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind, size_t size) {
  auto* d = new MimicSerdata();
  ddsi_serdata_init(&d->base, type, kind);
  d->base.hash = type->serdata_basehash;
  d->size = static_cast<uint32_t>(size);
  d->bytes.assign((size + 3) & ~size_t{3}, 0);
  return d;
}

// --- serdata ops -------------------------------------------------------------------------------
bool sd_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }  // keyless topics
uint32_t sd_get_size(const ddsi_serdata* d) { return as_data(d)->size; }

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag,
                          size_t size) {
  MimicSerdata* d = new_serdata(type, kind, size);
  // The fragment chain covers [0, size); fragments may overlap: copy only what is new.
  uint32_t done = 0;
  for (; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 <= done || frag->min > done) continue;
    const unsigned char* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
    const uint32_t end = std::min<uint32_t>(frag->maxp1, static_cast<uint32_t>(size));
    std::memcpy(d->bytes.data() + done, payload + (done - frag->min), end - done);
    done = end;
  }
  return &d->base;
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind,
                              ddsrt_msg_iovlen_t niov, const ddsrt_iovec_t* iov, size_t size) {
  MimicSerdata* d = new_serdata(type, kind, size);
  size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const size_t n = std::min<size_t>(iov[i].iov_len, size - off);
    std::memcpy(d->bytes.data() + off, iov[i].iov_base, n);
    off += n;
  }
  return &d->base;
}

ddsi_serdata* key_only(const ddsi_sertype* type) {
  // Keyless: a key-only sample is just the XCDR1 little-endian encapsulation header.
  MimicSerdata* d = new_serdata(type, SDK_KEY, 4);
  d->bytes[1] = 0x01;
  return &d->base;
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) {
  return key_only(type);
}

ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  if (kind != SDK_DATA) return key_only(type);
  const auto* raw = static_cast<const RawSample*>(sample);
  MimicSerdata* d = new_serdata(type, kind, raw->size);
  std::memcpy(d->bytes.data(), raw->data, raw->size);
  return &d->base;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, as_data(d)->bytes.data() + off, sz);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<uint8_t*>(as_data(d)->bytes.data() + off);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool sd_to_sample(const ddsi_serdata*, void*, void**, void*) { return false; }  // dds_takecdr only

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  ddsi_serdata* u = key_only(d->type);
  u->type = nullptr;
  return u;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) {
  return true;
}

void sd_free(ddsi_serdata* d) { delete as_data(d); }

size_t sd_print(const ddsi_sertype* type, const ddsi_serdata* d, char* buf, size_t size) {
  return static_cast<size_t>(snprintf(buf, size, "%s: %u CDR bytes",
                                      type != nullptr ? type->type_name : "?", as_data(d)->size));
}

void sd_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) {
  std::memset(buf, 0, sizeof *buf);
}

const ddsi_serdata_ops kSerdataOps = {
    sd_eqkey,        sd_get_size,    sd_from_ser,    sd_from_ser_iov,
    sd_from_keyhash, sd_from_sample, sd_to_ser,      sd_to_ser_ref,
    sd_to_ser_unref, sd_to_sample,   sd_to_untyped,  sd_untyped_to_sample,
    sd_free,         sd_print,       sd_get_keyhash,
#ifdef DDS_HAS_SHM
    nullptr,         nullptr,
#endif
};

// --- sertype ops -------------------------------------------------------------------------------
void st_free(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete reinterpret_cast<MimicSertype*>(t);
}
void st_zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  std::memset(samples, 0, sizeof(RawSample) * count);
}
void st_realloc_samples(void** ptrs, const ddsi_sertype*, void* old, size_t, size_t count) {
  auto* mem = static_cast<RawSample*>(std::realloc(old, sizeof(RawSample) * count));
  for (size_t i = 0; i < count; ++i) ptrs[i] = mem + i;
}
void st_free_samples(const ddsi_sertype*, void** ptrs, size_t, dds_free_op_t op) {
  if ((op & DDS_FREE_ALL_BIT) != 0) std::free(ptrs[0]);
}
bool st_equal(const ddsi_sertype* a, const ddsi_sertype* b) {
  return as_type(a)->ts == as_type(b)->ts;
}
uint32_t st_hash(const ddsi_sertype* t) {
  return static_cast<uint32_t>(
      hash_bytes(reinterpret_cast<const uint8_t*>(t->type_name), std::strlen(t->type_name)));
}

const ddsi_sertype_ops kSertypeOps = {
    ddsi_sertype_v0, nullptr,  st_free, st_zero_samples, st_realloc_samples,
    st_free_samples, st_equal, st_hash, nullptr,         nullptr,
    nullptr,         nullptr,  nullptr, nullptr,
};

// --- domain / config -------------------------------------------------------------------------

std::string cyclone_xml(const DdsConfig& cfg) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain id=\"any\"><General>";
  if (!cfg.interfaces.empty()) {
    x << "<Interfaces>";
    for (const auto& itf : cfg.interfaces) {
      in_addr probe{};
      const bool is_addr = inet_pton(AF_INET, itf.c_str(), &probe) == 1;
      x << "<NetworkInterface " << (is_addr ? "address" : "name") << "=\"" << xml_escape(itf)
        << "\"/>";
    }
    x << "</Interfaces>";
  }
  x << "<AllowMulticast>" << (cfg.multicast ? "true" : "false") << "</AllowMulticast>";
  x << "<MaxMessageSize>" << cfg.max_message_bytes << "B</MaxMessageSize>";
  x << "</General><Discovery>";
  x << "<ParticipantIndex>auto</ParticipantIndex>";
  x << "<MaxAutoParticipantIndex>" << (cfg.max_participants_per_peer - 1)
    << "</MaxAutoParticipantIndex>";
  if (!cfg.peers.empty()) {
    x << "<Peers>";
    for (const auto& p : cfg.peers) x << "<Peer address=\"" << xml_escape(p) << "\"/>";
    x << "</Peers>";
  }
  x << "<LeaseDuration>" << static_cast<int64_t>(cfg.lease_duration_s * 1000)
    << "ms</LeaseDuration>";
  x << "</Discovery><Internal>";
  // "min": Cyclone refuses to start if it cannot get it, so never ask above the kernel's limit
  const int buffer = effective_socket_buffer(cfg.socket_buffer_bytes);
  x << "<SocketReceiveBufferSize min=\"" << buffer << "B\"/>";
  x << "<SocketSendBufferSize min=\"" << buffer << "B\"/>";
  x << "</Internal></Domain></CycloneDDS>";
  return x.str();
}

// One Cyclone domain per domain id per process, shared by all participants in it.
struct DomainRegistry {
  std::mutex mutex;
  std::map<int, std::pair<dds_entity_t, int>> domains;  // id -> (domain entity, users)

  Expected<void> acquire(const DdsConfig& cfg) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = domains.find(cfg.domain_id);
    if (it != domains.end()) {
      ++it->second.second;
      return {};
    }
    const std::string xml = cyclone_xml(cfg);
    dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(cfg.domain_id), xml.c_str());
    if (d < 0)
      return fail(std::string("cannot create domain: ") + dds_strretcode(d) + " (config " + xml +
                  ")");
    domains[cfg.domain_id] = {d, 1};
    return {};
  }
  void release(int id) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = domains.find(id);
    if (it == domains.end()) return;
    if (--it->second.second == 0) {
      dds_delete(it->second.first);
      domains.erase(it);
    }
  }
};

DomainRegistry& registry() {
  static DomainRegistry r;
  return r;
}

std::string guid_hex(const dds_guid_t& g, size_t n) { return hex(g.v, n); }

std::array<uint8_t, 16> guid_of(dds_entity_t e) {
  std::array<uint8_t, 16> out{};
  dds_guid_t g;
  if (dds_get_guid(e, &g) == DDS_RETCODE_OK) std::memcpy(out.data(), g.v, 16);
  return out;
}

class CycloneCore {
 public:
  CycloneCore(int domain, dds_entity_t participant) : domain_(domain), participant_(participant) {}
  ~CycloneCore() {
    dds_delete(participant_);
    registry().release(domain_);
  }

  struct TopicRef {
    dds_entity_t topic;
    const ddsi_sertype* sertype;  // the one Cyclone uses for the topic (may be an equal, older one)
  };

  TopicRef topic(const TypeSupport& ts, const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) {
      if (it->second.ts != &ts) {
        throw StartError("topic '" + name + "' is already used with another type");
      }
      return {it->second.topic, it->second.sertype};
    }
    auto* st = new MimicSertype();
    st->ts = &ts;
    ddsi_sertype_init(&st->base, ts.name, &kSertypeOps, &kSerdataOps, true);
    ddsi_sertype* base = &st->base;
    dds_entity_t t =
        dds_create_topic_sertype(participant_, name.c_str(), &base, nullptr, nullptr, nullptr);
    if (t < 0) {
      // on failure the sertype was not consumed
      ddsi_sertype_fini(&st->base);
      delete st;
      throw StartError("cyclone: cannot create topic '" + name + "': " + dds_strretcode(t));
    }
    topics_[name] = {t, base, &ts};
    return {t, base};
  }

  std::vector<DiscoveredParticipant> participants() const {
    std::vector<DiscoveredParticipant> out;
    void* samples[64] = {};
    dds_sample_info_t info[64];
    const int n = dds_read(builtin_participants_, samples, info, 64, 64);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE) continue;
      const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
      char* pname = nullptr;
      std::string name;
      if (p->qos != nullptr && dds_qget_entity_name(p->qos, &pname) && pname != nullptr) {
        name = pname;
        dds_free(pname);
      }
      std::string user_data;
      void* ud = nullptr;
      size_t ud_size = 0;
      if (p->qos != nullptr && dds_qget_userdata(p->qos, &ud, &ud_size) && ud != nullptr) {
        user_data.assign(static_cast<const char*>(ud), ud_size);
        dds_free(ud);
      }
      out.push_back({guid_hex(p->key, 12), name, user_data});
    }
    if (n > 0) dds_return_loan(builtin_participants_, samples, n);
    return out;
  }

  std::vector<DiscoveredEndpoint> endpoints() const {
    std::vector<DiscoveredEndpoint> out;
    for (auto [reader, is_writer] :
         {std::pair{builtin_publications_, true}, std::pair{builtin_subscriptions_, false}}) {
      void* samples[256] = {};
      dds_sample_info_t info[256];
      const int n = dds_read(reader, samples, info, 256, 256);
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        out.push_back({e->topic_name, e->type_name, is_writer, guid_hex(e->participant_key, 12)});
      }
      if (n > 0) dds_return_loan(reader, samples, n);
    }
    return out;
  }

  int domain_;
  dds_entity_t participant_;
  std::atomic<uint64_t> malformed_{0};  // all readers of this participant
  dds_entity_t builtin_participants_ = 0;
  dds_entity_t builtin_publications_ = 0;
  dds_entity_t builtin_subscriptions_ = 0;

 private:
  std::mutex mutex_;
  struct TopicEntry {
    dds_entity_t topic;
    const ddsi_sertype* sertype;
    const TypeSupport* ts;
  };
  std::map<std::string, TopicEntry> topics_;
};

dds_qos_t* make_qos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Qos::Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                                   : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_durability(qos, q.durability == Qos::Durability::transient_local
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  // a writer policy (DDS: Topic, DataWriter); the readers' caches drop what expired
  if (q.lifespan_s > 0) dds_qset_lifespan(qos, seconds_to_ns(q.lifespan_s));
  return qos;
}

class CycloneWriter final : public detail::WriterImpl {
 public:
  CycloneWriter(std::shared_ptr<CycloneCore> core, const TypeSupport& ts, const ddsi_sertype* type,
                dds_entity_t w)
      : core_(std::move(core)), ts_(ts), type_(type), w_(w) {}
  ~CycloneWriter() override { dds_delete(w_); }
  // Serialises straight into a new serdata and hands it to Cyclone (dds_writecdr takes the
  // reference), saving the copy dds_write's from_sample would make.
  bool write(const void* sample) override {
    MimicSerdata* d = new_serdata(type_, SDK_DATA, 0);
    if (!ts_.serialize(sample, d->bytes)) {
      sd_free(&d->base);
      return false;
    }
    d->size = static_cast<uint32_t>(d->bytes.size());
    d->bytes.resize((d->bytes.size() + 3) & ~size_t{3}, 0);
    return dds_writecdr(w_, &d->base) == DDS_RETCODE_OK;
  }
  bool wait_for_acks(int64_t timeout_ns) override {
    return dds_wait_for_acks(w_, timeout_ns) == DDS_RETCODE_OK;
  }
  size_t matched() const override {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(w_, &st);
    return st.current_count;
  }
  std::array<uint8_t, 16> guid() const override { return guid_of(w_); }

 private:
  std::shared_ptr<CycloneCore> core_;
  const TypeSupport& ts_;
  const ddsi_sertype* type_;
  dds_entity_t w_;
};

class CycloneReader final : public detail::ReaderImpl {
 public:
  CycloneReader(std::shared_ptr<CycloneCore> core, const TypeSupport& ts,
                std::shared_ptr<detail::Signal> signal)
      : core_(std::move(core)), ts_(ts), signal_(std::move(signal)) {}
  ~CycloneReader() override {
    if (r_ > 0) dds_delete(r_);
    for (auto& p : pending_) ddsi_serdata_unref(p.first);
  }
  static void on_data(dds_entity_t, void* arg) { static_cast<detail::Signal*>(arg)->notify(); }

  bool take_one(void* sample, uint64_t& writer_id) override {
    while (fill()) {
      auto [d, writer] = pending_.front();
      pending_.pop_front();
      const MimicSerdata* sd = as_data(d);
      const bool ok = ts_.deserialize(sd->bytes.data(), sd->size, sample);
      ddsi_serdata_unref(d);
      if (ok) {
        writer_id = writer;
        return true;
      }
      ++malformed_;
      ++core_->malformed_;
    }
    return false;
  }
  uint64_t malformed() const override { return malformed_.load(); }
  std::array<uint8_t, 16> guid() const override { return guid_of(r_); }
  bool has_data() override { return fill(); }
  size_t matched() const override {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(r_, &st);
    return st.current_count;
  }
  dds_entity_t r_ = 0;

 private:
  bool fill() {
    if (!pending_.empty()) return true;
    constexpr uint32_t kBatch = 16;
    ddsi_serdata* buf[kBatch] = {};
    dds_sample_info_t info[kBatch];
    const dds_return_t n = dds_takecdr(r_, buf, kBatch, info, 0);
    for (dds_return_t i = 0; i < n; ++i) {
      if (info[i].valid_data) {
        pending_.emplace_back(buf[i], info[i].publication_handle);
      } else {
        ddsi_serdata_unref(buf[i]);
      }
    }
    return !pending_.empty();
  }
  std::shared_ptr<CycloneCore> core_;
  const TypeSupport& ts_;
  std::shared_ptr<detail::Signal> signal_;
  std::deque<std::pair<ddsi_serdata*, uint64_t>> pending_;
  std::atomic<uint64_t> malformed_{0};
};

class CycloneBackend final : public Participant::Backend {
 public:
  explicit CycloneBackend(std::shared_ptr<CycloneCore> core) : core_(std::move(core)) {}

  std::unique_ptr<detail::WriterImpl> make_writer(const TypeSupport& ts, const std::string& topic,
                                                  const Qos& qos) override {
    const auto t = core_->topic(ts, topic);
    dds_qos_t* q = make_qos(qos);
    dds_entity_t w = dds_create_writer(core_->participant_, t.topic, q, nullptr);
    dds_delete_qos(q);
    if (w < 0)
      throw StartError("cyclone: cannot create writer on '" + topic + "': " + dds_strretcode(w));
    return std::make_unique<CycloneWriter>(core_, ts, t.sertype, w);
  }

  std::unique_ptr<detail::ReaderImpl> make_reader(const TypeSupport& ts, const std::string& topic,
                                                  const Qos& qos,
                                                  std::shared_ptr<detail::Signal> signal) override {
    const auto t = core_->topic(ts, topic);
    dds_qos_t* q = make_qos(qos);
    dds_listener_t* l = dds_create_listener(signal.get());
    dds_lset_data_available(l, &CycloneReader::on_data);
    auto reader = std::make_unique<CycloneReader>(core_, ts, signal);
    reader->r_ = dds_create_reader(core_->participant_, t.topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (reader->r_ < 0) {
      const dds_return_t rc = reader->r_;
      reader->r_ = 0;
      throw StartError("cyclone: cannot create reader on '" + topic + "': " + dds_strretcode(rc));
    }
    return reader;
  }

  std::vector<DiscoveredParticipant> participants() const override { return core_->participants(); }
  std::vector<DiscoveredEndpoint> endpoints() const override { return core_->endpoints(); }
  uint64_t malformed() const override { return core_->malformed_.load(); }
  std::array<uint8_t, 16> guid() const override { return guid_of(core_->participant_); }

 private:
  std::shared_ptr<CycloneCore> core_;
};

}  // namespace

std::string cyclone_config_xml(const DdsConfig& cfg) { return cyclone_xml(cfg); }

Expected<std::unique_ptr<Participant::Backend>> make_cyclone_backend(
    const DdsConfig& cfg, const std::string& name, const security::IdentityFiles* security) {
  if (!cfg.discovery_server.empty()) {
    return fail("dds.discovery_server is a Fast DDS feature; Cyclone uses dds.peers");
  }
  if (auto ok = registry().acquire(cfg); !ok) return fail(ok.error().message);
  dds_qos_t* pq = dds_create_qos();
  dds_qset_entity_name(pq, name.c_str());
  if (cfg.ros2_graph && security == nullptr)
    dds_qset_userdata(pq, kRos2UserData, std::strlen(kRos2UserData));
  if (security != nullptr) {
    // Debian installs Cyclone's plugins outside the loader's path: named by full path
    const std::string lib = MIMIC_CYCLONE_SECURITY_LIBDIR;
    const std::pair<const char*, std::string> props[] = {
        {"dds.sec.auth.library.path", lib + "/libdds_security_auth.so"},
        {"dds.sec.auth.library.init", "init_authentication"},
        {"dds.sec.auth.library.finalize", "finalize_authentication"},
        {"dds.sec.crypto.library.path", lib + "/libdds_security_crypto.so"},
        {"dds.sec.crypto.library.init", "init_crypto"},
        {"dds.sec.crypto.library.finalize", "finalize_crypto"},
        {"dds.sec.access.library.path", lib + "/libdds_security_ac.so"},
        {"dds.sec.access.library.init", "init_access_control"},
        {"dds.sec.access.library.finalize", "finalize_access_control"},
        {"dds.sec.auth.identity_ca", file_uri(security->identity_ca)},
        {"dds.sec.auth.identity_certificate", file_uri(security->certificate)},
        {"dds.sec.auth.private_key", file_uri(security->private_key)},
        {"org.eclipse.cyclonedds.sec.auth.crl", file_uri(security->crl)},
        {"dds.sec.access.permissions_ca", file_uri(security->permissions_ca)},
        {"dds.sec.access.governance", file_uri(security->governance)},
        {"dds.sec.access.permissions", file_uri(security->permissions)},
    };
    for (const auto& [k, v] : props) dds_qset_prop(pq, k, v.c_str());
  }
  dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(cfg.domain_id), pq, nullptr);
  dds_delete_qos(pq);
  if (p < 0) {
    registry().release(cfg.domain_id);
    return fail(std::string("cannot create participant: ") + dds_strretcode(p));
  }
  auto core = std::make_shared<CycloneCore>(cfg.domain_id, p);
  core->builtin_participants_ =
      dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
  core->builtin_publications_ =
      dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  core->builtin_subscriptions_ =
      dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  return std::unique_ptr<Participant::Backend>(new CycloneBackend(std::move(core)));
}

}  // namespace mimic::dds
