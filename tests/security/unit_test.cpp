// mimic_security without DDS: a deployment made by init / issue / revoke, checked by the same
// check_identity every secure participant runs before it hands the files to its vendor; the roles
// against the topic catalogue (docs/topics.md).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "mimic/security/deployment.hpp"
#include "mimic/security/identity.hpp"
#include "temp_dir.hpp"

namespace mimic::security {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
void spit(const std::string& path, const std::string& data) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << data;
}
unsigned mode_of(const std::string& path) {
  struct stat st {};
  stat(path.c_str(), &st);
  return st.st_mode & 0777;
}

class Deployment : public ::testing::Test {
 protected:
  void SetUp() override {
    InitOptions o;
    o.dir = tmp.path() + "/site";
    o.domains = {"0", "150-229"};
    ASSERT_TRUE(init(o)) << "init";
    dir = o.dir;
  }
  Expected<IdentityInfo> check(const std::string& name) const {
    return check_identity(identity_files(dir, name));
  }
  test::TempDir tmp;
  std::string dir;
};

TEST_F(Deployment, EveryShippedIdentityChecksAndPrivateFilesArePrivate) {
  EXPECT_EQ(mode_of(dir + "/ca"), 0700u);
  EXPECT_EQ(mode_of(dir + "/ca/identity_ca.key"), 0600u);
  EXPECT_EQ(mode_of(dir + "/ca/permissions_ca.key"), 0600u);
  for (const auto& spec : builtin_identities()) {
    auto info = check(spec.name);
    ASSERT_TRUE(info) << spec.name << ": " << info.error().message;
    EXPECT_NE(info->subject.find("CN=" + spec.name), std::string::npos) << info->subject;
    EXPECT_EQ(info->vendor, "fast") << spec.name;  // init's default vendor
    EXPECT_EQ(mode_of(dir + "/identities/" + spec.name), 0700u);
    EXPECT_EQ(mode_of(dir + "/identities/" + spec.name + "/key.pem"), 0600u);
    // only the safety role (and the recording player, which replays it) may command the robot
    const bool commands = allowed(info->publish, "robot/joint_command");
    EXPECT_EQ(commands, spec.name == "safety_filter" || spec.name == "mimic_play") << spec.name;
    EXPECT_TRUE(allowed(info->publish, "mimic/health")) << spec.name;
  }
  auto monitor = check("monitor");
  ASSERT_TRUE(monitor);
  EXPECT_EQ(monitor->publish, std::vector<std::string>{"mimic/health"});
  EXPECT_TRUE(allowed(monitor->subscribe, "robot/joint_state"));
}

TEST_F(Deployment, ShowSaysWhoMayWriteWhat) {
  auto text = show(dir);
  ASSERT_TRUE(text) << text.error().message;
  for (const auto& spec : builtin_identities())
    EXPECT_NE(text->find("  " + spec.name + "  ["), std::string::npos) << spec.name;
  const auto line = text->substr(text->find("  safety_filter  ["));
  const auto may = line.substr(0, line.find('\n', line.find("may write")));
  EXPECT_NE(may.find("robot/joint_command"), std::string::npos) << may;
  EXPECT_NE(may.find("valid"), std::string::npos) << may;
}

TEST_F(Deployment, ExpiredIdentityIsRefusedNamingTheFile) {
  IssueOptions o{dir, "old_operator", {"operator"}, 1, 3};
  ASSERT_TRUE(issue(o));
  auto info = check("old_operator");
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("identities/old_operator/cert.pem"), std::string::npos)
      << info.error().message;
  EXPECT_NE(info.error().message.find("expired"), std::string::npos) << info.error().message;
  auto text = show(dir);
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("EXPIRED"), std::string::npos);
}

TEST_F(Deployment, IdentityOfAnotherCaIsRefused) {
  InitOptions other;
  other.dir = tmp.path() + "/other";
  ASSERT_TRUE(init(other));
  auto f = identity_files(dir, "robot_adapter");
  const auto theirs = identity_files(other.dir, "robot_adapter");
  f.certificate = theirs.certificate;
  f.private_key = theirs.private_key;
  auto info = check_identity(f);
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("another CA"), std::string::npos) << info.error().message;
  // and permissions signed by the other deployment's permissions CA
  f = identity_files(dir, "robot_adapter");
  f.permissions = theirs.permissions;
  info = check_identity(f);
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("does not verify"), std::string::npos)
      << info.error().message;
}

TEST_F(Deployment, TamperedPermissionsAreRefused) {
  const std::string p = dir + "/identities/monitor/permissions.p7s";
  std::string doc = slurp(p);
  const auto at = doc.find("<topic>mimic/health</topic>");
  ASSERT_NE(at, std::string::npos);
  doc.replace(at, std::string("<topic>mimic/health</topic>").size(), "<topic>*</topic>");
  spit(p, doc);
  auto info = check("monitor");
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("monitor/permissions.p7s"), std::string::npos);
  EXPECT_NE(info.error().message.find("does not verify"), std::string::npos)
      << info.error().message;
}

