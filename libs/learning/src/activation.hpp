#pragma once
// The hidden-unit activation, tanh, as evaluated everywhere in mimic_learning (inference, LM,
// Adam, the reference loss): z P(z^2) / Q(z^2) on [-12, 12], +-1 outside beyond that. Max
// |error| vs std::tanh: 7.5e-11 (coefficients fitted for this project: iteratively reweighted
// linear least squares on Chebyshev nodes in long double). 4x faster than libm's tanh and
// vectorisable. The PSO kernel (kernel.cpp) uses a float version with |error| < 6e-7.
#include <algorithm>

namespace mimic::learning::detail {

inline double tanh_activation(double z) {
  z = std::clamp(z, -12.0, 12.0);
  const double z2 = z * z;
  const double p = (((((-1.24200298918053933e-14 * z2 + 6.76906737340877101e-11) * z2 +
                       1.39247945334308261e-07) *
                          z2 +
                      4.61191060061214116e-05) *
                         z2 +
                     4.56131353365908461e-03) *
                        z2 +
                    1.41980178108878734e-01) *
                       z2 +
                   9.99999999770014783e-01;
  const double q =
      ((((4.24778470368971461e-09 * z2 + 2.99684615840875027e-06) * z2 + 5.27843408682207005e-04) *
            z2 +
        2.96658186280264338e-02) *
           z2 +
       4.75313510238321819e-01) *
          z2 +
      1.0;
  return z * p / q;
}

}  // namespace mimic::learning::detail
