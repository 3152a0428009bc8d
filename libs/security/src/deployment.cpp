#include "mimic/security/deployment.hpp"

#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <ctime>
#include <map>
#include <set>
#include <sstream>

#include "mimic/core/xml_escape.hpp"
#include "mimic/security/identity.hpp"
#include "ossl.hpp"

namespace mimic::security {

// The roles, from the topic catalogue (docs/topics.md "writer role"; tests/security checks that
// the two agree).
const std::vector<Role>& builtin_roles() {
  static const std::vector<Role> roles = {
      {"operator",
       "operator side: sensor gateways, pose estimator, retargeter, video splitter, viewer, "
       "calibration",
       {"operator/*", "robot/joint_target", "robot/walk_target", "robot/hand_target",
        "robot/mode_request", "robot/posture_request", "robot/speech"},
       {"operator/*", "robot/*", "safety/*", "mimic/health"}},
      {"robot",
       "robot side: the robot adapter and the robot's camera",
       {"robot/joint_state", "robot/camera"},
       {"robot/*", "safety/*", "mimic/health"}},
      {"safety",
       "the safety filter: the only writer of robot/joint_command",
       {"robot/joint_command", "robot/walk_command", "safety/status"},
       {"operator/gamepad", "robot/*", "safety/*", "mimic/health"}},
      {"estop", "may engage and reset the e-stop", {"safety/estop"}, {"safety/*"}},
      {"observer", "read-only: monitor, recorder, introspection, console", {}, {"*"}},
      {"console",
       "the browser console's operator requests (with observer and estop): speech, modes, postures",
       {"robot/speech", "robot/mode_request", "robot/posture_request"},
       {}},
      {"probe", "latency probes (mimic ping / pong)", {"mimic/probe/*"}, {"mimic/probe/*"}},
  };
  return roles;
}

const std::vector<IdentitySpec>& builtin_identities() {
  static const std::vector<IdentitySpec> ids = {
      {"mvn_gateway", {"operator"}},
      {"pose_estimator", {"operator"}},
      {"virtual_rgbd", {"operator"}},
      {"rgbd_gateway", {"operator"}},
      {"headset_gateway", {"operator"}},
      {"gamepad_gateway", {"operator", "estop"}},
      {"retargeter", {"operator"}},
      {"video_splitter", {"operator"}},
      {"viewer", {"operator"}},
      {"calibrate", {"operator"}},
      {"mimic_sim_operator", {"operator"}},
      {"mimic_replay", {"operator"}},
      {"mimic_play", {"operator", "robot", "safety"}},
      {"robot_adapter", {"robot"}},
      {"camera_gateway", {"robot"}},
      {"safety_filter", {"safety"}},
      {"safety_estop", {"estop"}},
      {"monitor", {"observer"}},
      {"console", {"observer", "estop", "console"}},
      {"mimic_record", {"observer"}},
      {"topics", {"observer"}},
      {"echo", {"observer"}},
      {"latency", {"observer", "probe"}},
      {"ping", {"probe"}},
      {"pong", {"probe"}},
  };
  return ids;
}

namespace {

using namespace ossl;

int64_t now_s() { return static_cast<int64_t>(std::time(nullptr)); }

// deployment.yaml, the deployment's state
struct IdentityRecord {
  std::string name;
  std::vector<std::string> roles;
  std::string vendor = "fast";
  uint64_t serial = 0;
  int64_t not_before = 0, not_after = 0;
  bool revoked = false;
  int64_t revoked_at = 0;
};
struct State {
  std::vector<std::string> domains;
  std::string topic_namespace;
  std::string organisation;
  uint64_t next_serial = 2;  // 1: the CAs
  std::vector<Role> roles;
  std::vector<IdentityRecord> identities;
};

std::string state_path(const std::string& dir) { return dir + "/deployment.yaml"; }

Expected<State> load_state(const std::string& dir) {
  State s;
  try {
    YAML::Node y = YAML::LoadFile(state_path(dir));
    for (const auto& d : y["domains"]) s.domains.push_back(d.as<std::string>());
    s.topic_namespace = y["topic_namespace"].as<std::string>("");
    s.organisation = y["organisation"].as<std::string>("mimic");
    s.next_serial = y["next_serial"].as<uint64_t>(2);
    for (const auto& r : y["roles"]) {
      Role role;
      role.name = r["name"].as<std::string>();
      role.description = r["description"].as<std::string>("");
      for (const auto& t : r["publish"]) role.publish.push_back(t.as<std::string>());
      for (const auto& t : r["subscribe"]) role.subscribe.push_back(t.as<std::string>());
      s.roles.push_back(role);
    }
    for (const auto& i : y["identities"]) {
      IdentityRecord rec;
      rec.name = i["name"].as<std::string>();
      for (const auto& r : i["roles"]) rec.roles.push_back(r.as<std::string>());
      rec.vendor = i["vendor"].as<std::string>("fast");
      rec.serial = i["serial"].as<uint64_t>();
      rec.not_before = i["not_before"].as<int64_t>();
      rec.not_after = i["not_after"].as<int64_t>();
      rec.revoked = i["revoked"].as<bool>(false);
      rec.revoked_at = i["revoked_at"].as<int64_t>(0);
      s.identities.push_back(rec);
    }
  } catch (const YAML::Exception& e) {
    return fail(state_path(dir) + ": " + e.what() + " (made by `mimic security init`?)");
  }
  return s;
}

Expected<void> save_state(const std::string& dir, const State& s) {
  YAML::Emitter y;
  y << YAML::Comment(
      "mimic security deployment (written by `mimic security`; roles may be edited, then "
      "re-issue)");
  y << YAML::BeginMap;
  y << YAML::Key << "domains" << YAML::Value << YAML::Flow << s.domains;
  y << YAML::Key << "topic_namespace" << YAML::Value << s.topic_namespace;
  y << YAML::Key << "organisation" << YAML::Value << s.organisation;
  y << YAML::Key << "next_serial" << YAML::Value << s.next_serial;
  y << YAML::Key << "roles" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : s.roles) {
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.name;
    y << YAML::Key << "description" << YAML::Value << r.description;
    y << YAML::Key << "publish" << YAML::Value << YAML::Flow << r.publish;
    y << YAML::Key << "subscribe" << YAML::Value << YAML::Flow << r.subscribe << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::Key << "identities" << YAML::Value << YAML::BeginSeq;
  for (const auto& i : s.identities) {
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << i.name;
    y << YAML::Key << "roles" << YAML::Value << YAML::Flow << i.roles;
    y << YAML::Key << "vendor" << YAML::Value << i.vendor;
    y << YAML::Key << "serial" << YAML::Value << i.serial;
    y << YAML::Key << "not_before" << YAML::Value << i.not_before;
    y << YAML::Key << "not_after" << YAML::Value << i.not_after;
    y << YAML::Key << "revoked" << YAML::Value << i.revoked;
    y << YAML::Key << "revoked_at" << YAML::Value << i.revoked_at << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  return write_file(state_path(dir), std::string(y.c_str()) + "\n", 0644);
}

std::string domains_xml(const std::vector<std::string>& domains) {
  std::string x = "<domains>";
  for (const auto& d : domains) {
    const auto dash = d.find('-');
    if (dash == std::string::npos) {
      x += "<id>" + d + "</id>";
    } else {
      x += "<id_range><min>" + d.substr(0, dash) + "</min><max>" + d.substr(dash + 1) +
           "</max></id_range>";
    }
  }
  return x + "</domains>";
}

Expected<void> check_domains(const std::vector<std::string>& domains) {
  if (domains.empty()) return fail("--domains: at least one domain id");
  for (const auto& d : domains) {
    const auto dash = d.find('-');
    auto num = [](const std::string& s) {
      if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return -1;
      const int v = std::stoi(s);
      return v <= 232 ? v : -1;
    };
    const int lo = num(d.substr(0, dash));
    const int hi = dash == std::string::npos ? lo : num(d.substr(dash + 1));
    if (lo < 0 || hi < lo)
      return fail("--domains: '" + d + "' is not an id 0..232 or a range lo-hi");
  }
  return {};
}

std::string with_ns(const State& s, const std::string& topic) {
  return s.topic_namespace.empty() ? topic : s.topic_namespace + "/" + topic;
}

// Every topic's submessages encrypted (metadata ENCRYPT: AES-GCM over the whole DATA submessage,
// so the payload too); discovery and liveliness encrypted. data_protection_kind ENCRYPT (the
// payload alone) does not work between Fast DDS 2.9 and Cyclone 0.10: nothing arrives across
// vendors (docs/security.md, "Mixed vendors").
std::string governance_xml(const State& s) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n    <domain_rule>\n      "
    << domains_xml(s.domains)
    << "\n"
       "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
       "      <topic_access_rules>\n        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>NONE</data_protection_kind>\n"
       "        </topic_rule>\n      </topic_access_rules>\n"
       "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

const Role* find_role(const State& s, const std::string& name) {
  for (const auto& r : s.roles)
    if (r.name == name) return &r;
  return nullptr;
}

// The topics an identity may publish / subscribe (namespaced), from its roles.
void grant_topics(const State& s, const IdentityRecord& id, std::vector<std::string>& pub,
                  std::vector<std::string>& sub) {
  std::set<std::string> p{with_ns(s, "mimic/health")}, q{with_ns(s, "mimic/health")};
  for (const auto& rn : id.roles) {
    const Role* r = find_role(s, rn);
    if (r == nullptr) continue;
    for (const auto& t : r->publish) p.insert(with_ns(s, t));
    for (const auto& t : r->subscribe) q.insert(t == "*" ? t : with_ns(s, t));
  }
  pub.assign(p.begin(), p.end());
  sub.assign(q.begin(), q.end());
}

std::string permissions_xml(const State& s, const IdentityRecord& id, const std::string& subj) {
  std::vector<std::string> pub, sub;
  grant_topics(s, id, pub, sub);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n  <permissions>\n    <grant name=\""
    << xml_escape(id.name) << "\">\n      <subject_name>" << xml_escape(subj)
    << "</subject_name>\n      <validity>\n        <not_before>" << iso_utc(id.not_before)
    << "</not_before>\n        <not_after>" << iso_utc(id.not_after)
    << "</not_after>\n      </validity>\n      <allow_rule>\n        " << domains_xml(s.domains)
    << "\n";
  auto list = [&](const char* tag, const std::vector<std::string>& topics) {
    if (topics.empty()) return;
    x << "        <" << tag << ">\n          <topics>\n";
    for (const auto& t : topics) x << "            <topic>" << xml_escape(t) << "</topic>\n";
    x << "          </topics>\n        </" << tag << ">\n";
  };
  list("publish", pub);
  list("subscribe", sub);
  x << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n"
       "</dds>\n";
  return x.str();
}

Expected<Key> new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) return fail("cannot generate an EC P-256 key: " + last_error());
  return k;
}

bool add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) return false;
  const bool ok = X509_add_ext(cert, ext, -1) == 1;
  X509_EXTENSION_free(ext);
  return ok;
}

