// mimic_train as a real process on generated dataset files: model, report and PNGs written;
// clear errors and exit codes on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mimic/learning/io.hpp"
#include "mimic/learning/predictor.hpp"
#include "process.hpp"
#include "synthetic.hpp"

namespace mimic::learning {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimic_train_cli_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs mimic_train with args; returns the exit code and the merged stdout/stderr.
  std::pair<int, std::string> run(std::vector<std::string> args) {
    args.insert(args.begin(), MIMIC_TRAIN_EXE);
    mimic::test::Process p(args, {}, /*merge_stderr=*/true);
    EXPECT_TRUE(p.started());
    const auto rc = p.wait(120s);
    EXPECT_TRUE(rc.has_value()) << "mimic_train did not finish";
    return {rc.value_or(-1), p.output()};
  }
  fs::path dir_;
};

TEST_F(CliTest, TrainsFromMergedDatasetsAndWritesModelReportAndPlots) {
  // Two per-motion dataset files, as the calibration session writes them (seed 000 merges).
  const auto all = test::robot_dataset(3, 4, 5, 40);
  Dataset a = all, b = all;
  a.motions.clear();
  b.motions.clear();
  for (const auto& m : all.motions) (m.name < "motion2" ? a : b).motions.push_back(m);
  ASSERT_TRUE(save_dataset(dir_ / "a.pb", a));
  ASSERT_TRUE(save_dataset(dir_ / "b.pb", b));

  const auto [rc, out] = run(
      {"--dataset", (dir_ / "a.pb").string(), "--dataset", (dir_ / "b.pb").string(), "--trainer",
       "both", "--heldout", "0.2", "--model-out", (dir_ / "model.pb").string(), "--plots-dir",
       (dir_ / "plots").string(), "--report-json", (dir_ / "report.json").string()});
  ASSERT_EQ(rc, 0) << out;
  // Progress: one line per network.
  EXPECT_NE(out.find("[  1/6]"), std::string::npos) << out;
  EXPECT_NE(out.find("[  6/6]"), std::string::npos) << out;

  auto model = load_model(dir_ / "model.pb");
  ASSERT_TRUE(model) << model.error().message;
  EXPECT_EQ(model->robot, "synthetic16");
  ASSERT_EQ(model->joints.size(), 3u);
  for (const auto& j : model->joints) {
    EXPECT_EQ(j.hidden, 20u);
    EXPECT_EQ(j.inputs.size(), 3u);
    ASSERT_TRUE(j.report.heldout_error_pct.has_value());
    EXPECT_LT(*j.report.heldout_error_pct, 5.55);  // the paper's mean error
  }
  // The model runs at run time on the dataset's feature vectors.
  auto pred = ModelPredictor::create(*model, all.feature_names);
  ASSERT_TRUE(pred) << pred.error().message;
  std::vector<double> joints(3);
  EXPECT_EQ(pred->predict(all.motions[0].samples[5].features, joints), 3u);

  std::ifstream rj(dir_ / "report.json");
  const auto report = nlohmann::json::parse(rj);
  EXPECT_EQ(report["robot"], "synthetic16");
  EXPECT_EQ(report["heldout_motions"], 4);  // the last repetition of each of 4 motions
  ASSERT_EQ(report["joints"].size(), 6u);   // 3 joints x (pso, lm)
  ASSERT_EQ(report["summary"].size(), 2u);
  for (const auto& row : report["joints"]) {
    EXPECT_TRUE(row["heldout_error_pct"].is_number());
    EXPECT_GT(row["evaluations"].get<int>(), 0);
  }

  for (const auto& j : all.joint_names) {
    const auto png = dir_ / "plots" / (j + ".png");
    ASSERT_TRUE(fs::exists(png)) << png;
    const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << png;
    EXPECT_EQ(img.cols, 1000);
    EXPECT_EQ(img.rows, 420);
    int background = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        if (img.at<cv::Vec3b>(y, x) == cv::Vec3b(255, 255, 255)) ++background;
    EXPECT_LT(background, img.rows * img.cols * 95 / 100) << png;
    EXPECT_GT(background, img.rows * img.cols / 2) << png;
  }
}

