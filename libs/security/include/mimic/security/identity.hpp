#pragma once
// What a participant needs to join a secure deployment, and the checks made before the vendor
// sees the files, so a start-up error names the file and the reason (expired, wrong CA, not
// signed, revoked, key not private) instead of a silent failure to match.
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

struct x509_st;  // OpenSSL's X509

namespace mimic::security {

struct IdentityFiles {
  std::string identity_ca, permissions_ca, governance, crl;  // <dir>/public/
  std::string certificate, private_key, permissions;         // <dir>/identities/<identity>/
};
IdentityFiles identity_files(const std::string& dir, const std::string& identity);

struct IdentityInfo {
  std::string subject;  // the certificate's subject, RFC 2253
  int64_t not_after = 0;
  std::string not_after_utc;           // the same as "2027-12-23T10:00:00"
  std::vector<std::string> publish;    // topic patterns of the permissions' allow rule
  std::vector<std::string> subscribe;  // idem
  std::string vendor;                  // the vendor class of the certificate (vendor_class)
};
// Reads and verifies every file: certificate signed by the identity CA, in its validity, not on
// the CRL, matching the private key (mode 0600 or stricter); governance and permissions signed by
// the permissions CA; the permissions' subject equals the certificate's and their validity holds.
Expected<IdentityInfo> check_identity(const IdentityFiles& f);

// "cyclone" if a participant with this certificate has a GUID below every "fast" one (the top bit
// of the SHA-256 of its subject is 0; DDS-Security 1.1, 9.3.3), else "fast".
std::string vendor_class(const x509_st* cert);

// A topic name matched against permissions patterns as the vendors do (fnmatch, no path rules).
bool allowed(const std::vector<std::string>& patterns, const std::string& topic);

}  // namespace mimic::security