// A certificate for `key` named CN=<cn>,O=<org>, signed by issuer/issuer_key (self-signed if
// issuer is null), valid [not_before, not_after].
Expected<Cert> make_cert(const std::string& cn, const std::string& org, const std::string& ou,
                         EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, uint64_t serial,
                         int64_t not_before, int64_t not_after, bool ca) {
  Cert c(X509_new());
  X509_set_version(c.get(), 2);
  ASN1_INTEGER_set_uint64(X509_get_serialNumber(c.get()), serial);
  X509_time_adj_ex(X509_getm_notBefore(c.get()), 0, not_before - now_s(), nullptr);
  X509_time_adj_ex(X509_getm_notAfter(c.get()), 0, not_after - now_s(), nullptr);
  X509_set_pubkey(c.get(), key);
  X509_NAME* name = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(org.c_str()), -1, -1, 0);
  if (!ou.empty())
    X509_NAME_add_entry_by_txt(name, "OU", MBSTRING_UTF8,
                               reinterpret_cast<const unsigned char*>(ou.c_str()), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  X509* signer = issuer != nullptr ? issuer : c.get();
  X509_set_issuer_name(c.get(), X509_get_subject_name(signer));
  const bool ext_ok =
      ca ? add_ext(c.get(), signer, NID_basic_constraints, "critical,CA:TRUE") &&
               add_ext(c.get(), signer, NID_key_usage,
                       "critical,keyCertSign,cRLSign,digitalSignature")
         : add_ext(c.get(), signer, NID_basic_constraints, "CA:FALSE") &&
               add_ext(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  if (!ext_ok) return fail("cannot add certificate extensions: " + last_error());
  add_ext(c.get(), signer, NID_subject_key_identifier, "hash");
  if (X509_sign(c.get(), issuer_key != nullptr ? issuer_key : key, EVP_sha256()) == 0)
    return fail("cannot sign the certificate: " + last_error());
  return c;
}

struct Cas {
  Cert identity_ca, permissions_ca;
  Key identity_key, permissions_key;
};
Expected<Cas> load_cas(const std::string& dir) {
  Cas c;
  auto ic = load_cert(dir + "/public/identity_ca.pem");
  if (!ic) return fail(ic.error().message);
  auto pc = load_cert(dir + "/public/permissions_ca.pem");
  if (!pc) return fail(pc.error().message);
  auto ik = load_key(dir + "/ca/identity_ca.key");
  if (!ik) return fail(ik.error().message);
  auto pk = load_key(dir + "/ca/permissions_ca.key");
  if (!pk) return fail(pk.error().message);
  c.identity_ca = std::move(*ic);
  c.permissions_ca = std::move(*pc);
  c.identity_key = std::move(*ik);
  c.permissions_key = std::move(*pk);
  return c;
}

Expected<void> write_crl(const std::string& dir, const State& s, const Cas& cas) {
  Crl crl(X509_CRL_new());
  X509_CRL_set_version(crl.get(), 1);
  X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(cas.identity_ca.get()));
  ASN1_TIME* last = ASN1_TIME_set(nullptr, static_cast<time_t>(now_s()));
  // the CRL stays valid as long as the identity CA: both vendors refuse every peer once a CRL's
  // next update has passed
  X509_CRL_set1_lastUpdate(crl.get(), last);
  X509_CRL_set1_nextUpdate(crl.get(), X509_get0_notAfter(cas.identity_ca.get()));
  ASN1_TIME_free(last);
  for (const auto& id : s.identities) {
    if (!id.revoked) continue;
    X509_REVOKED* r = X509_REVOKED_new();
    ASN1_INTEGER* serial = ASN1_INTEGER_new();
    ASN1_INTEGER_set_uint64(serial, id.serial);
    X509_REVOKED_set_serialNumber(r, serial);
    ASN1_INTEGER_free(serial);
    ASN1_TIME* at = ASN1_TIME_set(nullptr, static_cast<time_t>(id.revoked_at));
    X509_REVOKED_set_revocationDate(r, at);
    ASN1_TIME_free(at);
    X509_CRL_add0_revoked(crl.get(), r);
  }
  X509_CRL_sort(crl.get());
  if (X509_CRL_sign(crl.get(), cas.identity_key.get(), EVP_sha256()) == 0)
    return fail("cannot sign the CRL: " + last_error());
  return write_file(dir + "/public/crl.pem", pem(crl.get()), 0644);
}

