#include "mimic/security/identity.hpp"

#include <fnmatch.h>
#include <sys/stat.h>
#include <tinyxml2.h>

#include <cstdio>
#include <ctime>

#include "ossl.hpp"

namespace mimic::security {

IdentityFiles identity_files(const std::string& dir, const std::string& identity) {
  const std::string pub = dir + "/public/";
  const std::string id = dir + "/identities/" + identity + "/";
  return {pub + "identity_ca.pem", pub + "permissions_ca.pem",
          pub + "governance.p7s",  pub + "crl.pem",
          id + "cert.pem",         id + "key.pem",
          id + "permissions.p7s"};
}

std::string vendor_class(const X509* cert) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (X509_NAME_digest(X509_get_subject_name(cert), EVP_sha256(), md, &len) != 1 || len == 0)
    return "";
  return (md[0] & 0x80) != 0 ? "fast" : "cyclone";
}

bool allowed(const std::vector<std::string>& patterns, const std::string& topic) {
  for (const auto& p : patterns)
    if (fnmatch(p.c_str(), topic.c_str(), 0) == 0) return true;
  return false;
}

namespace {

// "2027-12-23T10:00:00" -> epoch seconds (UTC); -1 if malformed
int64_t parse_iso(const char* s) {
  struct tm tm {};
  if (s == nullptr || strptime(s, "%Y-%m-%dT%H:%M:%S", &tm) == nullptr) return -1;
  return static_cast<int64_t>(timegm(&tm));
}

void topics_of(const tinyxml2::XMLElement* rule, const char* kind, std::vector<std::string>& out) {
  for (auto* e = rule->FirstChildElement(kind); e != nullptr; e = e->NextSiblingElement(kind))
    for (auto* t = e->FirstChildElement("topics"); t != nullptr;
         t = t->NextSiblingElement("topics"))
      for (auto* n = t->FirstChildElement("topic"); n != nullptr;
           n = n->NextSiblingElement("topic"))
        if (n->GetText() != nullptr) out.emplace_back(n->GetText());
}

}  // namespace

Expected<IdentityInfo> check_identity(const IdentityFiles& f) {
  using namespace ossl;
  auto ca = load_cert(f.identity_ca);
  if (!ca) return fail(ca.error().message);
  auto pca = load_cert(f.permissions_ca);
  if (!pca) return fail(pca.error().message);
  auto cert = load_cert(f.certificate);
  if (!cert) return fail(cert.error().message);
  auto key = load_key(f.private_key);
  if (!key) return fail(key.error().message);
  struct stat st {};
  if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    return fail(f.private_key + ": private key is readable by others (mode " + mode +
                "): chmod 600 it");
  }
  if (X509_check_private_key(cert->get(), key->get()) != 1)
    return fail(f.private_key + ": does not belong to the certificate " + f.certificate);

  // the certificate: issued by the identity CA, in its validity, not revoked
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca->get());
  auto crl = load_crl(f.crl);
  if (!crl) return fail(crl.error().message);
  if (X509_CRL_verify(crl->get(), X509_get0_pubkey(ca->get())) != 1)
    return fail(f.crl + ": not signed by the identity CA " + f.identity_ca);
  X509_STORE_add_crl(store.get(), crl->get());
  X509_STORE_set_flags(store.get(), X509_V_FLAG_CRL_CHECK);
  StoreCtx ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert->get(), nullptr);
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    std::string why = X509_verify_cert_error_string(err);
    if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY ||
        err == X509_V_ERR_CERT_SIGNATURE_FAILURE)
      why += " (issued by another CA than " + f.identity_ca + ")";
    if (err == X509_V_ERR_CERT_HAS_EXPIRED)
      why += " (not after " + iso_utc(epoch_seconds(X509_get0_notAfter(cert->get()))) + " UTC)";
    if (err == X509_V_ERR_CERT_REVOKED) why += " (on " + f.crl + ")";
    return fail(f.certificate + ": " + why);
  }
  IdentityInfo info;
  info.subject = subject(cert->get());
  info.not_after = epoch_seconds(X509_get0_notAfter(cert->get()));
  info.not_after_utc = iso_utc(info.not_after);
  info.vendor = vendor_class(cert->get());

  // governance and permissions: signed by the permissions CA
  auto gov = read_file(f.governance);
  if (!gov) return fail(gov.error().message);
  if (auto ok = smime_verify(*gov, pca->get()); !ok)
    return fail(f.governance + ": " + ok.error().message);
  auto perm = read_file(f.permissions);
  if (!perm) return fail(perm.error().message);
  auto xml = smime_verify(*perm, pca->get());
  if (!xml) return fail(f.permissions + ": " + xml.error().message);

  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml->data(), xml->size()) != tinyxml2::XML_SUCCESS)
    return fail(f.permissions + ": not XML (" + doc.ErrorStr() + ")");
  const auto* root = doc.FirstChildElement("dds");
  const auto* perms = root != nullptr ? root->FirstChildElement("permissions") : nullptr;
  if (perms == nullptr) return fail(f.permissions + ": no <dds><permissions> element");
  const int64_t now = static_cast<int64_t>(std::time(nullptr));
  bool subject_found = false;
  for (auto* g = perms->FirstChildElement("grant"); g != nullptr;
       g = g->NextSiblingElement("grant")) {
    const auto* s = g->FirstChildElement("subject_name");
    if (s == nullptr || s->GetText() == nullptr || info.subject != s->GetText()) continue;
    subject_found = true;
    const auto* v = g->FirstChildElement("validity");
    const auto* nb = v != nullptr ? v->FirstChildElement("not_before") : nullptr;
    const auto* na = v != nullptr ? v->FirstChildElement("not_after") : nullptr;
    const int64_t from = parse_iso(nb != nullptr ? nb->GetText() : nullptr);
    const int64_t to = parse_iso(na != nullptr ? na->GetText() : nullptr);
    if (from < 0 || to < 0) return fail(f.permissions + ": grant without a valid <validity>");
    if (now < from)
      return fail(f.permissions + ": permissions not valid before " + iso_utc(from) + " UTC");
    if (now > to) return fail(f.permissions + ": permissions expired " + iso_utc(to) + " UTC");
    for (auto* r = g->FirstChildElement("allow_rule"); r != nullptr;
         r = r->NextSiblingElement("allow_rule")) {
      topics_of(r, "publish", info.publish);
      topics_of(r, "subscribe", info.subscribe);
    }
  }
  if (!subject_found)
    return fail(f.permissions + ": no grant for the certificate's subject '" + info.subject + "'");
  return info;
}

}  // namespace mimic::security
