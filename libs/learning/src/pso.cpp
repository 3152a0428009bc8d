// Particle swarm optimisation of the network weights (Kennedy & Eberhart 1995) with an inertia
// weight decreasing linearly over the generations (Shi & Eberhart 1998), global-best topology,
// per-weight velocity clamp:
//   v <- w v + c1 r1 (p_best - x) + c2 r2 (g_best - x),  |v| <= v_max,  x <- x + v
// r1, r2 ~ U(0, 1) drawn per particle and weight. The swarm is initialised uniformly in
// [-init_range, init_range] with velocities uniform in [-v_max, v_max] / 2 and evaluated once,
// then `generations` updates follow (particles x (generations + 1) fitness evaluations). The
// global best is updated as soon as a particle improves on it (asynchronous update).
// Fitness = training MSE in normalised units through the SIMD kernel (kernel.cpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "fit_detail.hpp"
#include "kernel.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning::detail {

Expected<FitResult> fit_pso(const Problem& problem, const FitOptions& o) {
  const PsoOptions& po = o.pso;
  if (po.particles < 1) return fail("pso: particles must be >= 1");
  if (!(po.max_velocity > 0.0) || !(po.init_range > 0.0))
    return fail("pso: max_velocity and init_range must be > 0");
  if (!std::isfinite(po.inertia_start) || !std::isfinite(po.inertia_end) ||
      !std::isfinite(po.cognitive) || !std::isfinite(po.social) || po.cognitive < 0.0 ||
      po.social < 0.0)
    return fail("pso: inertia / acceleration constants must be finite, c1 and c2 >= 0");

  const PackedProblem packed = pack(problem);
  const size_t hidden = o.hidden;
  const size_t dim = weight_count(problem.d, hidden);
  const size_t np = po.particles;
  const double inv_n = 1.0 / static_cast<double>(problem.n);
  Rng rng(o.seed);

  // All buffers allocated here, none in the loop.
  std::vector<double> x(np * dim), v(np * dim), best(np * dim), best_f(np);
  std::vector<double> g(dim);
  std::vector<float> wf(dim);
  double g_f = std::numeric_limits<double>::infinity();
  uint64_t evaluations = 0;

  const auto evaluate = [&](const double* w) {
    for (size_t k = 0; k < dim; ++k) wf[k] = static_cast<float>(w[k]);
    ++evaluations;
    const double f = sse(packed, wf.data(), hidden) * inv_n;
    return std::isfinite(f) ? f : std::numeric_limits<double>::infinity();
  };

  for (size_t p = 0; p < np; ++p) {
    double* xp = x.data() + p * dim;
    double* vp = v.data() + p * dim;
    for (size_t k = 0; k < dim; ++k) {
      xp[k] = rng.uniform(-po.init_range, po.init_range);
      vp[k] = 0.5 * rng.uniform(-po.max_velocity, po.max_velocity);
    }
    best_f[p] = evaluate(xp);
    std::copy_n(xp, dim, best.data() + p * dim);
    if (best_f[p] < g_f) {
      g_f = best_f[p];
      std::copy_n(xp, dim, g.data());
    }
  }

  const double vmax = po.max_velocity;
  for (uint32_t gen = 0; gen < po.generations; ++gen) {
    const double t = po.generations > 1 ? static_cast<double>(gen) / (po.generations - 1) : 0.0;
    const double inertia = po.inertia_start + (po.inertia_end - po.inertia_start) * t;
    for (size_t p = 0; p < np; ++p) {
      double* xp = x.data() + p * dim;
      double* vp = v.data() + p * dim;
      const double* bp = best.data() + p * dim;
      for (size_t k = 0; k < dim; ++k) {
        const double r1 = rng.uniform(), r2 = rng.uniform();
        double vk =
            inertia * vp[k] + po.cognitive * r1 * (bp[k] - xp[k]) + po.social * r2 * (g[k] - xp[k]);
        vk = std::clamp(vk, -vmax, vmax);
        vp[k] = vk;
        xp[k] += vk;
      }
      const double f = evaluate(xp);
      if (f < best_f[p]) {
        best_f[p] = f;
        std::copy_n(xp, dim, best.data() + p * dim);
        if (f < g_f) {
          g_f = f;
          std::copy_n(xp, dim, g.data());
        }
      }
    }
  }
  if (!std::isfinite(g_f)) return fail("pso: no particle reached a finite loss");
  FitResult r;
  r.weights = std::move(g);
  r.mse = mse(problem, r.weights, o.hidden);
  r.evaluations = evaluations;
  r.iterations = po.generations;
  return r;
}

}  // namespace mimic::learning::detail
