// Runtime-dispatched SIMD kernels (see simd.hpp). Highway compiles this file once per
// target instruction set and picks the best one the CPU supports at the first call.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "haze/airlight/simd.hpp"

#include <vector>

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Clenshaw for the Legendre three-term recurrence
//   P_{k+1} = ((2k+1) x P_k - k P_{k-1}) / (k+1):
//   b_k = c_k + (2k+1)/(k+1) x b_{k+1} - (k+1)/(k+2) b_{k+2},  f = b_0.
void LegendreSeriesBatch(const double* HWY_RESTRICT c, int order, const double* HWY_RESTRICT x,
                         double* HWY_RESTRICT out, size_t count, const double* HWY_RESTRICT alpha_tab,
                         const double* HWY_RESTRICT beta_tab) {
  const hn::ScalableTag<double> d;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  // Four vectors per pass: each step of the recurrence depends on the previous one (two
  // dependent multiply-adds), so one vector at a time leaves the FMA pipes mostly idle. The
  // arithmetic per lane is unchanged (same bits).
  for (; i + 4 * lanes <= count; i += 4 * lanes) {
    const auto x0 = hn::LoadU(d, x + i), x1 = hn::LoadU(d, x + i + lanes);
    const auto x2 = hn::LoadU(d, x + i + 2 * lanes), x3 = hn::LoadU(d, x + i + 3 * lanes);
    auto p0 = hn::Zero(d), p1 = hn::Zero(d), p2 = hn::Zero(d), p3 = hn::Zero(d);
    auto q0 = hn::Zero(d), q1 = hn::Zero(d), q2 = hn::Zero(d), q3 = hn::Zero(d);
    for (int k = order; k >= 0; --k) {
      const auto alpha = hn::Set(d, alpha_tab[k]);
      const auto beta = hn::Set(d, beta_tab[k]);
      const auto ck = hn::Set(d, c[k]);
      const auto n0 = hn::MulAdd(hn::Mul(alpha, x0), p0, hn::MulAdd(beta, q0, ck));
      const auto n1 = hn::MulAdd(hn::Mul(alpha, x1), p1, hn::MulAdd(beta, q1, ck));
      const auto n2 = hn::MulAdd(hn::Mul(alpha, x2), p2, hn::MulAdd(beta, q2, ck));
      const auto n3 = hn::MulAdd(hn::Mul(alpha, x3), p3, hn::MulAdd(beta, q3, ck));
      q0 = p0;
      q1 = p1;
      q2 = p2;
      q3 = p3;
      p0 = n0;
      p1 = n1;
      p2 = n2;
      p3 = n3;
    }
    hn::StoreU(p0, d, out + i);
    hn::StoreU(p1, d, out + i + lanes);
    hn::StoreU(p2, d, out + i + 2 * lanes);
    hn::StoreU(p3, d, out + i + 3 * lanes);
  }
  for (; i + lanes <= count; i += lanes) {
    const auto xv = hn::LoadU(d, x + i);
    auto b1 = hn::Zero(d);
    auto b2 = hn::Zero(d);
    for (int k = order; k >= 0; --k) {
      const auto alpha = hn::Set(d, alpha_tab[k]);
      const auto beta = hn::Set(d, beta_tab[k]);
      const auto b0 = hn::MulAdd(hn::Mul(alpha, xv), b1, hn::MulAdd(beta, b2, hn::Set(d, c[k])));
      b2 = b1;
      b1 = b0;
    }
    hn::StoreU(b1, d, out + i);
  }
  for (; i < count; ++i) {
    double b1 = 0, b2 = 0;
    for (int k = order; k >= 0; --k) {
      const double b0 = c[k] + alpha_tab[k] * x[i] * b1 + beta_tab[k] * b2;
      b2 = b1;
      b1 = b0;
    }
    out[i] = b1;
  }
}

// Block polynomials at two points (see block_polynomials_2 in simd.hpp): for each column j,
// q_j(x) = Σ_{r<B} w[r·J + j] x^r by Horner over r, at x = a and x = b, the columns in SIMD
// lanes (independent chains; the accumulators stay in registers over r).
void BlockPolynomials2(const double* HWY_RESTRICT wr, const double* HWY_RESTRICT wi, size_t B, size_t J,
                       double ar, double ai, double br, double bi, double* HWY_RESTRICT q) {
  const hn::ScalableTag<double> d;
  const size_t lanes = hn::Lanes(d);
  const auto var = hn::Set(d, ar), vai = hn::Set(d, ai), vbr = hn::Set(d, br), vbi = hn::Set(d, bi);
  size_t j = 0;
  for (; j + lanes <= J; j += lanes) {
    auto pr = hn::Zero(d), pi = hn::Zero(d), qr = hn::Zero(d), qi = hn::Zero(d);
    for (size_t r = B; r-- > 0;) {
      const auto cr = hn::LoadU(d, wr + r * J + j), ci = hn::LoadU(d, wi + r * J + j);
      // (p·a + c): re = p_r a_r - p_i a_i + c_r, im = p_r a_i + p_i a_r + c_i.
      const auto npr = hn::MulAdd(pr, var, hn::NegMulAdd(pi, vai, cr));
      const auto npi = hn::MulAdd(pr, vai, hn::MulAdd(pi, var, ci));
      const auto nqr = hn::MulAdd(qr, vbr, hn::NegMulAdd(qi, vbi, cr));
      const auto nqi = hn::MulAdd(qr, vbi, hn::MulAdd(qi, vbr, ci));
      pr = npr;
      pi = npi;
      qr = nqr;
      qi = nqi;
    }
    hn::StoreU(pr, d, q + j);
    hn::StoreU(pi, d, q + J + j);
    hn::StoreU(qr, d, q + 2 * J + j);
    hn::StoreU(qi, d, q + 3 * J + j);
  }
  for (; j < J; ++j) {
    double pr = 0, pi = 0, qr = 0, qi = 0;
    for (size_t r = B; r-- > 0;) {
      const double cr = wr[r * J + j], ci = wi[r * J + j];
      const double npr = pr * ar - pi * ai + cr, npi = pr * ai + pi * ar + ci;
      const double nqr = qr * br - qi * bi + cr, nqi = qr * bi + qi * br + ci;
      pr = npr;
      pi = npi;
      qr = nqr;
      qi = nqi;
    }
    q[j] = pr;
    q[J + j] = pi;
    q[2 * J + j] = qr;
    q[3 * J + j] = qi;
  }
}

