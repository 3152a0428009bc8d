// StepDriver (libs/core, docs/architecture.md "Loops"): where a node's step runs when data arrives,
// through real DDS readers and writers of both vendors. No timing assertions: every wait is on an
// observed condition (eventually), and the bounds are for a broken system only.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "domain.hpp"
#include "eventually.hpp"
#include "mimic/core/dds.hpp"
#include "mimic/core/step_driver.hpp"
#include "mimic/msg/all.hpp"

namespace mimic {
namespace {

using namespace std::chrono_literals;

std::shared_ptr<dds::Participant> participant(const std::string& vendor, const std::string& ns,
                                              const std::string& name) {
  dds::DdsConfig cfg;
  cfg.vendor = vendor;
  cfg.domain_id = test::domain_for(0);
  cfg.topic_namespace = ns;
  auto p = dds::Participant::create(cfg, name);
  if (!p) throw std::runtime_error(p.error().message);
  return *p;
}

// A node in miniature: one reader whose samples the step takes, a node thread calling run(), and a
// record of which thread ran each step.
class Rig {
 public:
  Rig(const std::string& vendor, StepThread thread, const std::string& topic = "probe")
      : ns_("step_driver_" + vendor + "_" + std::to_string(::getpid()) + "_" +
            std::to_string(next_id_++)),
        sub_(participant(vendor, ns_, "sub")),
        pub_(participant(vendor, ns_, "pub")),
        gate_(std::make_shared<StepGate>()) {
    reader_ = sub_->reader<msg::Probe>(topic, dds::Qos::command());
    writer_ = pub_->writer<msg::Probe>(topic, dds::Qos::command());
    driver_.configure(gate_, thread, [this] { return step(); });
    driver_.attach(*reader_);
    EXPECT_TRUE(writer_->wait_for_readers(1, 10s)) << "no discovery";
  }
  ~Rig() {
    gate_->close();  // as the runtime does before the node goes: no step after this
    stop_node_thread();
  }

  void start_node_thread(int64_t max_wait_ns = 20'000'000) {
    node_thread_ = std::thread([this, max_wait_ns] {
      node_id_ = std::this_thread::get_id();
      node_started_.store(true);
      while (!stop_.load()) {
        try {
          driver_.run(max_wait_ns);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex_);
          rethrown_ = e.what();
        }
      }
    });
    ASSERT_TRUE(test::eventually([&] { return node_started_.load(); }, 10s));
  }
  void stop_node_thread() {
    stop_.store(true);
    if (node_thread_.joinable()) node_thread_.join();
  }
  void write(uint64_t id) {
    msg::Probe p;
    p.id(id);
    writer_->write(p);
  }

