// mimic_train: train the learned mapping (seed 000) from calibration datasets.
//   mimic_train --dataset a.pb --dataset b.pb --trainer both --model-out model.pb
//               --plots-dir plots --report-json report.json
// Exit codes: 0 ok, 2 bad arguments, 3 unreadable / invalid input or unwritable output,
// 4 training failed.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>

#include "mimic/learning/io.hpp"
#include "mimic/learning/pipeline.hpp"

namespace {

namespace ml = mimic::learning;

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = s.find(',', start);
    const std::string item =
        s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool parse_fraction(const std::string& s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mimic_train: learn one MLP per robot joint from calibration datasets (seed 000: 20 tanh\n"
      "hidden units, particle swarm optimisation 50 x 50), evaluate per-joint error as % of the\n"
      "joint range on held-out motions, write the model, a report and a PNG plot per joint."};
  std::vector<std::string> datasets, heldout_args, joint_args, input_args;
  std::string trainer = "pso", model_out, plots_dir, report_json;
  ml::TrainConfig cfg;
  bool quiet = false;
  app.add_option("--dataset", datasets, "dataset file (repeatable; datasets are merged)")
      ->required();
  app.add_option("--trainer", trainer, "pso | lm | adam | both (= pso and lm)")
      ->check(CLI::IsMember({"pso", "lm", "adam", "both"}))
      ->capture_default_str();
  app.add_option("--hidden", cfg.fit.hidden, "hidden tanh units per joint network")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--particles", cfg.fit.pso.particles, "PSO particles")
      ->check(CLI::Range(1u, 100000u))
      ->capture_default_str();
  app.add_option("--generations", cfg.fit.pso.generations, "PSO generations")
      ->check(CLI::Range(0u, 1000000u))
      ->capture_default_str();
  app.add_option("--lm-iterations", cfg.fit.lm.max_iterations, "Levenberg-Marquardt iterations")
      ->check(CLI::Range(1u, 100000u))
      ->capture_default_str();
  app.add_option("--lm-restarts", cfg.fit.lm.restarts, "Levenberg-Marquardt restarts (best kept)")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--adam-epochs", cfg.fit.adam.epochs, "Adam epochs")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  app.add_option("--adam-lr", cfg.fit.adam.learning_rate, "Adam learning rate")
      ->check(CLI::Range(1e-9, 10.0))
      ->capture_default_str();
  app.add_option("--window", cfg.window, "past samples per input (1 = current only; seed 004: 30)")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--stride", cfg.stride, "samples between window taps")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--heldout", heldout_args,
                 "held-out motions: NAME or NAME#REPETITION (repeatable), or a fraction of each\n"
                 "motion's repetitions (the last ones); default 0.2, 0 = none");
  app.add_option("--joints", joint_args, "joints to train (comma list, repeatable; default all)");
  app.add_option("--inputs", input_args,
                 "JOINT=F1,F2,... inputs of one joint (feature names or globs such as\n"
                 "'LeftShoulder.*'; repeatable); default: the dataset's hint, else all features");
  app.add_option("--seed", cfg.fit.seed, "random seed (training is deterministic per seed)")
      ->capture_default_str();
  app.add_option("--threads", cfg.threads, "worker threads (0 = one per core)")
      ->check(CLI::Range(0u, 256u))
      ->capture_default_str();
  app.add_option("--model-out", model_out, "write the model (protobuf) here");
  app.add_option("--plots-dir", plots_dir, "write <joint>.png (data vs model over time) here");
  app.add_option("--report-json", report_json, "write the evaluation report (JSON) here");
  app.add_flag("--quiet", quiet, "no progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  // Trainers, held-out spec, joints.
  if (trainer == "both")
    cfg.trainers = {ml::Trainer::pso, ml::Trainer::lm};
  else
    cfg.trainers = {*ml::parse_trainer(trainer)};
  ml::HeldoutSpec heldout;
  heldout.repetition_fraction = 0.2;
  for (const auto& h : heldout_args) {
    double f = 0.0;
    if (parse_fraction(h, f)) {
      if (!(f >= 0.0 && f < 1.0)) {
        std::cerr << "mimic_train: --heldout " << h << ": a fraction must be in [0, 1)\n";
        return 2;
      }
      heldout.repetition_fraction = f;
    } else {
      for (const auto& m : split_list(h)) heldout.motions.push_back(m);
    }
  }
  std::vector<std::string> joints;
  for (const auto& j : joint_args)
    for (const auto& n : split_list(j)) joints.push_back(n);
  std::map<std::string, std::vector<std::string>> inputs;
  for (const auto& a : input_args) {
    const size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= a.size()) {
      std::cerr << "mimic_train: --inputs '" << a << "': expected JOINT=F1,F2,...\n";
      return 2;
    }
    inputs[a.substr(0, eq)] = split_list(a.substr(eq + 1));
  }