// Radix-2 butterflies of fft_split (simd.hpp) on bit-reversed split data.
void FftSplitStages(double* HWY_RESTRICT re, double* HWY_RESTRICT im, size_t m,
                    const double* HWY_RESTRICT twr, const double* HWY_RESTRICT twi) {
  const hn::ScalableTag<double> d;
  const size_t lanes = hn::Lanes(d);
  for (size_t len = 2; len <= m; len <<= 1) {
    const size_t half = len / 2;
    const double* wr = twr + half - 1;  // stage twiddles e^{-2πi j/len}, j < half
    const double* wi = twi + half - 1;
    if (half >= lanes) {
      for (size_t i = 0; i < m; i += len)
        for (size_t j = 0; j < half; j += lanes) {
          double* pr = re + i + j;
          double* pi = im + i + j;
          const auto ar = hn::LoadU(d, pr), ai = hn::LoadU(d, pi);
          const auto br = hn::LoadU(d, pr + half), bi = hn::LoadU(d, pi + half);
          const auto cr = hn::LoadU(d, wr + j), ci = hn::LoadU(d, wi + j);
          const auto vr = hn::Sub(hn::Mul(br, cr), hn::Mul(bi, ci));
          const auto vi = hn::Add(hn::Mul(br, ci), hn::Mul(bi, cr));
          hn::StoreU(hn::Add(ar, vr), d, pr);
          hn::StoreU(hn::Add(ai, vi), d, pi);
          hn::StoreU(hn::Sub(ar, vr), d, pr + half);
          hn::StoreU(hn::Sub(ai, vi), d, pi + half);
        }
    } else {
      for (size_t i = 0; i < m; i += len)
        for (size_t j = 0; j < half; ++j) {
          double* pr = re + i + j;
          double* pi = im + i + j;
          const double vr = pr[half] * wr[j] - pi[half] * wi[j], vi = pr[half] * wi[j] + pi[half] * wr[j];
          const double ar = pr[0], ai = pi[0];
          pr[0] = ar + vr;
          pi[0] = ai + vi;
          pr[half] = ar - vr;
          pi[half] = ai - vi;
        }
    }
  }
}

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace haze::airlight {

HWY_EXPORT(LegendreSeriesBatch);
HWY_EXPORT(BlockPolynomials2);
HWY_EXPORT(FftSplitStages);

namespace {
// The recurrence factors α_k = (2k+1)/(k+1), β_k = -(k+1)/(k+2), tabulated once up to
// kTabulated and computed into a scratch vector above it.
constexpr int kTabulated = 4096;
struct RecurrenceFactors {
  std::vector<double> alpha, beta;
  explicit RecurrenceFactors(int n) : alpha(n + 1), beta(n + 1) {
    for (int k = 0; k <= n; ++k) {
      alpha[k] = (2.0 * k + 1.0) / (k + 1.0);
      beta[k] = -(k + 1.0) / (k + 2.0);
    }
  }
};
}  // namespace

void legendre_series_batch(const double* c, int order, const double* x, double* out,
                           std::size_t count) {
  static const RecurrenceFactors table(kTabulated);
  if (order <= kTabulated) {
    HWY_DYNAMIC_DISPATCH(LegendreSeriesBatch)(c, order, x, out, count, table.alpha.data(), table.beta.data());
  } else {
    const RecurrenceFactors f(order);
    HWY_DYNAMIC_DISPATCH(LegendreSeriesBatch)(c, order, x, out, count, f.alpha.data(), f.beta.data());
  }
}

void block_polynomials_2(const double* wr, const double* wi, std::size_t B, std::size_t J,
                         std::complex<double> a, std::complex<double> b, double* q) {
  HWY_DYNAMIC_DISPATCH(BlockPolynomials2)(wr, wi, B, J, a.real(), a.imag(), b.real(), b.imag(), q);
}

void fft_split(double* re, double* im, std::size_t m, const double* twiddle_re,
               const double* twiddle_im) {
  HWY_DYNAMIC_DISPATCH(FftSplitStages)(re, im, m, twiddle_re, twiddle_im);
}

const char* simd_target_name() {
  // The dispatcher picks the best target that is both supported and compiled in; in
  // Highway's encoding a better target has a lower bit.
  const int64_t targets = hwy::SupportedTargets() & HWY_TARGETS;
  const int64_t best = targets & -targets;
  return hwy::TargetName(best);
}

}  // namespace haze::airlight
#endif
