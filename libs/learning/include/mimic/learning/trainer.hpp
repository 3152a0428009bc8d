#pragma once
// Trainers for one joint network on a normalised regression problem, all minimising the same
// loss: the mean squared error in normalised output units (y_n, [-1, 1] = the joint range).
//
//  - pso:  particle swarm optimisation (Kennedy & Eberhart 1995) with an inertia weight (Shi &
//          Eberhart 1998), global-best topology: seed 000's trainer, 50 particles x 50
//          generations by default. Fitness = the MSE over the whole training set, evaluated by a
//          batch kernel (SIMD over samples, AVX-512 / AVX2 chosen at run time).
//  - lm:   Levenberg-Marquardt (the default gradient method): for ~100 weights and a few
//          thousand samples the exact Gauss-Newton step (J^T J + mu I) dw = J^T r is cheap, and it
//          converges in tens of iterations to a far lower error than first-order methods
//          (it is also MATLAB's default `trainlm`, which seed 004's network wording follows).
//  - adam: mini-batch Adam on the same loss, for comparison.
// Every trainer is deterministic for a given seed (its own RNG, no global state, one thread).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::learning {

enum class Trainer { pso, lm, adam };
std::string_view trainer_name(Trainer trainer);  // "pso", "lm", "adam"
std::optional<Trainer> parse_trainer(std::string_view name);

struct PsoOptions {
  uint32_t particles = 50;    // seed 000
  uint32_t generations = 50;  // seed 000: velocity/position updates after the initial swarm
  // Inertia weight, decreasing linearly over the generations (Shi & Eberhart 1998: 0.9 -> 0.4).
  double inertia_start = 0.9;
  double inertia_end = 0.4;
  double cognitive = 2.0;  // c1, pull to the particle's best (Kennedy & Eberhart: 2)
  double social = 2.0;     // c2, pull to the swarm's best
  // Initial positions uniform in [-init_range, init_range] (inputs are standardised, outputs in
  // [-1, 1], so weights of order 1 span the useful range).
  double init_range = 1.0;
  // |v| per weight is clamped to this. 0.1 (a tenth of the initial range) found best on the
  // test problems (tests/learning): 0.5 and 1.0 keep the swarm too hot to settle in 50
  // generations (2-5x the error).
  double max_velocity = 0.1;
};

struct LmOptions {
  // Converges fast: on the 16-joint benchmark 10 iterations reach 0.18 % of range, 20 0.09 %,
  // 40 0.05 % (each ~4 ms for 2400 samples x 101 weights).
  uint32_t max_iterations = 30;
  double mu_initial = 1e-3;
  double mu_increase = 10.0;
  double mu_decrease = 0.1;
  double mu_max = 1e10;        // stop when the damping grows beyond this
  double min_gradient = 1e-9;  // stop when |J^T r| / N falls below this
  uint32_t restarts = 1;       // independent initialisations, best kept
};

struct AdamOptions {
  uint32_t epochs = 200;
  uint32_t batch = 64;  // samples per step (0 = full batch)
  double learning_rate = 0.01;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

struct FitOptions {
  uint32_t hidden = 20;  // seed 000
  uint64_t seed = 1;
  PsoOptions pso;
  LmOptions lm;
  AdamOptions adam;
};

// N samples of D normalised net inputs (sample-major: x[s * d + i]) and normalised targets.
struct Problem {
  size_t n = 0;
  size_t d = 0;
  std::vector<double> x;
  std::vector<double> y;
};

struct FitResult {
  std::vector<double> weights;  // layout of JointModel::weights
  double mse = 0.0;             // final training loss (normalised units)
  uint64_t evaluations = 0;     // loss evaluations over the whole set (an Adam epoch counts 1)
  uint32_t iterations = 0;      // generations / LM iterations / epochs run
};

// Errors: empty problem, inconsistent sizes, non-finite data, bad options (0 particles, ...).
Expected<FitResult> fit(Trainer trainer, const Problem& problem, const FitOptions& options);

// Reference (double precision, scalar) loss of a weight vector; for tests and checks.
double mse(const Problem& problem, std::span<const double> weights, uint32_t hidden);

// Which SIMD kernel the PSO fitness uses on this CPU: "avx512", "avx2" or "generic".
std::string_view kernel_isa();

}  // namespace mimic::learning
