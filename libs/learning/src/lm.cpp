// Levenberg-Marquardt on the training MSE (normalised units), as MATLAB's trainlm:
//   (J^T J + mu I) dw = J^T r,  accept if the loss falls (mu *= mu_decrease), else mu *=
//   mu_increase
// J: the n x P Jacobian of the network output w.r.t. the weights (analytic), r = y - net(x).
// Stops after max_iterations, when mu exceeds mu_max, or when |J^T r| / n < min_gradient.
// `restarts` independent Nguyen-Widrow initialisations; the lowest loss wins.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fit_detail.hpp"
#include "net_eigen.hpp"

namespace mimic::learning::detail {
namespace {

struct LmRun {
  std::vector<double> w;
  double mse = std::numeric_limits<double>::infinity();
  uint64_t evaluations = 0;
  uint32_t iterations = 0;
};

LmRun run_lm(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, Eigen::Index h,
             std::vector<double> w0, const LmOptions& lo) {
  const Eigen::Index n = x.rows(), d = x.cols();
  const Eigen::Index np = static_cast<Eigen::Index>(w0.size());
  // J^T J and J^T r are accumulated over chunks of kChunk samples: the Jacobian is never held
  // whole, and Eigen's product buffers stay small (stack, no mmap / page faults per call).
  constexpr Eigen::Index kChunk = 64;
  LmRun run;
  Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(w0.data(), np);
  Eigen::VectorXd trial(np), out(n), g(np), dw(np), rc(kChunk), outc(kChunk);
  Eigen::MatrixXd hid(n, h), xc(kChunk, d), hc(kChunk, h), deriv(kChunk, h), jac(kChunk, np);
  Eigen::MatrixXd a(np, np), m(np, np);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(np);

  const auto loss = [&](const Eigen::VectorXd& wt) {
    forward(x, wt.data(), h, hid, out);
    ++run.evaluations;
    return (y - out).squaredNorm();
  };
  const auto linearise = [&](const Eigen::VectorXd& wt) {
    a.setZero();
    g.setZero();
    const WeightView v(wt.data(), d, h);
    for (Eigen::Index s0 = 0; s0 < n; s0 += kChunk) {
      const Eigen::Index cs = std::min(kChunk, n - s0);
      if (cs != xc.rows()) {  // the last, shorter chunk
        xc.resize(cs, d);
        hc.resize(cs, h);
        deriv.resize(cs, h);
        jac.resize(cs, np);
        rc.resize(cs);
        outc.resize(cs);
      }
      xc = x.middleRows(s0, cs);
      forward(xc, wt.data(), h, hc, outc);
      rc = y.segment(s0, cs) - outc;
      deriv = (1.0 - hc.array().square()).matrix() * v.w2.asDiagonal();
      for (Eigen::Index j = 0; j < h; ++j) {
        for (Eigen::Index i = 0; i < d; ++i)
          jac.col(j * d + i) = deriv.col(j).cwiseProduct(xc.col(i));
        jac.col(h * d + j) = deriv.col(j);
        jac.col(h * d + h + j) = hc.col(j);
      }
      jac.col(np - 1).setOnes();
      a.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
      g.noalias() += jac.transpose() * rc;
    }
    if (xc.rows() != kChunk) {
      xc.resize(kChunk, d);
      hc.resize(kChunk, h);
      deriv.resize(kChunk, h);
      jac.resize(kChunk, np);
      rc.resize(kChunk);
      outc.resize(kChunk);
    }
  };

  double sse = loss(w);
  double mu = lo.mu_initial;
  for (uint32_t it = 0; it < lo.max_iterations; ++it) {
    linearise(w);
    run.iterations = it + 1;
    if (g.norm() / static_cast<double>(n) < lo.min_gradient) break;
    bool accepted = false;
    while (mu <= lo.mu_max) {
      m = a;
      m.diagonal().array() += mu;
      ldlt.compute(m);
      dw = ldlt.solve(g);
      trial = w + dw;
      const double s = loss(trial);
      if (std::isfinite(s) && s < sse) {
        w = trial;
        sse = s;
        mu = std::max(mu * lo.mu_decrease, 1e-20);
        accepted = true;
        break;
      }
      mu *= lo.mu_increase;
    }
    if (!accepted) break;
  }
  run.w.assign(w.data(), w.data() + np);
  run.mse = sse / static_cast<double>(n);
  return run;
}

}  // namespace

Expected<FitResult> fit_lm(const Problem& problem, const FitOptions& o) {
  const LmOptions& lo = o.lm;
  if (lo.restarts < 1) return fail("lm: restarts must be >= 1");
  if (!(lo.mu_initial > 0.0) || !(lo.mu_increase > 1.0) || !(lo.mu_decrease > 0.0) ||
      !(lo.mu_decrease < 1.0) || !(lo.mu_max > lo.mu_initial))
    return fail(
        "lm: need mu_initial > 0, mu_increase > 1, 0 < mu_decrease < 1, mu_max > mu_initial");
  const auto n = static_cast<Eigen::Index>(problem.n);
  const auto d = static_cast<Eigen::Index>(problem.d);
  const Eigen::MatrixXd x =
      Eigen::Map<const RowMatrix>(problem.x.data(), n, d);  // column-major copy
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(problem.y.data(), n);
  Rng rng(o.seed);
  FitResult best;
  best.mse = std::numeric_limits<double>::infinity();
  for (uint32_t k = 0; k < lo.restarts; ++k) {
    LmRun run = run_lm(x, y, o.hidden, nguyen_widrow(problem.d, o.hidden, rng), lo);
    best.evaluations += run.evaluations;
    best.iterations += run.iterations;
    if (run.mse < best.mse) {
      best.mse = run.mse;
      best.weights = std::move(run.w);
    }
  }
  if (!std::isfinite(best.mse)) return fail("lm: the loss is not finite");
  return best;
}

}  // namespace mimic::learning::detail
