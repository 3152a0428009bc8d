// Mini-batch Adam (Kingma & Ba 2015) on the training MSE (normalised units). Each epoch visits
// the samples in a fresh seeded random order in batches of `batch`; the learning rate follows a
// cosine decay from learning_rate to learning_rate / 20 over the epochs. Gradients by
// backpropagation. Nguyen-Widrow initialisation.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "fit_detail.hpp"
#include "net_eigen.hpp"

namespace mimic::learning::detail {

Expected<FitResult> fit_adam(const Problem& problem, const FitOptions& o) {
  const AdamOptions& ao = o.adam;
  if (ao.epochs < 1) return fail("adam: epochs must be >= 1");
  if (!(ao.learning_rate > 0.0) || !(ao.beta1 >= 0.0 && ao.beta1 < 1.0) ||
      !(ao.beta2 >= 0.0 && ao.beta2 < 1.0) || !(ao.epsilon > 0.0))
    return fail("adam: need learning_rate > 0, 0 <= beta1, beta2 < 1, epsilon > 0");
  const auto n = static_cast<Eigen::Index>(problem.n);
  const auto d = static_cast<Eigen::Index>(problem.d);
  const auto h = static_cast<Eigen::Index>(o.hidden);
  const Eigen::MatrixXd x = Eigen::Map<const RowMatrix>(problem.x.data(), n, d);
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(problem.y.data(), n);
  const Eigen::Index bs = (ao.batch == 0 || ao.batch >= problem.n) ? n : Eigen::Index{ao.batch};

  Rng rng(o.seed);
  std::vector<double> w0 = nguyen_widrow(problem.d, o.hidden, rng);
  const auto np = static_cast<Eigen::Index>(w0.size());
  Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(w0.data(), np);
  Eigen::VectorXd m1 = Eigen::VectorXd::Zero(np), m2 = Eigen::VectorXd::Zero(np), grad(np);
  Eigen::MatrixXd xb(bs, d), hid(bs, h), dz(bs, h);
  Eigen::VectorXd yb(bs), out(bs), e(bs);
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  uint64_t step = 0;
  double b1t = 1.0, b2t = 1.0;
  for (uint32_t epoch = 0; epoch < ao.epochs; ++epoch) {
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const double t = ao.epochs > 1 ? static_cast<double>(epoch) / (ao.epochs - 1) : 1.0;
    const double lr = ao.learning_rate * (0.05 + 0.95 * 0.5 * (1.0 + std::cos(M_PI * t)));
    for (Eigen::Index start = 0; start + bs <= n; start += bs) {
      for (Eigen::Index k = 0; k < bs; ++k) {
        const auto s = order[static_cast<size_t>(start + k)];
        xb.row(k) = x.row(s);
        yb[k] = y[s];
      }
      forward(xb, w.data(), h, hid, out);
      const WeightView v(w.data(), d, h);
      e = (out - yb) * (2.0 / static_cast<double>(bs));  // dLoss/dout
      dz = ((e * v.w2.transpose()).array() * (1.0 - hid.array().square())).matrix();
      Eigen::Map<RowMatrix>(grad.data(), h, d).noalias() = dz.transpose() * xb;
      grad.segment(h * d, h) = dz.colwise().sum().transpose();
      grad.segment(h * d + h, h).noalias() = hid.transpose() * e;
      grad[np - 1] = e.sum();
      ++step;
      b1t *= ao.beta1;
      b2t *= ao.beta2;
      m1 = ao.beta1 * m1 + (1.0 - ao.beta1) * grad;
      m2 = ao.beta2 * m2 + (1.0 - ao.beta2) * grad.cwiseProduct(grad);
      const double a = lr * std::sqrt(1.0 - b2t) / (1.0 - b1t);
      w.array() -= a * m1.array() / (m2.array().sqrt() + ao.epsilon);
    }
  }
  FitResult r;
  r.weights.assign(w.data(), w.data() + np);
  r.mse = mse(problem, r.weights, o.hidden);
  if (!std::isfinite(r.mse)) return fail("adam: the loss diverged (lower the learning rate)");
  r.evaluations = ao.epochs;
  r.iterations = ao.epochs;
  (void)step;
  return r;
}

}  // namespace mimic::learning::detail
