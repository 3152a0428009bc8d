// A whole calibration session through real processes: robot_adapter (kinematic NAO) <-
// safety_filter <- `mimic calibrate` (robot-led example movements, speech, countdown), with
// mimic_sim_operator imitating the robot with a different body, a lag, amplitude errors and noise
// (tools/sim_operator/src/human_model.hpp). The learned mapping's held-out error per joint, PSO
// vs Levenberg-Marquardt, is reported against seed 000's 5.55 %; then the retargeter runs the
// learned model and stays within the URDF limits.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "mimic/robot_model/profile.hpp"
#include "operator.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

std::vector<std::string> args(const std::string& exe, const std::string& name,
                              std::vector<std::string> extra = {}) {
  return test::named_node_args(exe, name, test::domain_for(), std::move(extra));
}

TEST(CalibrationTest, SimulatedOperatorSessionTrainsAModelTheRetargeterUses) {
  const fs::path out =
      fs::temp_directory_path() / ("mimic_calibration_" + std::to_string(getpid()));
  fs::remove_all(out);
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  test::Process adapter(
      args(ROBOT_ADAPTER_EXE, "adapter",
           {"--set", "backend=kinematic", "--set", "speech_dir=" + (out / "speech").string()}));
  test::Process safety(args(SAFETY_FILTER_EXE, "safety"));
  ASSERT_TRUE(probe.wait_health(
      "adapter", [](const msg::Health& h) { return h.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(30000)));
  ASSERT_TRUE(probe.wait_health(
      "safety", [](const msg::Health& h) { return h.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(30000)));
  const auto enabled =
      test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "enable");  // the operator's enable
  ASSERT_TRUE(enabled.ok()) << enabled.output;
  // the simulated operator: 0.2 s behind, gains within +-15 %, 4 deg neutral offsets, 1.5 deg noise
  test::Process op(args(SIM_OPERATOR_EXE, "operator",
                        {"--set", "lag_s=0.2", "--set", "amplitude_error=0.15", "--set",
                         "offset_deg=4", "--set", "noise_deg=1.5"}));
  auto calibrate_args = [](std::vector<std::string> a) {
    a.insert(a.begin() + 1, "calibrate");  // mimic calibrate ...
    return a;
  };
  test::Process calibrate(calibrate_args(args(
      MIMIC_EXE, "calibrate",
      {"--set", "out_dir=" + out.string(), "--set", "speed=3", "--set", "repetitions=5", "--set",
       "sample_rate_hz=20", "--set", "announce_s=0.3", "--set", "countdown_s=0.1", "--set",
       "move_s=0.5", "--set", "trainers=[pso, lm]", "--set", "heldout_fraction=0.2"})));
  // a bound for a hung session, inside ctest's 400 s: the session plus training took 115 s of a
  // release build under a 2-process CPU hog, and a sanitizer build runs it several times slower
  const auto code = calibrate.wait(milliseconds(380000));
  ASSERT_TRUE(code) << calibrate.output();
  ASSERT_EQ(*code, 0) << calibrate.output();
  const std::string& log = calibrate.output();
  EXPECT_NE(log.find("[1/13] arms_forward"), std::string::npos);
  EXPECT_NE(log.find("repetition 5/5"), std::string::npos);
  for (const char* f : {"dataset.pb", "model.pb", "report.json", "report.txt",
                        "retarget_learned.yaml", "plots/LShoulderPitch.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // the report: every learned joint, both trainers, held-out error as % of the joint's range
  std::ifstream rf(out / "report.json");
  const auto report = nlohmann::json::parse(rf);
  std::map<std::string, double> mean;
  for (const auto& s : report["summary"])
    mean[s["trainer"].get<std::string>()] = s["mean_heldout_error_pct"].get<double>();
  ASSERT_EQ(mean.size(), 2u);
  size_t rows = 0;
  std::string table;
  for (const auto& r : report["joints"]) {
    ++rows;
    table += r["joint"].get<std::string>() + " " + r["trainer"].get<std::string>() + " " +
             std::to_string(r["heldout_error_pct"].get<double>()) + "\n";
  }
  EXPECT_EQ(rows, 32u);  // 16 joints x 2 trainers
  std::printf("held-out mean error: pso %.2f %%, lm %.2f %% of joint range (seed 000: 5.55 %%)\n%s",
              mean["pso"], mean["lm"], table.c_str());
  // the simulated operator is worse than a careful human (lag, gains, noise): allow twice the paper
  EXPECT_LT(mean["pso"], 11.1);
  EXPECT_LT(mean["lm"], 11.1);
  // the robot announced every motion (espeak-ng WAV files when there is no audio device)
  // and the retargeter runs the learned model, within the URDF limits
  auto targets = probe.participant->reader<msg::JointTarget>(
      "robot/joint_target",
      dds::Qos{"probe", dds::Qos::Reliability::best_effort, dds::Qos::Durability::volatile_, 4096});
  test::Process rt(args(RETARGETER_EXE, "rt_learned",
                        {"--set", "mapping_file=" + (out / "retarget_learned.yaml").string(),
                         "--set", "blend_time_s=0.2"}));
  auto profile = *robot_model::RobotProfile::load_by_id("nao_v5");
  // the retargeter loads the model and matches first (seconds under a sanitizer): targets are
  // counted until more than 50 came, not over a fixed window from its start
  ASSERT_TRUE(probe.wait_health(
      "rt_learned", [](const msg::Health& h) { return h.state() == msg::LIFECYCLE_ACTIVE; },
      milliseconds(60000)))
      << rt.output();
  size_t n = 0, violations = 0;
  test::eventually(
      [&] {
        targets->wait(milliseconds(50));
        for (auto& t : targets->take_all()) {
          ++n;
          for (size_t k = 0; k < t.names().size(); ++k) {
            const auto& j = profile.joints()[*profile.index(t.names()[k])];
            if (!(t.positions()[k] >= j.lower_rad && t.positions()[k] <= j.upper_rad)) ++violations;
          }
        }
        return n > 50;
      },
      milliseconds(60000), milliseconds(0));
  EXPECT_GT(n, 50u) << rt.output();
  EXPECT_EQ(violations, 0u);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mimic
