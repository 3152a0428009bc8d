// SIMD fitness kernel with run-time ISA dispatch. One source, three instantiations: 16 lanes for
// AVX-512, 8 for AVX2+FMA, 4 for the x86-64 baseline (SSE2) or any other CPU. GCC vector
// extensions keep it free of intrinsics; everything the targeted functions call is inlined into
// them (internal linkage, always_inline), so no code built for a wider ISA can leak into the
// baseline path. Built with -ffp-contract=fast (CMakeLists.txt) so a * b + c becomes an FMA.
#include "kernel.hpp"

#include <cstdint>
#include <cstring>

namespace mimic::learning::detail {
namespace {

#define MIMIC_AI inline __attribute__((always_inline))

template <int L>
struct Vec {
  typedef float F __attribute__((vector_size(L * 4)));
};

template <class F>
MIMIC_AI F clamp(F z, float lo, float hi) {
  z = z < lo ? F{} + lo : z;
  return z > hi ? F{} + hi : z;
}

// tanh(z) ~ z P(z^2) / Q(z^2) on [-8, 8], clamped outside (tanh(8) = 1 - 2.3e-7). Coefficients
// fitted for this project by iteratively reweighted linear least squares on Chebyshev nodes
// (max |error| in float: 5.3e-7 over [-12, 12]).
template <class F>
MIMIC_AI F tanh_approx(F z) {
  z = clamp(z, -8.f, 8.f);
  const F z2 = z * z;
  const F p = (((-6.061150408e-09f * z2 + 7.110834463e-06f) * z2 + 2.688715217e-03f) * z2 +
               1.270426792e-01f) *
                  z2 +
              9.999993511e-01f;
  const F q = ((1.958062317e-04f * z2 + 2.281626192e-02f) * z2 + 4.603732726e-01f) * z2 + 1.f;
  return z * p / q;
}

template <int L>
MIMIC_AI double sse_body(const PackedProblem& pp, const float* w, size_t hidden) {
  using F = typename Vec<L>::F;
  const size_t d = pp.d, npad = pp.npad;
  const float* w1 = w;
  const float* b1 = w + hidden * d;
  const float* w2 = b1 + hidden;
  const float b2 = w2[hidden];
  const float* x = pp.x.data();
  F sum = F{};
  for (size_t s = 0; s < npad; s += L) {
    F acc = F{} + b2;
    const float* wj = w1;
    for (size_t j = 0; j < hidden; ++j, wj += d) {
      F z = F{} + b1[j];
      for (size_t i = 0; i < d; ++i) {
        F xi;
        std::memcpy(&xi, x + i * npad + s, sizeof xi);
        z += xi * wj[i];
      }
      acc += w2[j] * tanh_approx(z);
    }
    F t, m;
    std::memcpy(&t, pp.y.data() + s, sizeof t);
    std::memcpy(&m, pp.mask.data() + s, sizeof m);
    const F e = (acc - t) * m;
    sum += e * e;
  }
  double total = 0.0;
  for (int k = 0; k < L; ++k) total += static_cast<double>(sum[k]);
  return total;
}

double sse_generic(const PackedProblem& p, const float* w, size_t hidden) {
  return sse_body<4>(p, w, hidden);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define MIMIC_KERNEL_X86 1
__attribute__((target("avx2,fma"))) double sse_avx2(const PackedProblem& p, const float* w,
                                                    size_t hidden) {
  return sse_body<8>(p, w, hidden);
}
__attribute__((target("avx512f,avx2,fma"))) double sse_avx512(const PackedProblem& p,
                                                              const float* w, size_t hidden) {
  return sse_body<16>(p, w, hidden);
}
#endif

using SseFn = double (*)(const PackedProblem&, const float*, size_t);

struct Dispatch {
  SseFn fn = sse_generic;
  std::string_view name = "generic";
  Dispatch() {
#ifdef MIMIC_KERNEL_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) {
      fn = sse_avx512;
      name = "avx512";
    } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
      fn = sse_avx2;
      name = "avx2";
    }
#endif
  }
};

const Dispatch& dispatch() {
  static const Dispatch d;
  return d;
}

}  // namespace

PackedProblem pack(const Problem& problem) {
  PackedProblem p;
  p.n = problem.n;
  p.d = problem.d;
  p.npad = (problem.n + kLanes - 1) / kLanes * kLanes;
  p.x.assign(p.d * p.npad, 0.f);
  p.y.assign(p.npad, 0.f);
  p.mask.assign(p.npad, 0.f);
  for (size_t s = 0; s < p.n; ++s) {
    for (size_t i = 0; i < p.d; ++i)
      p.x[i * p.npad + s] = static_cast<float>(problem.x[s * p.d + i]);
    p.y[s] = static_cast<float>(problem.y[s]);
    p.mask[s] = 1.f;
  }
  return p;
}

double sse(const PackedProblem& p, const float* w, size_t hidden) noexcept {
  return dispatch().fn(p, w, hidden);
}

std::string_view isa() noexcept { return dispatch().name; }

}  // namespace mimic::learning::detail
