#pragma once
// A secure mimic deployment on disk: its certificate authorities, one identity per participant,
// the signed governance and permissions documents of DDS-Security (docs/security.md).
//
//   <dir>/deployment.yaml           domains, topic namespace, roles, identities, serials (no
//   secrets) <dir>/ca/                       0700: the CAs' private keys; never mounted into a
//   container <dir>/public/                   identity_ca.pem, permissions_ca.pem, governance.p7s,
//   crl.pem <dir>/identities/<name>/        0700: cert.pem, key.pem (0600), permissions.p7s,
//   permissions.xml
//
// Roles are derived from the topic catalogue (docs/topics.md, column "writer role"): what each
// role may publish and subscribe. Every role may publish and read mimic/health.
#include <cstdint>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::security {

struct Role {
  std::string name;
  std::string description;
  std::vector<std::string> publish;    // topic patterns (fnmatch), relative to the namespace
  std::vector<std::string> subscribe;  // idem
};
const std::vector<Role>& builtin_roles();

struct IdentitySpec {
  std::string name;  // the participant's name: a node's instance name (`name`, default kName)
  std::vector<std::string> roles;
};
// The identities `init` issues: every shipped process under its default name.
const std::vector<IdentitySpec>& builtin_identities();

struct InitOptions {
  std::string dir;
  std::vector<std::string> domains{"0"};  // ids or "lo-hi" ranges the deployment may use
  std::string topic_namespace;            // as dds.topic_namespace
  std::string organisation = "mimic";     // O= of every certificate
  int ca_days = 3650;
  int days = 365;               // validity of each identity and its permissions
  bool identities = true;       // also issue builtin_identities()
  std::string vendor = "fast";  // the DDS vendor the builtin identities run on (see IssueOptions)
};
Expected<void> init(const InitOptions& o);

struct IssueOptions {
  std::string dir;
  std::string name;
  std::vector<std::string> roles;
  int days = 365;
  int backdate_days = 0;  // validity starts this many days ago (tests: an expired identity)
  // The DDS vendor the identity runs on: Fast DDS 2.9 and Cyclone 0.10 authenticate each other
  // only when the Cyclone side starts the handshake, i.e. has the smaller participant GUID, which
  // the certificate's subject decides; the subject is chosen for this vendor (docs/security.md).
  std::string vendor = "fast";
};
Expected<void> issue(const IssueOptions& o);

// Adds the identity's certificate to the CRL (public/crl.pem) and marks it revoked; peers that
// load the new CRL refuse it (restart them, or roll the files out and restart: docs/security.md).
Expected<void> revoke(const std::string& dir, const std::string& name);

// Who may write what: one line per identity (roles, topics it may publish, expiry, state), and
// the roles' topic patterns.
Expected<std::string> show(const std::string& dir);

}  // namespace mimic::security