Expected<void> issue_one(const std::string& dir, State& s, const Cas& cas, IdentityRecord rec) {
  for (const auto& r : rec.roles)
    if (find_role(s, r) == nullptr) {
      std::string known;
      for (const auto& k : s.roles) known += (known.empty() ? "" : ", ") + k.name;
      return fail("unknown role '" + r + "' (roles: " + known + ")");
    }
  if (rec.name.empty() || rec.name.find_first_of("/\\. ") != std::string::npos)
    return fail("identity name '" + rec.name + "': use letters, digits, '_' and '-'");
  rec.serial = s.next_serial++;
  const std::string idir = dir + "/identities/" + rec.name;
  if (auto ok = make_dirs(idir, 0700); !ok) return ok;
  auto key = new_key();
  if (!key) return fail(key.error().message);
  // The subject decides the participant's GUID (DDS-Security: its first 47 bits are the SHA-256 of
  // the subject) and so which side of a handshake requests: OU is chosen so that the identity
  // falls in its vendor's class (docs/security.md, "Mixed vendors").
  Expected<Cert> cert = fail("no subject of the vendor class found");
  for (int k = 0; k < 64; ++k) {
    cert = make_cert(rec.name, s.organisation, rec.vendor + " " + std::to_string(k), key->get(),
                     cas.identity_ca.get(), cas.identity_key.get(), rec.serial, rec.not_before,
                     rec.not_after, false);
    if (!cert) return fail(cert.error().message);
    if (vendor_class(cert->get()) == rec.vendor) break;
  }
  if (vendor_class(cert->get()) != rec.vendor) return fail("no subject of the vendor class found");
  const std::string xml = permissions_xml(s, rec, subject(cert->get()));
  auto signed_xml = smime_sign(xml, cas.permissions_ca.get(), cas.permissions_key.get());
  if (!signed_xml) return fail(signed_xml.error().message);
  for (auto ok : {write_file(idir + "/key.pem", pem(key->get()), 0600),
                  write_file(idir + "/cert.pem", pem(cert->get()), 0644),
                  write_file(idir + "/permissions.xml", xml, 0644),
                  write_file(idir + "/permissions.p7s", *signed_xml, 0644)})
    if (!ok) return ok;
  auto it = std::find_if(s.identities.begin(), s.identities.end(),
                         [&](const IdentityRecord& r) { return r.name == rec.name; });
  if (it != s.identities.end() && !it->revoked) {
    // re-issued: the old certificate is revoked so a copy of the old key cannot join
    IdentityRecord old = *it;
    old.revoked = true;
    old.revoked_at = now_s();
    old.name += "@" + std::to_string(old.serial);
    *it = rec;
    s.identities.push_back(old);
  } else if (it != s.identities.end()) {
    *it = rec;
  } else {
    s.identities.push_back(rec);
  }
  return {};
}

}  // namespace

