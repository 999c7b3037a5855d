// Runtime-dispatched SIMD kernels (see simd.hpp). Highway compiles this file once per
// target instruction set and picks the best one the CPU supports at the first call.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "haze/airlight/simd.hpp"
#include "simd_detail.hpp"

#include <algorithm>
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

// convolve_trig (simd_detail.hpp): γ_k = Σ_i p_i δ_{k-i} for k = 0..n, the outputs in SIMD lanes
// (L consecutive k per vector) and the sum over i in four accumulators per block (the products
// pr·dr, pi·di, pr·di, pi·dr: four independent chains of fused multiply-adds), so nothing is
// stored until a block is done. δ is read from a zero-padded array, so each load of L
// consecutive δ_{k-i} needs no bounds test and terms with |k - i| > ni add zero.
void ConvolveTrig(const double* HWY_RESTRICT pr, const double* HWY_RESTRICT pim, int no, bool alternating,
                  const double* HWY_RESTRICT dr, const double* HWY_RESTRICT dim, int ni, int n,
                  double* HWY_RESTRICT gr, double* HWY_RESTRICT gi) {
  const hn::ScalableTag<double> d;
  const int L = static_cast<int>(hn::Lanes(d));
  // δ_j at dr[kConvolvePad + ni + j], zero for |j| > ni within the padding.
  const double* d0r = dr + kConvolvePad + ni;
  const double* d0i = dim + kConvolvePad + ni;
  for (int k0 = 0; k0 <= n; k0 += L) {
    const int i_lo = std::max(-no, k0 - ni), i_hi = std::min(no, k0 + L - 1 + ni);
    auto a = hn::Zero(d), b = hn::Zero(d), c = hn::Zero(d), e = hn::Zero(d);
    if (alternating) {
      // p_i real for even i and imaginary for odd i: the other two products are exact zeros.
      for (int i = i_lo; i <= i_hi; ++i) {
        const auto x_r = hn::LoadU(d, d0r + k0 - i), x_i = hn::LoadU(d, d0i + k0 - i);
        if ((i & 1) == 0) {
          const auto p_r = hn::Set(d, pr[i + no]);
          a = hn::MulAdd(p_r, x_r, a);
          c = hn::MulAdd(p_r, x_i, c);
        } else {
          const auto p_i = hn::Set(d, pim[i + no]);
          b = hn::MulAdd(p_i, x_i, b);
          e = hn::MulAdd(p_i, x_r, e);
        }
      }
    } else {
      for (int i = i_lo; i <= i_hi; ++i) {
        const auto p_r = hn::Set(d, pr[i + no]), p_i = hn::Set(d, pim[i + no]);
        const auto x_r = hn::LoadU(d, d0r + k0 - i), x_i = hn::LoadU(d, d0i + k0 - i);
        a = hn::MulAdd(p_r, x_r, a);
        b = hn::MulAdd(p_i, x_i, b);
        c = hn::MulAdd(p_r, x_i, c);
        e = hn::MulAdd(p_i, x_r, e);
      }
    }
    hn::StoreU(hn::Sub(a, b), d, gr + k0);
    hn::StoreU(hn::Add(c, e), d, gi + k0);
  }
}