TEST_F(Deployment, RevokedAndReissuedCertificatesAreRefused) {
  // re-issuing revokes the certificate it replaces: a copy of the old key cannot join
  const auto old = identity_files(dir, "retargeter");
  const std::string kept = tmp.path() + "/old_retargeter";
  fs::create_directories(kept);
  fs::copy_file(old.certificate, kept + "/cert.pem");
  fs::copy_file(old.private_key, kept + "/key.pem");
  ASSERT_TRUE(issue(IssueOptions{dir, "retargeter", {"operator"}}));
  ASSERT_TRUE(check("retargeter")) << "the new one is valid";
  auto f = identity_files(dir, "retargeter");
  f.certificate = kept + "/cert.pem";
  f.private_key = kept + "/key.pem";
  auto info = check_identity(f);
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("revoked"), std::string::npos) << info.error().message;

  ASSERT_TRUE(revoke(dir, "viewer"));
  info = check("viewer");
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("revoked"), std::string::npos) << info.error().message;
  EXPECT_FALSE(revoke(dir, "viewer")) << "twice";
  EXPECT_FALSE(revoke(dir, "nobody"));
  auto text = show(dir);
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("REVOKED"), std::string::npos);
}

TEST_F(Deployment, KeyReadableByOthersIsRefused) {
  const auto f = identity_files(dir, "safety_filter");
  ASSERT_EQ(chmod(f.private_key.c_str(), 0644), 0);
  auto info = check("safety_filter");
  ASSERT_FALSE(info);
  EXPECT_NE(info.error().message.find("readable by others"), std::string::npos)
      << info.error().message;
}

TEST_F(Deployment, VendorClassFollowsIssue) {
  ASSERT_TRUE(issue(IssueOptions{dir, "robot_adapter", {"robot"}, 365, 0, "cyclone"}));
  auto info = check("robot_adapter");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->vendor, "cyclone");
  EXPECT_FALSE(issue(IssueOptions{dir, "x", {"robot"}, 365, 0, "opendds"}));
}

TEST_F(Deployment, BadRequestsAreRefused) {
  InitOptions again;
  again.dir = dir;
  EXPECT_FALSE(init(again)) << "a directory that holds a deployment";
  InitOptions bad;
  bad.dir = tmp.path() + "/bad";
  bad.domains = {"300"};
  EXPECT_FALSE(init(bad));
  EXPECT_FALSE(issue(IssueOptions{dir, "x", {"admin"}})) << "unknown role";
  EXPECT_FALSE(issue(IssueOptions{dir, "../x", {"robot"}})) << "path in a name";
  EXPECT_FALSE(issue(IssueOptions{tmp.path() + "/none", "x", {"robot"}})) << "no deployment";
}

TEST_F(Deployment, SymbolicLinkIsNeverFollowed) {
  // someone replaced the CRL by a link to a file of theirs: revoke refuses to write through it
  const std::string target = tmp.path() + "/victim";
  spit(target, "untouched");
  fs::remove(dir + "/public/crl.pem");
  fs::create_symlink(target, dir + "/public/crl.pem");
  auto r = revoke(dir, "viewer");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not a regular file"), std::string::npos) << r.error().message;
  EXPECT_EQ(slurp(target), "untouched");
}

// docs/topics.md's "writer role" column and the roles' permissions say the same.
TEST(Roles, AgreeWithTheTopicCatalogue) {
  std::ifstream f(std::string(MIMIC_SOURCE_DIR) + "/docs/topics.md");
  ASSERT_TRUE(f) << "docs/topics.md";
  std::map<std::string, const Role*> roles;
  for (const auto& r : builtin_roles()) roles[r.name] = &r;
  std::string line;
  int rows = 0;
  int role_col = -1;
  while (std::getline(f, line)) {
    if (line.rfind("| topic |", 0) == 0) {
      std::stringstream cells(line);
      std::string c;
      for (int i = 0; std::getline(cells, c, '|'); ++i)
        if (c == " writer role ") role_col = i;
      continue;
    }
    if (line.rfind("| `", 0) != 0) continue;
    ASSERT_GT(role_col, 0) << "no 'writer role' column";
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '|')) cells.push_back(c);
    std::string topic = cells[1].substr(cells[1].find('`') + 1);
    topic = topic.substr(0, topic.find('`'));
    topic = topic.substr(0, topic.find('['));
    std::set<std::string> writers;
    std::stringstream rs(cells[static_cast<size_t>(role_col)]);
    std::string r;
    while (std::getline(rs, r, ','))
      writers.insert(std::regex_replace(r, std::regex("^ +| +$"), ""));
    ++rows;
    for (const auto& [name, role] : roles) {
      std::vector<std::string> pub = role->publish;
      pub.emplace_back("mimic/health");
      const bool expect = writers.count("every role") > 0 || writers.count(name) > 0;
      EXPECT_EQ(allowed(pub, topic), expect) << topic << " role " << name;
    }
    for (const auto& w : writers)
      EXPECT_TRUE(w == "every role" || roles.count(w) > 0) << topic << ": unknown role " << w;
  }
  EXPECT_GE(rows, 20);
}

}  // namespace
}  // namespace mimic::security
