#pragma once
// Dense (Eigen, double) forward pass and Jacobian of the network, for the gradient trainers.
#include <Eigen/Core>
#include <cmath>

#include "activation.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning::detail {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Views of a weight vector in the JointModel layout.
struct WeightView {
  Eigen::Map<const RowMatrix> w1;  // h x d
  Eigen::Map<const Eigen::VectorXd> b1, w2;
  double b2;
  WeightView(const double* w, Eigen::Index d, Eigen::Index h)
      : w1(w, h, d), b1(w + h * d, h), w2(w + h * d + h, h), b2(w[h * d + 2 * h]) {}
};

inline void apply_tanh(Eigen::MatrixXd& m) {
  double* p = m.data();
  for (Eigen::Index k = 0, n = m.size(); k < n; ++k) p[k] = tanh_activation(p[k]);
}

// hid (n x h) = tanh(x w1^T + b1), out (n) = hid w2 + b2.
inline void forward(const Eigen::MatrixXd& x, const double* w, Eigen::Index h, Eigen::MatrixXd& hid,
                    Eigen::VectorXd& out) {
  const WeightView v(w, x.cols(), h);
  hid.noalias() = x * v.w1.transpose();
  hid.rowwise() += v.b1.transpose();
  apply_tanh(hid);
  out.noalias() = hid * v.w2;
  out.array() += v.b2;
}

}  // namespace mimic::learning::detail
