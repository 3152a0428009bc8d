#include <gtest/gtest.h>

#include "mimic/core/config.hpp"
#include "mimic/core/runtime.hpp"

namespace mimic {
namespace {

struct Sample {
  int port = 9763;
  double gain = 1.5;
  std::string mode = "full";
  std::vector<std::string> names{"a"};
  std::map<std::string, double> per_joint;
  dds::DdsConfig dds;
  template <class V>
  void visit(V& v) {
    v("port", port, "UDP port", config::Range{1, 65535});
    v("gain", gain, "gain", config::Range{0, 10});
    v("mode", mode, "mode", config::OneOf{{"full", "gamepad"}});
    v("names", names, "names");
    v("per_joint", per_joint, "per-joint values", config::Range{0, 2});
    v.section("dds", dds);
  }
};

std::string error_of(Sample& sut, const std::string& yaml) {
  try {
    config::apply_yaml(sut, YAML::Load(yaml));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTest, YamlOverlaysDefaultsAndKeepsTheRest) {
  Sample sut;
  config::apply_yaml(sut, YAML::Load("port: 1234\ndds: {domain_id: 7, peers: [10.0.0.2]}"));
  EXPECT_EQ(sut.port, 1234);
  EXPECT_DOUBLE_EQ(sut.gain, 1.5);
  EXPECT_EQ(sut.dds.domain_id, 7);
  EXPECT_EQ(sut.dds.peers, std::vector<std::string>{"10.0.0.2"});
  EXPECT_EQ(sut.dds.interfaces, std::vector<std::string>{"lo"});
}

TEST(ConfigTest, UnknownKeyIsAnErrorThatNamesIt) {
  Sample sut;
  EXPECT_EQ(error_of(sut, "prot: 1"), "unknown config key 'prot'");
  EXPECT_EQ(error_of(sut, "dds: {domian_id: 1}"), "unknown config key 'dds.domian_id'");
}

TEST(ConfigTest, OutOfRangeValueIsAnErrorThatNamesIt) {
  Sample sut;
  EXPECT_EQ(error_of(sut, "port: 70000"), "port: 70000 is outside 1..65535");
  EXPECT_EQ(error_of(sut, "dds: {domain_id: 233}"), "dds.domain_id: 233 is outside 0..232");
  EXPECT_EQ(error_of(sut, "mode: walk"), "mode: 'walk' is not one of full, gamepad");
  EXPECT_EQ(sut.port, 9763) << "a rejected value must not be applied";
}

TEST(ConfigTest, WrongTypeAndNonFiniteNumbersAreRejected) {
  Sample sut;
  EXPECT_NE(error_of(sut, "port: many").find("port: cannot read"), std::string::npos);
  EXPECT_EQ(error_of(sut, "gain: .nan"), "gain: must be a finite number");
  EXPECT_EQ(error_of(sut, "dds: 3"), "dds: expected a map of keys");
}

TEST(ConfigTest, SetAssignmentBuildsNestedOverlay) {
  Sample sut;
  config::apply_yaml(sut, config::parse_set("dds.domain_id=12"));
  config::apply_yaml(sut, config::parse_set("names=[x, y]"));
  config::apply_yaml(sut, config::parse_set("mode=gamepad"));
  EXPECT_EQ(sut.dds.domain_id, 12);
  EXPECT_EQ(sut.names, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(sut.mode, "gamepad");
  EXPECT_THROW(config::parse_set("novalue"), config::ConfigError);
  EXPECT_THROW(config::parse_set("a..b=1"), config::ConfigError);
}

TEST(ConfigTest, MapsOfNumbersAreReadCheckedPerKeyAndPrinted) {
  Sample sut;
  config::apply_yaml(sut, YAML::Load("per_joint: {LHand: 1.5, HeadYaw: 0.25}"));
  EXPECT_EQ(sut.per_joint, (std::map<std::string, double>{{"HeadYaw", 0.25}, {"LHand", 1.5}}));
  config::apply_yaml(sut, config::parse_set("per_joint={RHand: 1}"));
  EXPECT_EQ(sut.per_joint, (std::map<std::string, double>{{"RHand", 1.0}})) << "a map is replaced";
  EXPECT_EQ(error_of(sut, "per_joint: {LHand: 3}"), "per_joint.LHand: 3 is outside 0..2");
  EXPECT_EQ(error_of(sut, "per_joint: [LHand=1]"), "per_joint: cannot read '[LHand=1]' as a map");
  EXPECT_NE(config::to_yaml(sut).find("per_joint: {RHand: 1}"), std::string::npos)
      << config::to_yaml(sut);
}

TEST(ConfigTest, PrintedConfigReadsBackToTheSameValues) {
  Sample a;
  a.port = 42;
  a.per_joint = {{"LHand", 0.5}};
  a.dds.peers = {"1.2.3.4", "5.6.7.8"};
  Sample b;
  config::apply_yaml(b, YAML::Load(config::to_yaml(a)));
  EXPECT_EQ(b.port, 42);
  EXPECT_EQ(b.dds.peers, a.dds.peers);
  EXPECT_EQ(b.per_joint, a.per_joint);
  EXPECT_EQ(config::to_yaml(a), config::to_yaml(b));
}

TEST(QosTest, ProfilesAreNamedAndDistinct) {
  EXPECT_EQ(dds::Qos::by_name("command")->reliability, dds::Qos::Reliability::reliable);
  EXPECT_EQ(dds::Qos::by_name("state_latched")->durability, dds::Qos::Durability::transient_local);
  EXPECT_EQ(dds::Qos::by_name("video")->depth, 1);
  EXPECT_FALSE(dds::Qos::by_name("fastest"));
}

TEST(VendorTest, VendorComesFromConfigOrEnvironment) {
  dds::DdsConfig sut;
  sut.vendor = "cyclone";
  EXPECT_EQ(dds::resolve_vendor(sut), dds::Vendor::cyclone);
  sut.vendor = "auto";
  setenv("MIMIC_DDS", "cyclone", 1);
  EXPECT_EQ(dds::resolve_vendor(sut), dds::Vendor::cyclone);
  setenv("MIMIC_DDS", "opendds", 1);
  EXPECT_THROW(dds::resolve_vendor(sut), StartError);
  unsetenv("MIMIC_DDS");
  EXPECT_EQ(dds::resolve_vendor(sut), dds::Vendor::fast);
}

}  // namespace
}  // namespace mimic
