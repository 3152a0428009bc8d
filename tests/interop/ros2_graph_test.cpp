// dds.ros2_graph: a mimic process announces itself as ROS 2 Humble's rmw layers do, so ROS 2's
// graph (`ros2 node list`) lists it: its participant carries "enclave=/;" as USER_DATA, and it
// publishes an rmw_dds_common ParticipantEntitiesInfo on "ros_discovery_info" (reliable, transient
// local) whose gid is its participant GUID and whose one node, named after the process in the
// namespace "/<dds.topic_namespace>", lists its readers' and writers' GIDs. Observed from another
// process of the other (and the same) vendor, the way a ROS 2 node would read it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <set>

#include "domain.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/msg/all.hpp"
#include "process.hpp"
#include "test_env.hpp"

#ifndef MIMIC_CLI_EXE
#error "MIMIC_CLI_EXE must be defined"
#endif

namespace mimic {
namespace {

using std::chrono::milliseconds;
using Info = rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_;

std::string hex(const uint8_t* p, size_t n) {
  std::string s;
  char b[3];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
  }
  return s;
}

// `mimic pong` on the domain and namespace (the tool's name comes first)
std::vector<std::string> pong_args(const std::string& vendor, int domain, const std::string& ns,
                                   std::vector<std::string> extra) {
  auto a = test::node_args(MIMIC_CLI_EXE, vendor, domain, ns, std::move(extra));
  a.insert(a.begin() + 1, "pong");
  return a;
}

struct Pair {
  const char* node;
  const char* observer;
};

class Ros2GraphTest : public testing::TestWithParam<Pair> {};

TEST_P(Ros2GraphTest, TheProcessIsAnnouncedAsARos2Node) {
  const Pair p = GetParam();
  const int domain = test::domain_for();
  const std::string ns = "graph" + std::to_string(getpid()) + p.node + p.observer;
  dds::DdsConfig cfg;
  cfg.vendor = p.observer;
  cfg.domain_id = domain;
  auto part = dds::Participant::create(cfg, "graph_observer");
  ASSERT_TRUE(part) << part.error().message;
  auto graph = (*part)->reader<Info>(
      "ros_discovery_info",
      dds::Qos{"graph", dds::Qos::Reliability::reliable, dds::Qos::Durability::transient_local, 8});
  test::Process pong(pong_args(p.node, domain, ns, {"--set", "dds.ros2_graph=true"}));
  ASSERT_TRUE(pong.started());
  std::optional<Info> info;
  std::string key;
  const int64_t deadline = mono_now_ns() + 20'000'000'000LL;
  while (mono_now_ns() < deadline) {
    if (graph->wait(milliseconds(50))) {
      for (auto& i : graph->take_all()) {
        // each new endpoint republishes it: wait for the one listing pong's endpoints (probe
        // pong + health writers, probe ping reader)
        if (i.node_entities_info_seq().size() == 1 &&
            i.node_entities_info_seq()[0].node_namespace() == "/" + ns &&
            i.node_entities_info_seq()[0].writer_gid_seq().size() >= 2 &&
            !i.node_entities_info_seq()[0].reader_gid_seq().empty())
          info = i;
      }
    }
    if (info) {
      key = hex(info->gid().data().data(), 12);
      bool seen = false;
      for (const auto& d : (*part)->discovered_participants()) {
        if (d.key != key) continue;
        seen = true;
        EXPECT_EQ(d.user_data, "enclave=/;") << "participant " << d.name;
      }
      if (seen) break;
    }
  }
  ASSERT_TRUE(info.has_value()) << "no ParticipantEntitiesInfo for the namespace /" << ns << "\n"
                                << pong.output();
  const auto& node = info->node_entities_info_seq()[0];
  EXPECT_EQ(node.node_name(), "pong");
  // Humble's GID: the 16-byte GUID, then 8 zero bytes; the participant's entity id is 0x000001c1
  const auto& g = info->gid().data();
  EXPECT_EQ(hex(g.data() + 12, 12), "000001c10000000000000000");
  std::set<std::string> entities;
  for (const auto* seq : {&node.reader_gid_seq(), &node.writer_gid_seq()}) {
    for (const auto& e : *seq) {
      EXPECT_EQ(hex(e.data().data(), 12), key) << "an endpoint of another participant";
      EXPECT_EQ(hex(e.data().data() + 16, 8), "0000000000000000");
      EXPECT_TRUE(entities.insert(hex(e.data().data() + 12, 4)).second) << "listed twice";
    }
  }
  bool found = false;
  for (const auto& d : (*part)->discovered_participants()) found = found || d.key == key;
  EXPECT_TRUE(found) << "the gid is not a participant this observer discovered";
  pong.signal(SIGTERM);
  EXPECT_EQ(pong.wait(milliseconds(10000)), std::optional<int>(0));
}

TEST(Ros2Graph, OffByDefault) {
  const int domain = test::domain_for(1);
  dds::DdsConfig cfg;
  cfg.domain_id = domain;
  auto part = dds::Participant::create(cfg, "graph_observer");
  ASSERT_TRUE(part);
  const std::string ns = "graphoff" + std::to_string(getpid());
  test::Process pong(pong_args("fast", domain, ns, {}));
  ASSERT_TRUE(pong.started());
  // wait until the pong participant is discovered, then look at what it announced
  std::optional<dds::DiscoveredParticipant> seen;
  const int64_t deadline = mono_now_ns() + 20'000'000'000LL;
  while (!seen && mono_now_ns() < deadline) {
    for (const auto& d : (*part)->discovered_participants())
      if (d.name == "pong") seen = d;
    if (!seen) usleep(20000);
  }
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->user_data, "");
  for (const auto& e : (*part)->discovered_endpoints())
    EXPECT_FALSE(e.participant_key == seen->key && e.topic == "ros_discovery_info");
  pong.signal(SIGTERM);
  pong.wait(milliseconds(10000));
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, Ros2GraphTest,
                         testing::Values(Pair{"fast", "cyclone"}, Pair{"cyclone", "fast"},
                                         Pair{"fast", "fast"}, Pair{"cyclone", "cyclone"}),
                         [](const testing::TestParamInfo<Pair>& i) {
                           return std::string(i.param.node) + "_seen_by_" + i.param.observer;
                         });

}  // namespace
}  // namespace mimic
