#include "mimic/learning/trainer.hpp"

#include <cmath>

#include "activation.hpp"
#include "fit_detail.hpp"
#include "kernel.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning {

std::string_view trainer_name(Trainer t) {
  switch (t) {
    case Trainer::pso: return "pso";
    case Trainer::lm: return "lm";
    case Trainer::adam: return "adam";
  }
  return "?";
}

std::optional<Trainer> parse_trainer(std::string_view name) {
  if (name == "pso") return Trainer::pso;
  if (name == "lm") return Trainer::lm;
  if (name == "adam") return Trainer::adam;
  return std::nullopt;
}

std::string_view kernel_isa() { return detail::isa(); }

double mse(const Problem& p, std::span<const double> w, uint32_t hidden) {
  const size_t d = p.d, h = hidden;
  if (p.n == 0 || w.size() != weight_count(d, h)) return NAN;
  const double* w1 = w.data();
  const double* b1 = w1 + h * d;
  const double* w2 = b1 + h;
  const double b2 = w2[h];
  double sum = 0.0;
  for (size_t s = 0; s < p.n; ++s) {
    const double* x = p.x.data() + s * d;
    double y = b2;
    for (size_t j = 0; j < h; ++j) {
      double z = b1[j];
      for (size_t i = 0; i < d; ++i) z += w1[j * d + i] * x[i];
      y += w2[j] * detail::tanh_activation(z);
    }
    sum += (y - p.y[s]) * (y - p.y[s]);
  }
  return sum / static_cast<double>(p.n);
}

Expected<FitResult> fit(Trainer trainer, const Problem& p, const FitOptions& o) {
  if (p.n == 0) return fail("no training samples");
  if (p.d == 0) return fail("no inputs");
  if (p.x.size() != p.n * p.d || p.y.size() != p.n)
    return fail("problem sizes disagree: " + std::to_string(p.x.size()) + " inputs for " +
                std::to_string(p.n) + " samples x " + std::to_string(p.d) + ", " +
                std::to_string(p.y.size()) + " targets");
  for (const double v : p.x)
    if (!std::isfinite(v)) return fail("a training input is not finite");
  for (const double v : p.y)
    if (!std::isfinite(v)) return fail("a training target is not finite");
  if (o.hidden < 1 || o.hidden > 10000) return fail("hidden units must be in [1, 10000]");
  switch (trainer) {
    case Trainer::pso: return detail::fit_pso(p, o);
    case Trainer::lm: return detail::fit_lm(p, o);
    case Trainer::adam: return detail::fit_adam(p, o);
  }
  return fail("unknown trainer");
}

namespace detail {

std::vector<double> nguyen_widrow(size_t d, size_t h, Rng& rng) {
  std::vector<double> w(weight_count(d, h));
  const double beta = 0.7 * std::pow(static_cast<double>(h), 1.0 / static_cast<double>(d));
  for (size_t j = 0; j < h; ++j) {
    double norm = 0.0;
    for (size_t i = 0; i < d; ++i) {
      w[j * d + i] = rng.uniform(-1.0, 1.0);
      norm += w[j * d + i] * w[j * d + i];
    }
    norm = std::sqrt(norm);
    for (size_t i = 0; i < d; ++i) w[j * d + i] *= (norm > 0.0 ? beta / norm : 0.0);
    w[h * d + j] = rng.uniform(-beta, beta);
    w[h * d + h + j] = rng.uniform(-0.5, 0.5) / std::sqrt(static_cast<double>(h));
  }
  w[h * d + 2 * h] = 0.0;
  return w;
}

}  // namespace detail
}  // namespace mimic::learning
