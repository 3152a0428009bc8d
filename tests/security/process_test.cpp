// DDS-Security with real processes and the vendors' own plugins: a deployment made by
// `mimic security init`, secure `mimic pong` processes, and participants of the test made through
// the facade (the interface every mimic process uses). What a stranger on the domain can do, what
// a participant of another CA can do, what each role may write, and the start-up errors.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "domain.hpp"
#include "eventually.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "temp_dir.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using std::chrono::seconds;

const char* const kVendors[] = {"fast", "cyclone"};

// `mimic <args>` to completion; exit code and output (stdout + stderr).
std::pair<int, std::string> run_cli(std::vector<std::string> args, seconds timeout = seconds(60)) {
  args.insert(args.begin(), MIMIC_CLI_EXE);
  test::Process p(args, {}, true);
  auto rc = p.wait(timeout);
  p.drain();
  return {rc.value_or(-1), p.output()};
}

// One deployment for the whole test program: its domains are this process's test domains, its
// namespace this process's topic namespace; identities for Fast DDS under the shipped names and,
// issued for Cyclone, the same names with "_c".
class Site {
 public:
  static Site& get() {
    static Site s;
    return s;
  }
  std::string dir() const { return tmp_.path() + "/site"; }
  std::string other_dir() const { return tmp_.path() + "/other"; }
  static std::string id(const std::string& name, const std::string& vendor) {
    return vendor == "cyclone" ? name + "_c" : name;
  }
  int domain() const { return test::domain_for(0); }