TEST_F(CliTest, WindowAndInputsOptions) {
  ASSERT_TRUE(save_dataset(dir_ / "f.pb", test::function_dataset(2, 3, 30)));
  const auto [rc, out] = run({"--dataset", (dir_ / "f.pb").string(), "--trainer", "lm", "--window",
                              "3", "--hidden", "8", "--inputs", "a=x", "--heldout", "motion1#2",
                              "--model-out", (dir_ / "m.pb").string(), "--quiet"});
  ASSERT_EQ(rc, 0) << out;
  auto m = load_model(dir_ / "m.pb");
  ASSERT_TRUE(m);
  ASSERT_EQ(m->joints.size(), 1u);
  EXPECT_EQ(m->joints[0].inputs, (std::vector<std::string>{"x"}));
  EXPECT_EQ(m->joints[0].window, 3u);
  EXPECT_EQ(m->joints[0].hidden, 8u);
  EXPECT_EQ(m->joints[0].trainer, "lm");
  EXPECT_EQ(out.find("[  1/1]"), std::string::npos);  // --quiet
}

TEST_F(CliTest, BadFilesGiveClearErrors) {
  std::ofstream(dir_ / "junk.pb") << "this is not a dataset";
  auto [rc, out] = run({"--dataset", (dir_ / "junk.pb").string()});
  EXPECT_EQ(rc, 3);
  EXPECT_NE(out.find("junk.pb"), std::string::npos) << out;
  EXPECT_NE(out.find("not a"), std::string::npos) << out;

  std::tie(rc, out) = run({"--dataset", (dir_ / "missing.pb").string()});
  EXPECT_EQ(rc, 3);
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;

  // Datasets of two robots do not merge.
  auto d1 = test::function_dataset(1, 2, 10), d2 = d1;
  d2.robot = "other";
  ASSERT_TRUE(save_dataset(dir_ / "d1.pb", d1));
  ASSERT_TRUE(save_dataset(dir_ / "d2.pb", d2));
  std::tie(rc, out) =
      run({"--dataset", (dir_ / "d1.pb").string(), "--dataset", (dir_ / "d2.pb").string()});
  EXPECT_EQ(rc, 3);
  EXPECT_NE(out.find("robot"), std::string::npos) << out;

  // Unwritable outputs.
  std::tie(rc, out) = run({"--dataset", (dir_ / "d1.pb").string(), "--generations", "2",
                           "--model-out", "/nonexistent_dir/m.pb"});
  EXPECT_EQ(rc, 3);
  EXPECT_NE(out.find("/nonexistent_dir/m.pb"), std::string::npos) << out;
}

TEST_F(CliTest, BadArgumentsAndHelp) {
  ASSERT_TRUE(save_dataset(dir_ / "d.pb", test::function_dataset(1, 2, 10)));
  const auto d = (dir_ / "d.pb").string();
  EXPECT_EQ(run({"--dataset", d, "--trainer", "sgd"}).first, 2);
  EXPECT_EQ(run({"--dataset", d, "--hidden", "0"}).first, 2);
  EXPECT_EQ(run({"--dataset", d, "--heldout", "1.5"}).first, 2);
  EXPECT_EQ(run({"--dataset", d, "--joints", "nope"}).first, 2);
  EXPECT_EQ(run({"--dataset", d, "--inputs", "a"}).first, 2);
  EXPECT_EQ(run({"--dataset", d, "--inputs", "a=zz"}).first, 2);
  EXPECT_EQ(run({"--dataset", d, "--heldout", "nope"}).first, 4);  // unknown motion: training fails
  EXPECT_EQ(run({}).first, 2);                                     // --dataset is required
  const auto [rc, out] = run({"--help"});
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("--particles"), std::string::npos);
  EXPECT_NE(out.find("--plots-dir"), std::string::npos);
}

}  // namespace
}  // namespace mimic::learning