Expected<void> init(const InitOptions& o) {
  if (o.dir.empty()) return fail("no deployment directory");
  struct stat st {};
  if (::stat(state_path(o.dir).c_str(), &st) == 0)
    return fail(state_path(o.dir) +
                " exists: this directory already holds a deployment (issue, revoke or show it; "
                "or choose another directory)");
  if (auto ok = check_domains(o.domains); !ok) return ok;
  if (o.vendor != "fast" && o.vendor != "cyclone") return fail("--vendor: fast or cyclone");
  if (o.ca_days < 1 || o.days < 1 || o.days > o.ca_days)
    return fail("validity: 1 <= --days <= --ca-days");
  for (const auto& [d, mode] : {std::pair<std::string, unsigned>{o.dir, 0755},
                                {o.dir + "/ca", 0700},
                                {o.dir + "/public", 0755},
                                {o.dir + "/identities", 0755}})
    if (auto ok = make_dirs(d, mode); !ok) return ok;
  State s;
  s.domains = o.domains;
  s.topic_namespace = o.topic_namespace;
  s.organisation = o.organisation;
  s.roles = builtin_roles();
  const int64_t now = now_s();
  const int64_t until = now + int64_t{o.ca_days} * 86400;
  Cas cas;
  for (auto [cn, cert, key] :
       {std::tuple{"identity CA", &cas.identity_ca, &cas.identity_key},
        std::tuple{"permissions CA", &cas.permissions_ca, &cas.permissions_key}}) {
    auto k = new_key();
    if (!k) return fail(k.error().message);
    auto c = make_cert(o.organisation + " " + cn, o.organisation, "", k->get(), nullptr, nullptr, 1,
                       now - 60, until, true);
    if (!c) return fail(c.error().message);
    *cert = std::move(*c);
    *key = std::move(*k);
  }
  for (auto ok :
       {write_file(o.dir + "/ca/identity_ca.key", pem(cas.identity_key.get()), 0600),
        write_file(o.dir + "/ca/permissions_ca.key", pem(cas.permissions_key.get()), 0600),
        write_file(o.dir + "/public/identity_ca.pem", pem(cas.identity_ca.get()), 0644),
        write_file(o.dir + "/public/permissions_ca.pem", pem(cas.permissions_ca.get()), 0644)})
    if (!ok) return ok;
  auto gov = smime_sign(governance_xml(s), cas.permissions_ca.get(), cas.permissions_key.get());
  if (!gov) return fail(gov.error().message);
  if (auto ok = write_file(o.dir + "/public/governance.xml", governance_xml(s), 0644); !ok)
    return ok;
  if (auto ok = write_file(o.dir + "/public/governance.p7s", *gov, 0644); !ok) return ok;
  if (o.identities) {
    for (const auto& spec : builtin_identities()) {
      IdentityRecord rec{spec.name, spec.roles, o.vendor,
                         0,         now - 60,   now + int64_t{o.days} * 86400};
      if (auto ok = issue_one(o.dir, s, cas, rec); !ok) return ok;
    }
  }
  if (auto ok = write_crl(o.dir, s, cas); !ok) return ok;
  return save_state(o.dir, s);
}