  // step body: takes everything, remembers the thread
  int64_t step() {
    msg::Probe p;
    while (reader_->take_next(p)) {
      if (p.id() == throw_on_)
        throw std::runtime_error("step failed on sample " + std::to_string(p.id()));
      taken_.fetch_add(1);
      last_id_.store(p.id());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    threads_.insert(std::this_thread::get_id());
    return mono_now_ns() + step_period_ns_;
  }
  std::set<std::thread::id> step_threads() {
    std::lock_guard<std::mutex> lock(mutex_);
    return threads_;
  }
  std::string rethrown() {
    std::lock_guard<std::mutex> lock(mutex_);
    return rethrown_;
  }

  std::string ns_;
  std::shared_ptr<dds::Participant> sub_, pub_;
  std::shared_ptr<StepGate> gate_;
  std::unique_ptr<dds::Reader<msg::Probe>> reader_;
  std::unique_ptr<dds::Writer<msg::Probe>> writer_;
  StepDriver driver_;
  std::thread node_thread_;
  std::thread::id node_id_;
  std::atomic<bool> node_started_{false}, stop_{false};
  std::atomic<uint64_t> taken_{0}, last_id_{0};
  uint64_t throw_on_ = UINT64_MAX;
  int64_t step_period_ns_ = 1'000'000'000;  // periodic duties: rarely
  std::mutex mutex_;
  std::set<std::thread::id> threads_;
  std::string rethrown_;
  static inline std::atomic<int> next_id_{0};
};

class StepDriverTest : public ::testing::TestWithParam<std::string> {};

TEST_P(StepDriverTest, DdsModeRunsTheStepOnTheThreadThatDeliveredTheSample) {
  Rig rig(GetParam(), StepThread::dds);
  rig.start_node_thread();
  ASSERT_TRUE(test::eventually([&] { return rig.driver_.node_steps() >= 1; }, 10s));
  // one sample at a time, each taken before the next is written (nothing is collapsed)
  std::thread writer([&] {
    for (uint64_t i = 1; i <= 50; ++i) {
      rig.write(i);
      test::eventually([&] { return rig.taken_.load() >= i; }, 5s);
    }
  });
  writer.join();
  EXPECT_EQ(rig.taken_.load(), 50u);
  EXPECT_GT(rig.driver_.dds_steps(), 0u) << "no step ran on a delivery thread";
  const auto threads = rig.step_threads();
  EXPECT_GE(threads.size(), 2u) << "steps ran on the node thread only";
  EXPECT_EQ(rig.driver_.thread(), StepThread::dds);
}

TEST_P(StepDriverTest, NodeModeRunsEveryStepOnTheNodeThread) {
  Rig rig(GetParam(), StepThread::node);
  rig.start_node_thread();
  for (uint64_t i = 1; i <= 20; ++i) {
    rig.write(i);
    ASSERT_TRUE(test::eventually([&] { return rig.taken_.load() >= i; }, 10s)) << "sample " << i;
  }
  EXPECT_EQ(rig.driver_.dds_steps(), 0u);
  const auto threads = rig.step_threads();
  ASSERT_EQ(threads.size(), 1u);
  EXPECT_EQ(*threads.begin(), rig.node_id_);
}

TEST_P(StepDriverTest, NoStepRunsOnADeliveryThreadBeforeTheNodeThreadsFirstRun) {
  Rig rig(GetParam(), StepThread::dds);
  rig.write(1);
  ASSERT_TRUE(test::eventually([&] { return rig.reader_->wait(1ms); }, 10s))
      << "the sample never arrived";
  EXPECT_EQ(rig.taken_.load(), 0u) << "a step ran before the node was active";
  EXPECT_EQ(rig.driver_.dds_steps(), 0u);
  rig.start_node_thread();
  EXPECT_TRUE(test::eventually([&] { return rig.taken_.load() == 1; }, 10s));
}

TEST_P(StepDriverTest, NoStepRunsOnAnyThreadAfterTheGateIsClosed) {
  Rig rig(GetParam(), StepThread::dds);
  rig.start_node_thread(1'000'000);
  rig.write(1);
  ASSERT_TRUE(test::eventually([&] { return rig.taken_.load() == 1; }, 10s));
  rig.gate_->close();
  const uint64_t dds_steps = rig.driver_.dds_steps(), node_steps = rig.driver_.node_steps();
  for (uint64_t i = 2; i <= 5; ++i) rig.write(i);
  // the samples arrive (the reader has them) but nobody takes them
  ASSERT_TRUE(test::eventually([&] { return rig.reader_->wait(1ms); }, 10s));
  rig.stop_node_thread();  // many run() calls happened meanwhile (1 ms waits)
  EXPECT_EQ(rig.taken_.load(), 1u);
  EXPECT_EQ(rig.driver_.dds_steps(), dds_steps);
  EXPECT_EQ(rig.driver_.node_steps(), node_steps);
}

TEST_P(StepDriverTest, AStepThatThrowsOnADeliveryThreadRethrowsOnTheNodeThread) {
  Rig rig(GetParam(), StepThread::dds);
  rig.throw_on_ = 3;
  rig.start_node_thread();
  ASSERT_TRUE(test::eventually([&] { return rig.driver_.node_steps() >= 1; }, 10s));
  for (uint64_t i = 1; i <= 3; ++i) rig.write(i);
  ASSERT_TRUE(test::eventually([&] { return !rig.rethrown().empty(); }, 10s))
      << "the fault never reached the node thread";
  EXPECT_EQ(rig.rethrown(), "step failed on sample 3");
}

// Two readers on two delivery paths, two writers at full speed and a node thread whose own steps
// compete for the gate every 100 us: every last sample is taken (keep-last: the newest always
// arrives), nothing deadlocks, and the process shuts down cleanly.
TEST_P(StepDriverTest, ConcurrentDeliveriesAndNodeStepsNeitherDeadlockNorLoseTheNewestSample) {
  Rig rig(GetParam(), StepThread::dds);
  auto reader2 = rig.sub_->reader<msg::Probe>("probe2", dds::Qos::sensor_stream());
  auto writer2 = rig.pub_->writer<msg::Probe>("probe2", dds::Qos::sensor_stream());
  std::atomic<uint64_t> last2{0};
  rig.driver_.attach(*reader2);
  ASSERT_TRUE(writer2->wait_for_readers(1, 10s));
  rig.step_period_ns_ = 100'000;
  rig.start_node_thread(100'000);
  constexpr uint64_t kN = 3000;
  std::thread w1([&] {
    for (uint64_t i = 1; i <= kN; ++i) rig.write(i);
  });
  std::thread w2([&] {
    msg::Probe p;
    for (uint64_t i = 1; i <= kN; ++i) {
      p.id(i);
      writer2->write(p);
    }
  });
  w1.join();
  w2.join();
  // the second reader is drained by a step of its own: poll it on the node's gate. Its topic is
  // best effort: a burst sent before the reader side matched the writer is lost, so the newest
  // sample is written again until it is taken (newest wins)
  EXPECT_TRUE(test::eventually(
      [&] {
        std::lock_guard<std::mutex> lock(rig.gate_->mutex());
        msg::Probe p;
        while (reader2->take_next(p)) last2.store(p.id());
        if (last2.load() == kN) return true;
        p.id(kN);
        writer2->write(p);
        return false;
      },
      20s))
      << "probe2: last taken " << last2.load();
  EXPECT_TRUE(test::eventually([&] { return rig.last_id_.load() == kN; }, 20s))
      << "probe: last taken " << rig.last_id_.load();
  rig.gate_->close();
  rig.stop_node_thread();
  EXPECT_GT(rig.driver_.dds_steps(), 0u);
  EXPECT_GT(rig.driver_.node_steps(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Vendors, StepDriverTest, ::testing::Values("fast", "cyclone"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace mimic