  dds::DdsConfig config(const std::string& vendor, const std::string& identity,
                        const std::string& directory = "") const {
    dds::DdsConfig c;
    c.vendor = vendor;
    c.domain_id = domain();
    c.topic_namespace = test::topic_namespace();
    c.security.enabled = true;
    c.security.directory = directory.empty() ? dir() : directory;
    c.security.identity = identity;
    return c;
  }
  // `mimic <command>` as a member of the deployment with `identity`
  std::vector<std::string> args(const std::string& vendor, const std::string& identity,
                                const std::string& command,
                                std::vector<std::string> extra = {}) const {
    auto a = test::node_args(
        MIMIC_CLI_EXE, vendor, domain(), test::topic_namespace(),
        {"--set", "dds.security.enabled=true", "--set", "dds.security.directory=" + dir(), "--set",
         "dds.security.identity=" + identity});
    a.insert(a.begin() + 1, command);
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

 private:
  Site() {
    const std::string domains =
        std::to_string(test::domain_for(0)) + "-" + std::to_string(test::domain_for(1));
    for (const auto& d : {dir(), other_dir()}) {
      auto [rc, out] = run_cli({"security", "init", d, "--domains", domains, "--topic-namespace",
                                test::topic_namespace()});
      if (rc != 0) throw std::runtime_error("security init: " + out);
    }
    const std::pair<const char*, const char*> cyclone_ids[] = {
        {"pong", "probe"},           {"ping", "probe"},          {"monitor", "observer"},
        {"safety_filter", "safety"}, {"robot_adapter", "robot"}, {"retargeter", "operator"},
        {"topics", "observer"},      {"safety_estop", "estop"}};
    for (const auto& [name, role] : cyclone_ids) {
      for (const auto& d : {dir(), other_dir()}) {
        auto [rc, out] = run_cli({"security", "issue", d, std::string(name) + "_c", "--role", role,
                                  "--vendor", "cyclone"});
        if (rc != 0) throw std::runtime_error("security issue: " + out);
      }
    }
  }
  test::TempDir tmp_{"mimic-security"};
};

class SecurePair : public ::testing::TestWithParam<std::tuple<const char*, const char*>> {};
std::string PairName(const ::testing::TestParamInfo<SecurePair::ParamType>& p) {
  return std::string("pong_") + std::get<0>(p.param) + "_ping_" + std::get<1>(p.param);
}

// All four vendor pairs authenticate, agree keys and exchange encrypted probes.
TEST_P(SecurePair, PingPongRoundTrips) {
  const std::string pong_vendor = std::get<0>(GetParam()), ping_vendor = std::get<1>(GetParam());
  auto& site = Site::get();
  test::Process pong(site.args(pong_vendor, Site::id("pong", pong_vendor), "pong"), {}, true);
  test::Process ping(site.args(ping_vendor, Site::id("ping", ping_vendor), "ping",
                               {"--set", "count=20", "--set", "discovery_timeout_s=30"}),
                     {}, true);
  const int rc = ping.wait(seconds(60)).value_or(-1);
  ping.drain();
  const std::string out = ping.output();
  pong.drain();
  EXPECT_EQ(rc, 0) << out << "\npong:\n" << pong.output();
  EXPECT_NE(out.find("received 20 lost 0"), std::string::npos) << out;
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecurePair,
                         ::testing::Combine(::testing::ValuesIn(kVendors),
                                            ::testing::ValuesIn(kVendors)),
                         PairName);

class SecureVendor : public ::testing::TestWithParam<const char*> {};

// A participant without certificates, and one with a certificate of another CA, on the same domain
// and topics: in the time a member of the deployment discovers the pong's endpoints and gets its
// answers, they discover none of them and get no answer.
TEST_P(SecureVendor, StrangersDiscoverNothingAndReachNoOne) {
  const std::string v = GetParam();
  auto& site = Site::get();
  test::Process pong(site.args(v, Site::id("pong", v), "pong"), {}, true);
  auto plain = [&](std::vector<std::string> a) {
    for (size_t i = 0; i + 1 < a.size(); ++i)
      if (a[i + 1] == "dds.security.enabled=true") a[i + 1] = "dds.security.enabled=false";
    return a;
  };
  auto foreign = [&](std::vector<std::string> a) {
    for (auto& x : a)
      if (x == "dds.security.directory=" + site.dir())
        x = "dds.security.directory=" + site.other_dir();
    return a;
  };
  const std::vector<std::string> ping_set = {"--set", "count=5", "--set",
                                             "discovery_timeout_s=120"};
  const std::vector<std::string> topics_set = {"--set", "wait_s=8"};
  test::Process stranger_ping(plain(site.args(v, "", "ping", ping_set)), {}, true);
  test::Process foreign_ping(foreign(site.args(v, Site::id("ping", v), "ping", ping_set)), {},
                             true);
  test::Process stranger_topics(plain(site.args(v, "", "topics", topics_set)), {}, true);
  test::Process foreign_topics(foreign(site.args(v, Site::id("topics", v), "topics", topics_set)),
                               {}, true);
  test::Process member_topics(site.args(v, Site::id("topics", v), "topics", topics_set), {}, true);
  test::Process member_ping(site.args(v, Site::id("ping", v), "ping",
                                      {"--set", "count=20", "--set", "discovery_timeout_s=60"}),
                            {}, true);
  ASSERT_EQ(member_ping.wait(seconds(90)).value_or(-1), 0)
      << (member_ping.drain(), member_ping.output()) << "\npong:\n"
      << (pong.drain(), pong.output());
  for (auto* t : {&member_topics, &stranger_topics, &foreign_topics}) {
    ASSERT_EQ(t->wait(seconds(60)).value_or(-1), 0) << (t->drain(), t->output());
    t->drain();
  }
  // `mimic topics` lines: "<topic> <type> writers: [a,b] readers: [c]"; only the pong reads
  // mimic/probe/ping and writes mimic/probe/pong (the strangers' own pings write the former)
  auto who = [](const std::string& out, const std::string& topic, const std::string& side) {
    const auto at = out.find(test::topic_namespace() + "/" + topic + " ");
    if (at == std::string::npos) return std::string("(topic not listed)");
    const auto line = out.substr(at, out.find('\n', at) - at);
    const auto from = line.find(side + ": [") + side.size() + 3;
    return line.substr(from, line.find(']', from) - from);
  };
  EXPECT_NE(who(member_topics.output(), "mimic/probe/ping", "readers").find("pong"),
            std::string::npos)
      << "a member discovers the pong's reader within the window:\n"
      << member_topics.output();
  for (auto* t : {&stranger_topics, &foreign_topics}) {
    const std::string readers = who(t->output(), "mimic/probe/ping", "readers");
    EXPECT_TRUE(readers.empty() || readers == "(topic not listed)")
        << "discovered the pong's reader:\n"
        << t->output();
    const std::string writers = who(t->output(), "mimic/probe/pong", "writers");
    EXPECT_TRUE(writers.empty() || writers == "(topic not listed)")
        << "discovered the pong's writer:\n"
        << t->output();
  }
  // the pings of both have been going out the whole time; neither found the pong
  for (auto* p : {&stranger_ping, &foreign_ping}) {
    p->drain();
    EXPECT_FALSE(p->wait(milliseconds(0)).has_value()) << p->output();
    EXPECT_EQ(p->output().find("pong found"), std::string::npos) << p->output();
  }
  std::printf("an unauthenticated participant sees:\n%s", stranger_topics.output().c_str());
}

// A process writing robot/joint_command (or safety/estop with tag "estop") as `identity`.
std::unique_ptr<test::Process> secure_writer(const std::string& vendor, const std::string& dir,
                                             const std::string& identity, const std::string& tag) {
  return std::make_unique<test::Process>(
      std::vector<std::string>{SECURE_WRITER_EXE, vendor, std::to_string(Site::get().domain()),
                               test::topic_namespace(), dir, identity, tag},
      std::vector<std::string>{}, true);
}

// The observer role reads the robot's state but may not command it: the local access control
// refuses the writer, with the reason; an operator may not touch the e-stop (engage or reset are
// the estop role's); the safety role may command.
TEST_P(SecureVendor, RolesDecideWhoMayWrite) {
  const std::string v = GetParam();
  auto& site = Site::get();
  auto observer = dds::Participant::create(site.config(v, Site::id("monitor", v)), "monitor");
  ASSERT_TRUE(observer) << observer.error().message;
  EXPECT_NO_THROW(
      (void)(*observer)->reader<msg::JointState>("robot/joint_state", dds::Qos::sensor_stream()));
  const std::string ns = test::topic_namespace();
  const std::tuple<std::string, std::string, std::string> refused[] = {
      {"monitor", "commands", "may not publish '" + ns + "/robot/joint_command'"},
      {"retargeter", "estop", "may not publish '" + ns + "/safety/estop'"}};
  for (const auto& [identity, tag, reason] : refused) {
    auto p = secure_writer(v, site.dir(), Site::id(identity, v), tag);
    ASSERT_EQ(p->wait(seconds(30)).value_or(-1), 3) << identity << "\n" << p->output();
    p->drain();
    EXPECT_NE(p->output().find(reason), std::string::npos) << p->output();
  }
  for (const auto& [identity, tag] :
       {std::pair<std::string, std::string>{"safety_filter", "cmd"}, {"safety_estop", "estop"}}) {
    auto p = secure_writer(v, site.dir(), Site::id(identity, v), tag);
    EXPECT_TRUE(p->wait_for_line("writer ready", milliseconds(30000))) << identity << "\n"
                                                                       << p->output();
  }
}

// A participant that forges its permissions (its own "permissions CA" signs a grant to write
// robot/joint_command, with a real identity certificate of the deployment): its local checks pass,
// but the robot side verifies permissions against the deployment's permissions CA and takes
// nothing from it, while the real safety filter's commands arrive.
TEST_P(SecureVendor, ForgedPermissionsReachNoReader) {
  const std::string v = GetParam();
  auto& site = Site::get();
  test::TempDir forged_tmp("mimic-forged");
  const std::string forged = forged_tmp.path() + "/site";
  // the forger's own deployment issues "monitor" with the safety role
  auto [rc, out] =
      run_cli({"security", "init", forged, "--no-identities", "--domains",
               std::to_string(site.domain()), "--topic-namespace", test::topic_namespace()});
  ASSERT_EQ(rc, 0) << out;
  std::tie(rc, out) = run_cli(
      {"security", "issue", forged, Site::id("monitor", v), "--role", "safety", "--vendor", v});
  ASSERT_EQ(rc, 0) << out;
  // ... and keeps the real identity CA, CRL, certificate and key of the deployment's monitor
  const std::string real_id = site.dir() + "/identities/" + Site::id("monitor", v);
  const std::string forged_id = forged + "/identities/" + Site::id("monitor", v);
  for (const char* f : {"/public/identity_ca.pem", "/public/crl.pem"})
    fs::copy_file(site.dir() + f, forged + f, fs::copy_options::overwrite_existing);
  for (const char* f : {"/cert.pem", "/key.pem"})
    fs::copy_file(real_id + f, forged_id + f, fs::copy_options::overwrite_existing);
  // (the subject, so the forged grant's, depends only on name, organisation and vendor)
  fs::permissions(forged_id + "/key.pem", fs::perms::owner_read | fs::perms::owner_write);

  auto robot = dds::Participant::create(site.config(v, Site::id("robot_adapter", v)), "robot");
  ASSERT_TRUE(robot) << robot.error().message;
  auto commands =
      (*robot)->reader<msg::JointCommand>("robot/joint_command", dds::Qos::sensor_stream());
  auto writer = [&](const std::string& dir, const std::string& identity, const std::string& tag) {
    return secure_writer(v, dir, identity, tag);
  };
  auto forger = writer(forged, Site::id("monitor", v), "forged");
  ASSERT_TRUE(forger->wait_for_line("writer ready", milliseconds(30000)))
      << "the forged files pass the forger's own checks:\n"
      << forger->output();
  auto real = writer(site.dir(), Site::id("safety_filter", v), "real");
  uint64_t real_seen = 0, forged_seen = 0;
  ASSERT_TRUE(test::eventually(
      [&] {
        for (auto& m : commands->take_all()) (m.robot() == "real" ? real_seen : forged_seen)++;
        return real_seen >= 50;
      },
      seconds(60), milliseconds(20)))
      << "the real safety filter's commands did not arrive\n"
      << (real->drain(), real->output());
  EXPECT_EQ(forged_seen, 0u) << "the robot took commands from a forged grant";
  // and the observer with its real permissions is refused at creation, naming the reason
  auto honest = writer(site.dir(), Site::id("monitor", v), "observer");
  ASSERT_EQ(honest->wait(seconds(30)).value_or(-1), 3) << honest->output();
  honest->drain();
  EXPECT_NE(honest->output().find("may not publish '" + test::topic_namespace() +
                                  "/robot/joint_command'"),
            std::string::npos)
      << honest->output();
}

// Files that do not verify are a start-up error (exit 3) naming the file and the reason.
TEST_P(SecureVendor, BadFilesAreStartUpErrors) {
  const std::string v = GetParam();
  auto& site = Site::get();
  const std::string expired = "expired_" + v;
  auto [rc, out] = run_cli({"security", "issue", site.dir(), expired, "--role", "probe", "--days",
                            "1", "--backdate-days", "5", "--vendor", v});
  ASSERT_EQ(rc, 0) << out;
  test::Process p(site.args(v, expired, "pong"), {}, true);
  ASSERT_EQ(p.wait(seconds(30)).value_or(-1), 3);
  p.drain();
  EXPECT_NE(p.output().find(expired + "/cert.pem"), std::string::npos) << p.output();
  EXPECT_NE(p.output().find("expired"), std::string::npos) << p.output();

  test::Process missing(site.args(v, "nobody", "pong"), {}, true);
  ASSERT_EQ(missing.wait(seconds(30)).value_or(-1), 3);
  missing.drain();
  EXPECT_NE(missing.output().find("identities/nobody/cert.pem"), std::string::npos)
      << missing.output();
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecureVendor, ::testing::ValuesIn(kVendors));

}  // namespace
}  // namespace mimic