Expected<void> issue(const IssueOptions& o) {
  auto s = load_state(o.dir);
  if (!s) return fail(s.error().message);
  auto cas = load_cas(o.dir);
  if (!cas) return fail(cas.error().message);
  if (o.roles.empty()) return fail("--role: at least one role");
  if (o.days < 1) return fail("--days must be >= 1");
  const int64_t start = now_s() - 60 - int64_t{o.backdate_days} * 86400;
  if (o.vendor != "fast" && o.vendor != "cyclone") return fail("--vendor: fast or cyclone");
  IdentityRecord rec{o.name, o.roles, o.vendor, 0, start, start + int64_t{o.days} * 86400};
  if (auto ok = issue_one(o.dir, *s, *cas, rec); !ok) return ok;
  if (auto ok = write_crl(o.dir, *s, *cas); !ok) return ok;
  return save_state(o.dir, *s);
}

Expected<void> revoke(const std::string& dir, const std::string& name) {
  auto s = load_state(dir);
  if (!s) return fail(s.error().message);
  auto cas = load_cas(dir);
  if (!cas) return fail(cas.error().message);
  auto it = std::find_if(s->identities.begin(), s->identities.end(),
                         [&](const IdentityRecord& r) { return r.name == name; });
  if (it == s->identities.end()) return fail("no identity '" + name + "' in " + state_path(dir));
  if (it->revoked) return fail("identity '" + name + "' is already revoked");
  it->revoked = true;
  it->revoked_at = now_s();
  if (auto ok = write_crl(dir, *s, *cas); !ok) return ok;
  return save_state(dir, *s);
}