// legendre_fourier (simd.hpp): Clenshaw's recurrence for the Legendre series on cosine-series
// coefficient vectors, B_k = c_k + α_k (r cos φ) B_{k+1} + β_k B_{k+2}, where (r cos φ)·B has
// coefficients (r/2)(b_{j-1} + b_{j+1}), b_{-1} = b_1. Layout lane-major: coefficient j is lane
// j / W of vector j % W (W vectors), so the neighbours j ± 1 are the same lane of the next or
// previous vector, except across the two ends, where one lane permutation of the first or last
// vector supplies them (b_{-1} = b_1 at lane 0, zero past the top). Every step runs over all W
// vectors (the coefficients past B_k's degree stay zero) with same-address loads and stores
// only (an offset layout made every step wait on store-to-load forwarding of straddled stores).
void LegendreFourier(const double* HWY_RESTRICT c, int order, double r, double* HWY_RESTRICT out,
                     double* HWY_RESTRICT scratch, const double* HWY_RESTRICT alpha_tab,
                     const double* HWY_RESTRICT beta_tab) {
  const hn::ScalableTag<double> d;
  const size_t L = hn::Lanes(d);
  const size_t n1 = static_cast<size_t>(order) + 1;
  const size_t W = (n1 + L - 1) / L;
  // Whole vectors at 64-byte boundaries: a store that splits a cache line is not forwarded
  // to the next step's load of the same vector (measured: 3x slower).
  const uintptr_t misalign = reinterpret_cast<uintptr_t>(scratch) % 64;
  double* base = scratch + (misalign ? (64 - misalign) / sizeof(double) : 0);
  double* b0 = base;
  double* b1 = base + W * L;
  double* b2 = base + 2 * W * L;
  for (size_t i = 0; i < 3 * W * L; ++i) base[i] = 0;
  HWY_ALIGN int64_t idx_down[HWY_MAX_BYTES / sizeof(double)];
  HWY_ALIGN int64_t idx_up[HWY_MAX_BYTES / sizeof(double)];
  for (size_t l = 0; l < L; ++l) {
    idx_down[l] = static_cast<int64_t>(l + 1 < L ? l + 1 : l);
    idx_up[l] = static_cast<int64_t>(l > 0 ? l - 1 : 0);
  }
  const auto down = hn::SetTableIndices(d, idx_down);
  const auto up = hn::SetTableIndices(d, idx_up);
  const auto below_top = hn::FirstN(d, L - 1);
  const auto lane0 = hn::FirstN(d, 1);
  // The first and last vectors of B_{k+1} and its b_1 (vector 1 lane 0, or vector 0 lane 1 when
  // W = 1) are carried in registers, and each step forms its first and last vectors before the
  // others: the next step's wrap-around neighbours then do not wait for the whole step.
  auto first = hn::Zero(d), last = hn::Zero(d);
  double mirror = 0;
  for (int k = order; k >= 0; --k) {
    const auto ak = hn::Set(d, 0.5 * r * alpha_tab[k]);
    const auto bk = hn::Set(d, beta_tab[k]);
    const auto after_last = hn::IfThenElseZero(below_top, hn::TableLookupLanes(first, down));
    const auto before_first = hn::IfThenElse(lane0, hn::Set(d, mirror), hn::TableLookupLanes(last, up));
    auto r0 = hn::MulAdd(ak, hn::Add(before_first, W >= 2 ? hn::LoadU(d, b1 + L) : after_last),
                         hn::Mul(bk, hn::LoadU(d, b2)));
    r0 = hn::Add(r0, hn::IfThenElseZero(lane0, hn::Set(d, c[k])));
    hn::StoreU(r0, d, b0);
    auto rl = r0;
    if (W >= 2) {
      rl = hn::MulAdd(ak, hn::Add(hn::LoadU(d, b1 + (W - 2) * L), after_last), hn::Mul(bk, hn::LoadU(d, b2 + (W - 1) * L)));
      hn::StoreU(rl, d, b0 + (W - 1) * L);
    }
    for (size_t v = 1; v + 1 < W; ++v) {
      const auto left = hn::LoadU(d, b1 + (v - 1) * L), right = hn::LoadU(d, b1 + (v + 1) * L);
      hn::StoreU(hn::MulAdd(ak, hn::Add(left, right), hn::Mul(bk, hn::LoadU(d, b2 + v * L))), d, b0 + v * L);
    }
    first = r0;
    last = rl;
    mirror = n1 < 2 ? 0.0 : W == 1 ? hn::ExtractLane(r0, 1) : W == 2 ? hn::GetLane(rl) : b0[L];
    double* t = b2;
    b2 = b1;
    b1 = b0;
    b0 = t;
  }
  for (size_t j = 0; j < n1; ++j) out[j] = b1[(j % W) * L + j / W];
}

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace haze::airlight {

HWY_EXPORT(LegendreSeriesBatch);
HWY_EXPORT(BlockPolynomials2);
HWY_EXPORT(LegendreFourier);
HWY_EXPORT(ConvolveTrig);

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
// Calls f(α, β) with the factors up to `order`: the shared table, or a scratch one above it.
template <class F>
void with_recurrence_factors(int order, F&& f) {
  static const RecurrenceFactors table(kTabulated);
  if (order <= kTabulated) {
    f(table.alpha.data(), table.beta.data());
  } else {
    const RecurrenceFactors local(order);
    f(local.alpha.data(), local.beta.data());
  }
}
}  // namespace

void legendre_series_batch(const double* c, int order, const double* x, double* out,
                           std::size_t count) {
  with_recurrence_factors(order, [&](const double* alpha, const double* beta) {
    HWY_DYNAMIC_DISPATCH(LegendreSeriesBatch)(c, order, x, out, count, alpha, beta);
  });
}

void block_polynomials_2(const double* wr, const double* wi, std::size_t B, std::size_t J,
                         std::complex<double> a, std::complex<double> b, double* q) {
  HWY_DYNAMIC_DISPATCH(BlockPolynomials2)(wr, wi, B, J, a.real(), a.imag(), b.real(), b.imag(), q);
}

std::size_t legendre_fourier_scratch(int order) {
  // 3 W·L ≤ 3 (order + L) with L ≤ 16 lanes of double, and up to 7 doubles to a 64-byte boundary.
  return 3 * (static_cast<std::size_t>(order) + 1 + 16) + 8;
}

void legendre_fourier(const double* c, int order, double r, double* out, double* scratch) {
  with_recurrence_factors(order, [&](const double* alpha, const double* beta) {
    HWY_DYNAMIC_DISPATCH(LegendreFourier)(c, order, r, out, scratch, alpha, beta);
  });
}

void convolve_trig(const double* pr, const double* pi, int no, bool alternating, const double* dr, const double* di,
                   int ni, int n, double* gr, double* gi) {
  HWY_DYNAMIC_DISPATCH(ConvolveTrig)(pr, pi, no, alternating, dr, di, ni, n, gr, gi);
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
