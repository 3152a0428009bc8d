#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "fit_detail.hpp"  // internals: the SIMD kernel vs the reference
#include "kernel.hpp"
#include "mimic/learning/pipeline.hpp"
#include "mimic/learning/predictor.hpp"
#include "synthetic.hpp"

namespace mimic::learning {
namespace {

// a = 0.8 sin(x) + 0.3 y, the last of 5 repetitions of every motion held out.
TrainResult fit_function(Trainer trainer, uint64_t seed = 1) {
  TrainConfig cfg;
  cfg.trainers = {trainer};
  cfg.fit.seed = seed;
  auto r = train_and_evaluate(test::function_dataset(), {{}, 0.2}, cfg);
  EXPECT_TRUE(r) << (r ? "" : r.error().message);
  return r ? std::move(*r) : TrainResult{};
}

double heldout_pct(const TrainResult& r) {
  return r.model.joints.at(0).report.heldout_error_pct.value_or(1e9);
}

TEST(TrainerTest, PsoFitsASmoothFunctionOnHeldOutMotions) {
  const auto r = fit_function(Trainer::pso);
  ASSERT_EQ(r.model.joints.size(), 1u);
  const auto& j = r.model.joints[0];
  EXPECT_EQ(j.trainer, "pso");
  EXPECT_EQ(j.hidden, 20u);
  EXPECT_EQ(j.report.evaluations, 50u * 51u);  // 50 particles: initial swarm + 50 generations
  EXPECT_EQ(r.report.heldout_motions, 3u);
  EXPECT_LT(heldout_pct(r), 2.0);
  EXPECT_LT(j.report.train_error_pct, 2.0);
}

TEST(TrainerTest, LevenbergMarquardtFitsASmoothFunctionOnHeldOutMotions) {
  const auto r = fit_function(Trainer::lm);
  EXPECT_EQ(r.model.joints.at(0).trainer, "lm");
  EXPECT_LT(heldout_pct(r), 2.0);
  EXPECT_LT(heldout_pct(r), 0.5);  // far better than PSO on this smooth problem
}

TEST(TrainerTest, AdamFitsASmoothFunctionOnHeldOutMotions) {
  const auto r = fit_function(Trainer::adam);
  EXPECT_EQ(r.model.joints.at(0).trainer, "adam");
  EXPECT_LT(heldout_pct(r), 2.0);
}

TEST(TrainerTest, TrainingIsDeterministicForAFixedSeed) {
  for (Trainer t : {Trainer::pso, Trainer::lm, Trainer::adam}) {
    const auto a = fit_function(t, 7);
    const auto b = fit_function(t, 7);
    const auto c = fit_function(t, 8);
    ASSERT_FALSE(a.model.joints.empty());
    EXPECT_EQ(a.model.joints[0].weights, b.model.joints[0].weights) << trainer_name(t);
    EXPECT_EQ(a.model.joints[0].seed, b.model.joints[0].seed);
    EXPECT_NE(a.model.joints[0].weights, c.model.joints[0].weights) << trainer_name(t);
  }
}

TEST(TrainerTest, ResultsDoNotDependOnTheThreadCount) {
  const auto d = test::robot_dataset(4, 3, 3, 30);
  TrainConfig cfg;
  cfg.trainers = {Trainer::pso, Trainer::lm};
  cfg.fit.pso.generations = 10;
  cfg.fit.lm.max_iterations = 5;
  cfg.threads = 1;
  auto one = train(d, cfg);
  cfg.threads = 3;
  std::atomic<size_t> calls{0};
  auto three = train(d, cfg, [&](const JointProgress& p) {
    ++calls;
    EXPECT_EQ(p.total, 8u);
    EXPECT_LE(p.done, 8u);
  });
  ASSERT_TRUE(one && three);
  EXPECT_EQ(calls.load(), 8u);
  ASSERT_EQ(one->size(), 2u);
  for (size_t t = 0; t < 2; ++t) {
    ASSERT_EQ((*one)[t].joints.size(), 4u);
    for (size_t j = 0; j < 4; ++j) {
      EXPECT_EQ((*one)[t].joints[j].joint, d.joint_names[j]);
      EXPECT_EQ((*one)[t].joints[j].weights, (*three)[t].joints[j].weights);
      // The dataset's hint: 3 inputs per joint.
      EXPECT_EQ((*one)[t].joints[j].inputs.size(), 3u);
    }
  }
}

TEST(TrainerTest, WindowedNetworkLearnsALaggedMapping) {
  // The robot follows the operator 2 samples late (a lag seed 004's windowed net can absorb).
  auto d = test::function_dataset();
  for (auto& m : d.motions)
    for (size_t s = m.samples.size(); s-- > 0;) {
      const auto& src = m.samples[s >= 2 ? s - 2 : 0];
      m.samples[s].joints[0] = 0.8 * std::sin(src.features[0]) + 0.3 * src.features[1];
    }
  TrainConfig cfg;
  cfg.trainers = {Trainer::lm};
  auto flat = train_and_evaluate(d, {{}, 0.2}, cfg);
  cfg.window = 3;
  auto windowed = train_and_evaluate(d, {{}, 0.2}, cfg);
  ASSERT_TRUE(flat && windowed);
  EXPECT_EQ(windowed->model.joints[0].input_size(), 6u);
  const double e1 = heldout_pct(*flat), e3 = heldout_pct(*windowed);
  EXPECT_LT(e3, 1.0);
  EXPECT_GT(e1, 3.0 * e3);
}

TEST(TrainerTest, HeldOutErrorIsWhatTheRunTimePredictorProduces) {
  const auto r = fit_function(Trainer::lm);
  auto pred = ModelPredictor::create(r.model, r.split.heldout.feature_names);
  ASSERT_TRUE(pred);
  double sum = 0.0;
  size_t n = 0;
  std::vector<double> out(1);
  for (const auto& m : r.split.heldout.motions) {
    pred->reset();
    for (const auto& s : m.samples) {
      ASSERT_EQ(pred->predict(s.features, out), 1u);
      sum += std::abs(out[0] - s.joints[0]);
      ++n;
    }
  }
  EXPECT_NEAR(sum / static_cast<double>(n) / 2.4 * 100.0, heldout_pct(r), 1e-9);
}

TEST(TrainerTest, BothTrainersAreReportedAndTheLowerTrainingErrorIsKept) {
  TrainConfig cfg;
  cfg.trainers = {Trainer::pso, Trainer::lm};
  auto r = train_and_evaluate(test::function_dataset(), {{}, 0.2}, cfg);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->report.rows.size(), 2u);
  ASSERT_EQ(r->report.summary.size(), 2u);
  EXPECT_EQ(r->report.rows[0].trainer, "pso");
  EXPECT_EQ(r->report.rows[1].trainer, "lm");
  EXPECT_TRUE(r->report.rows[1].selected);
  EXPECT_FALSE(r->report.rows[0].selected);
  EXPECT_EQ(r->model.joints[0].trainer, "lm");
  EXPECT_TRUE(r->report.rows[0].heldout_error_pct.has_value());
  const auto json = to_json(r->report);
  EXPECT_NE(json.find("\"heldout_error_pct\""), std::string::npos);
  const auto table = to_table(r->report);
  EXPECT_NE(table.find("mean lm"), std::string::npos);
  EXPECT_NE(table.find("mean pso"), std::string::npos);
}

TEST(TrainerTest, BadInputGivesClearErrors) {
  Problem p;
  FitOptions o;
  EXPECT_FALSE(fit(Trainer::pso, p, o));
  p.n = 2;
  p.d = 1;
  p.x = {0.0, 1.0};
  p.y = {0.0};
  EXPECT_FALSE(fit(Trainer::lm, p, o));  // sizes
  p.y = {0.0, NAN};
  EXPECT_FALSE(fit(Trainer::adam, p, o));
  p.y = {0.0, 1.0};
  o.pso.particles = 0;
  EXPECT_FALSE(fit(Trainer::pso, p, o));
  o = {};
  o.hidden = 0;
  EXPECT_FALSE(fit(Trainer::lm, p, o));

  const auto d = test::function_dataset(1, 2, 10);
  TrainConfig cfg;
  cfg.joints = {{"nope", {}}};
  auto r = train(d, cfg);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("'nope'"), std::string::npos);
  cfg.joints = {{"a", {"z*"}}};
  r = train(d, cfg);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("matches no feature"), std::string::npos);
  cfg.joints = {{"a", {"x"}}, {"a", {"y"}}};
  EXPECT_FALSE(train(d, cfg));
  cfg.joints = {{"a", {"?"}}};  // glob: x and y
  auto ok = train(d, cfg);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ((*ok)[0].joints[0].inputs, (std::vector<std::string>{"x", "y"}));

  // A joint whose inputs are never finite.
  auto nan_d = d;
  for (auto& m : nan_d.motions)
    for (auto& s : m.samples) s.features[0] = NAN;
  cfg.joints = {{"a", {"x"}}};
  EXPECT_FALSE(train(nan_d, cfg));
}

