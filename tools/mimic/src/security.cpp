// `mimic security init | issue | revoke | show`: a secure deployment's certificates and signed
// DDS-Security documents (libs/security; docs/security.md).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.hpp"
#include "mimic/security/deployment.hpp"

namespace mimic::cli {

int security_main(int argc, char** argv) {
  CLI::App app{
      "Create and manage a secure deployment: certificate authorities, one identity (X.509 "
      "certificate + key) per participant, the governance and per-identity permissions documents "
      "(S/MIME-signed) of DDS-Security, the revocation list. Participants use it with "
      "`--set dds.security.enabled=true --set dds.security.directory=DIR`.",
      "mimic security"};
  app.require_subcommand(1);

  security::InitOptions init;
  auto* c_init = app.add_subcommand(
      "init",
      "create a deployment in DIR: two CAs (identity, permissions), governance, CRL, and an "
      "identity for every shipped process under its default name");
  c_init->add_option("dir", init.dir, "deployment directory (created; must not hold one)")
      ->required();
  c_init->add_option("--domains", init.domains, "DDS domain ids or lo-hi ranges it may use")
      ->capture_default_str();
  c_init->add_option("--topic-namespace", init.topic_namespace,
                     "the participants' dds.topic_namespace");
  c_init->add_option("--organisation", init.organisation, "O= of every certificate")
      ->capture_default_str();
  c_init->add_option("--ca-days", init.ca_days, "validity of the CAs and the CRL (days)")
      ->capture_default_str();
  c_init->add_option("--days", init.days, "validity of each identity and its permissions (days)")
      ->capture_default_str();
  c_init
      ->add_option("--vendor", init.vendor,
                   "DDS vendor the identities run on (fast | cyclone; re-issue single identities "
                   "with `issue --vendor` for a mixed deployment)")
      ->check(CLI::IsMember({"fast", "cyclone"}))
      ->capture_default_str();
  bool no_identities = false;
  c_init->add_flag("--no-identities", no_identities,
                   "only the CAs and governance; issue identities one by one");

  security::IssueOptions issue;
  auto* c_issue = app.add_subcommand(
      "issue", "issue (or re-issue: the old certificate is revoked) one identity with its roles");
  c_issue->add_option("dir", issue.dir, "deployment directory")->required();
  c_issue
      ->add_option("name", issue.name,
                   "identity name = the participant's name (a node's `name`, default its "
                   "component name) or its dds.security.identity")
      ->required();
  c_issue->add_option("--role", issue.roles, "role(s): operator robot safety estop observer probe")
      ->required();
  c_issue->add_option("--days", issue.days, "validity (days)")->capture_default_str();
  c_issue
      ->add_option("--vendor", issue.vendor,
                   "DDS vendor this identity runs on: Fast DDS 2.9 and Cyclone 0.10 "
                   "authenticate each other only if each identity is issued for its vendor")
      ->check(CLI::IsMember({"fast", "cyclone"}))
      ->capture_default_str();
  c_issue->add_option("--backdate-days", issue.backdate_days,
                      "validity starts this many days ago (an already expired identity for tests)");

  std::string dir, name;
  auto* c_revoke =
      app.add_subcommand("revoke", "put an identity's certificate on the revocation list");
  c_revoke->add_option("dir", dir, "deployment directory")->required();
  c_revoke->add_option("name", name, "identity name")->required();
  auto* c_show = app.add_subcommand("show", "who may write what: roles, identities, expiry, state");
  c_show->add_option("dir", dir, "deployment directory")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  Expected<void> ok;
  if (c_init->parsed()) {
    init.identities = !no_identities;
    ok = security::init(init);
    if (ok)
      std::printf("deployment created in %s (CA keys in %s/ca: keep them off the hosts)\n",
                  init.dir.c_str(), init.dir.c_str());
  } else if (c_issue->parsed()) {
    ok = security::issue(issue);
    if (ok) std::printf("issued %s/identities/%s\n", issue.dir.c_str(), issue.name.c_str());
  } else if (c_revoke->parsed()) {
    ok = security::revoke(dir, name);
    if (ok)
      std::printf("revoked %s: %s/public/crl.pem updated; roll it out and restart the peers\n",
                  name.c_str(), dir.c_str());
  } else if (c_show->parsed()) {
    auto text = security::show(dir);
    if (text) std::fputs(text->c_str(), stdout);
    ok = text ? Expected<void>{} : Expected<void>(fail(text.error().message));
  }
  if (!ok) {
    std::fprintf(stderr, "mimic security: %s\n", ok.error().message.c_str());
    return 3;
  }
  return 0;
}

}  // namespace mimic::cli