Expected<std::string> show(const std::string& dir) {
  auto s = load_state(dir);
  if (!s) return fail(s.error().message);
  std::ostringstream out;
  out << "deployment " << dir << ": domains";
  for (const auto& d : s->domains) out << " " << d;
  out << ", topic namespace '" << s->topic_namespace << "', organisation " << s->organisation
      << "\n\nroles (publish / subscribe; every role also publishes and reads mimic/health):\n";
  for (const auto& r : s->roles) {
    out << "  " << r.name << ": " << r.description << "\n    publish:";
    for (const auto& t : r.publish) out << " " << t;
    if (r.publish.empty()) out << " (nothing)";
    out << "\n    subscribe:";
    for (const auto& t : r.subscribe) out << " " << t;
    out << "\n";
  }
  out << "\nidentities:\n";
  const int64_t now = now_s();
  for (const auto& i : s->identities) {
    std::string roles;
    for (const auto& r : i.roles) roles += (roles.empty() ? "" : ",") + r;
    const char* state = i.revoked            ? "REVOKED"
                        : now > i.not_after  ? "EXPIRED"
                        : now < i.not_before ? "not yet valid"
                                             : "valid";
    out << "  " << i.name << "  [" << roles << "]  " << i.vendor << "  serial " << i.serial
        << "  until " << iso_utc(i.not_after) << " UTC  " << state << "\n    may write:";
    std::vector<std::string> pub, sub;
    grant_topics(*s, i, pub, sub);
    for (const auto& t : pub) out << " " << t;
    out << "\n";
  }
  return out.str();
}

}  // namespace mimic::security