TEST(TrainerTest, SimdKernelAgreesWithTheReferenceLoss) {
  // The PSO fitness (float SIMD kernel of this CPU) against the double reference, on random
  // weights, for window sizes that exercise the padding (n not a multiple of the lanes).
  const auto d = test::function_dataset(2, 2, 37);
  auto specs = resolve_joints(d, {});
  ASSERT_TRUE(specs);
  for (uint32_t window : {1u, 4u}) {
    auto jp = make_problem(d, (*specs)[0], window, 1);
    ASSERT_TRUE(jp);
    const auto packed = detail::pack(jp->problem);
    detail::Rng rng(5);
    for (int trial = 0; trial < 10; ++trial) {
      std::vector<double> w(weight_count(jp->problem.d, 20));
      for (auto& v : w) v = rng.uniform(-1.5, 1.5);
      std::vector<float> wf(w.begin(), w.end());
      for (size_t k = 0; k < w.size(); ++k) w[k] = wf[k];  // the same (float) weights
      const double ref = mse(jp->problem, w, 20);
      const double simd = detail::sse(packed, wf.data(), 20) / static_cast<double>(jp->problem.n);
      EXPECT_NEAR(simd, ref, 1e-5 * (1.0 + ref)) << detail::isa();
    }
  }
  EXPECT_FALSE(kernel_isa().empty());
}

}  // namespace
}  // namespace mimic::learning