  // Datasets.
  std::vector<ml::Dataset> loaded;
  for (const auto& f : datasets) {
    auto d = ml::load_dataset(f);
    if (!d) {
      std::cerr << "mimic_train: " << d.error().message << "\n";
      return 3;
    }
    loaded.push_back(std::move(*d));
  }
  auto merged = ml::merge(loaded);
  if (!merged) {
    std::cerr << "mimic_train: cannot merge the datasets: " << merged.error().message << "\n";
    return 3;
  }
  if (joints.empty())
    for (const auto& [j, _] : inputs) {
      (void)_;
      if (merged->joint_index(j) < 0) {
        std::cerr << "mimic_train: --inputs names joint '" << j << "', not in the dataset\n";
        return 2;
      }
    }
  const auto& names = joints.empty() ? merged->joint_names : joints;
  for (const auto& j : names) {
    const auto it = inputs.find(j);
    cfg.joints.push_back({j, it == inputs.end() ? std::vector<std::string>{} : it->second});
  }
  if (!joints.empty())
    for (const auto& [j, _] : inputs) {
      (void)_;
      if (std::find(joints.begin(), joints.end(), j) == joints.end()) {
        std::cerr << "mimic_train: --inputs names joint '" << j << "', not among --joints\n";
        return 2;
      }
    }
  if (auto r = ml::resolve_joints(*merged, cfg); !r) {
    std::cerr << "mimic_train: " << r.error().message << "\n";
    return 2;
  }

  if (!quiet) {
    std::printf(
        "mimic_train: %zu dataset(s), robot '%s', %zu motions, %zu samples, %zu joints, "
        "trainer %s, %u hidden, window %u\n",
        datasets.size(), merged->robot.c_str(), merged->motions.size(), merged->sample_count(),
        cfg.joints.size(), trainer.c_str(), cfg.fit.hidden, cfg.window);
    std::fflush(stdout);
  }
  const auto progress = [&](const ml::JointProgress& p) {
    if (quiet) return;
    std::printf("[%3zu/%zu] %-24s %-4s train %6.2f %% of range  %.3f s\n", p.done, p.total,
                p.joint.c_str(), std::string(ml::trainer_name(p.trainer)).c_str(),
                p.train_error_pct, p.seconds);
    std::fflush(stdout);
  };
  auto result = ml::train_and_evaluate(*merged, heldout, cfg, progress);
  if (!result) {
    std::cerr << "mimic_train: training failed: " << result.error().message << "\n";
    return 4;
  }
  std::printf("%s", ml::to_table(result->report).c_str());

  if (!model_out.empty()) {
    if (auto w = ml::save_model(model_out, result->model); !w) {
      std::cerr << "mimic_train: " << w.error().message << "\n";
      return 3;
    }
    std::printf("model: %s (%zu joints)\n", model_out.c_str(), result->model.joints.size());
  }
  if (!report_json.empty()) {
    std::ofstream out(report_json, std::ios::trunc);
    out << ml::to_json(result->report);
    if (!out) {
      std::cerr << "mimic_train: cannot write '" << report_json << "'\n";
      return 3;
    }
    std::printf("report: %s\n", report_json.c_str());
  }
  if (!plots_dir.empty()) {
    auto p = ml::write_joint_plots(*result, plots_dir);
    if (!p) {
      std::cerr << "mimic_train: " << p.error().message << "\n";
      return 3;
    }
    std::printf("plots: %zu PNG files in %s\n", p->size(), plots_dir.c_str());
  }
  return 0;
}
