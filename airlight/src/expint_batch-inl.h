// S_1(z) = e^z E_1(z), Re z ≥ 0, vectorised: the lane-wise transcription of expint.cpp's
// expint_e1_scaled, region by region (power series for |z| < 1 or |z| + Re z < 1.8: e1_series;
// Taylor series about the nearest node of the 1/4-grid for |z| ≤ 5.8, nodes gathered from
// expint.cpp's table: e1_scaled_taylor; the J-fraction from its tail beyond, each lane starting
// at its own a-priori term count: e1_scaled_cf), each region evaluated only when some lane
// needs it and merged by masked selects. The two ends of a vector of segments run in the same
// loops (two independent dependency chains). The series runs until every lane has converged
// (converged lanes are frozen; the test runs every second term); the Taylor series takes the
// term count its lanes' |z - z0|/|z0| require (≤ 25, the scalar count). Lanes with |z| outside
// [kTinyZ, kHugeZ] (where |z|² would under- or overflow) are left to the scalar code.
//
// Per-target code, included by batch.cpp (see batch_complex-inl.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "expint_detail.hpp"

#if defined(HAZE_AIRLIGHT_EXPINT_BATCH_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef HAZE_AIRLIGHT_EXPINT_BATCH_INL_H_
#undef HAZE_AIRLIGHT_EXPINT_BATCH_INL_H_
#else
#define HAZE_AIRLIGHT_EXPINT_BATCH_INL_H_
#endif

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "batch_complex-inl.h"

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr double kEuler = 0.57721566490153286060651209008240243;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Domain of the vector S_1 (outside it the scalar path is used).
constexpr double kTinyZ = 1e-100, kHugeZ = 1e100;

// The kernels below evaluate P independent vectors of arguments in one loop (P = 2: the two
// ends of a vector of segments): the loops are latency-bound recurrences (a division per step
// in the fraction), so a second chain in the same loop costs little.

// e^z · E_1(z), E_1 by its power series (e1_series).
template <int P>
HWY_INLINE void E1Series(D d, const C* zin, const M* m, C* out) {
  C z[P], head[P], term[P], sum[P], mz[P];
  M live[P];
  const V tol = hn::Set(d, 0.25 * kEps * kEps);
  for (int p = 0; p < P; ++p) {
    z[p] = CSelect(m[p], zin[p], CSet(d, 0.5, -0.5));
    const V r = hn::Sqrt(CNorm(z[p]));
    // -γ - log z, arg z = atan2(Im z, Re z) with Re z ≥ 0.
    const V arg = hn::CopySign(Atan2FirstQuadrant(d, hn::Abs(z[p].im), z[p].re), z[p].im);
    head[p] = {hn::Sub(hn::Set(d, -kEuler), hn::Log(d, r)), hn::Neg(arg)};
    term[p] = CSet(d, 1, 0);
    sum[p] = CSet(d, 0, 0);
    mz[p] = {hn::Neg(z[p].re), hn::Neg(z[p].im)};
    live[p] = m[p];
  }
  // Converged lanes are frozen. The test runs on every second term: a lane may take one term
  // beyond the scalar stopping point, which is below half an ulp of its sum.
  for (int k = 1; k < 500; k += 2) {
    const V inv_k = hn::Set(d, 1.0 / k), inv_k1 = hn::Set(d, 1.0 / (k + 1));
    bool any = false;
    for (int p = 0; p < P; ++p) {
      term[p] = CMul(term[p], CScale(mz[p], inv_k));
      sum[p] = CSelect(live[p], CAdd(sum[p], CScale(term[p], inv_k)), sum[p]);
      term[p] = CMul(term[p], CScale(mz[p], inv_k1));
      const C add = CScale(term[p], inv_k1);
      sum[p] = CSelect(live[p], CAdd(sum[p], add), sum[p]);
      const M converged = hn::Le(CNorm(add), hn::Mul(tol, CNorm(CSub(head[p], sum[p]))));
      live[p] = hn::AndNot(converged, live[p]);
      any = any || !hn::AllFalse(d, live[p]);
    }
    if (!any) break;
  }
  for (int p = 0; p < P; ++p) {
    const C e1 = CSub(head[p], sum[p]);
    const V ex = hn::Exp(d, z[p].re);
    const C ez{hn::Mul(ex, hn::Cos(d, z[p].im)), hn::Mul(ex, hn::Sin(d, z[p].im))};
    out[p] = CMul(ez, e1);
  }
}

// Taylor series about the nearest grid node (e1_scaled_taylor).
template <int P>
HWY_INLINE void E1Taylor(D d, const C* zin, const M* m, C* out) {
  const DI di;
  const double step = detail::e1_taylor_step;
  const int half = (detail::e1_taylor_ny - 1) / 2;
  const double* nodes = reinterpret_cast<const double*>(detail::e1_taylor_node_values());
  C a[P], delta[P], w[P], pw[P], dn[P], sum[P];
  V lane_terms[P];
  int terms = 0;
  HWY_ALIGN double lane_counts[kMaxLanes];
  for (int p = 0; p < P; ++p) {
    const C z = CSelect(m[p], zin[p], CSet(d, 1.5, 0));
    const V fi = hn::Min(hn::Max(hn::Round(hn::Mul(z.re, hn::Set(d, 1 / step))), hn::Zero(d)),
                         hn::Set(d, detail::e1_taylor_nx - 1));
    const V fj = hn::Min(hn::Max(hn::Round(hn::Mul(z.im, hn::Set(d, 1 / step))), hn::Set(d, -half)),
                         hn::Set(d, half));
    const V flat = hn::MulAdd(fi, hn::Set(d, detail::e1_taylor_ny), hn::Add(fj, hn::Set(d, half)));
    const auto idx = hn::ShiftLeft<1>(hn::ConvertTo(di, flat));  // interleaved re, im
    a[p] = {hn::GatherIndex(d, nodes, idx), hn::GatherIndex(d, nodes, hn::Add(idx, hn::Set(di, 1)))};
    const C z0{hn::Mul(fi, hn::Set(d, step)), hn::Mul(fj, hn::Set(d, step))};
    delta[p] = CSub(z, z0);
    const C inv = CRecipSmith(d, z0);
    w[p] = {hn::Neg(inv.re), hn::Neg(inv.im)};
    pw[p] = CSet(d, 1, 0);
    dn[p] = CSet(d, 1, 0);
    sum[p] = a[p];
    // Each lane's own term count (detail::e1_taylor_term_count, as the scalar path): the
    // loop runs to the largest and a lane stops adding at its own.
    const V rho = hn::Sqrt(hn::Mul(CNorm(delta[p]), CNorm(inv)));
    const V m_count = hn::Ceil(hn::Div(hn::Set(d, std::log(1e-17)), hn::Log(d, hn::Max(rho, hn::Set(d, 1e-300)))));
    lane_terms[p] = hn::IfThenElse(hn::Lt(rho, hn::Set(d, 0.2)),
                                   hn::Min(hn::Add(m_count, hn::Set(d, 1.0)), hn::Set(d, detail::e1_taylor_terms)),
                                   hn::Set(d, detail::e1_taylor_terms));
    lane_terms[p] = hn::IfThenElse(m[p], lane_terms[p], hn::Set(d, 1.0));
    hn::Store(lane_terms[p], d, lane_counts);
    for (std::size_t i = 0; i < hn::Lanes(d); ++i) terms = std::max(terms, static_cast<int>(lane_counts[i]));
  }
  for (int n = 1; n <= terms; ++n) {
    const V inv_n = hn::Set(d, 1.0 / n);
    const V vn = hn::Set(d, n);
    for (int p = 0; p < P; ++p) {
      pw[p] = CMul(pw[p], w[p]);
      a[p] = CScale(CAdd(a[p], pw[p]), inv_n);
      dn[p] = CMul(dn[p], delta[p]);
      sum[p] = CSelect(hn::Le(vn, lane_terms[p]), CAdd(sum[p], CMul(a[p], dn[p])), sum[p]);
    }
  }
  for (int p = 0; p < P; ++p) out[p] = sum[p];
}

// The J-fraction from its tail (e1_scaled_cf), each lane with its own a-priori term count:
// the loop runs to the largest, and a lane starts (t = z + 1 + 2K) at its own K.
template <int P>
HWY_INLINE void E1Fraction(D d, const C* zin, const M* m, C* out) {
  HWY_ALIGN double re[kMaxLanes], im[kMaxLanes], count[kMaxLanes];
  C z[P], t[P];
  V lane_terms[P];
  int terms = 0;
  for (int p = 0; p < P; ++p) {
    z[p] = CSelect(m[p], zin[p], CSet(d, 64, 0));
    hn::Store(z[p].re, d, re);
    hn::Store(z[p].im, d, im);
    for (std::size_t i = 0; i < hn::Lanes(d); ++i) {
      const int k = detail::e1_cf_term_count({re[i], im[i]});
      count[i] = k;
      terms = std::max(terms, k);
    }
    lane_terms[p] = hn::Load(d, count);
    t[p] = {hn::Add(z[p].re, hn::MulAdd(hn::Set(d, 2.0), lane_terms[p], hn::Set(d, 1.0))), z[p].im};
  }
  for (int i = terms; i >= 1; --i) {
    const V a = hn::Set(d, -static_cast<double>(i) * static_cast<double>(i));
    const V b = hn::Set(d, 2.0 * i - 1), vi = hn::Set(d, i);
    for (int p = 0; p < P; ++p) {
      const C r = CRecip(d, t[p]);
      const C next{hn::Add(hn::Add(z[p].re, b), hn::Mul(a, r.re)), hn::Add(z[p].im, hn::Mul(a, r.im))};
      t[p] = CSelect(hn::Le(vi, lane_terms[p]), next, t[p]);
    }
  }
  for (int p = 0; p < P; ++p) out[p] = CRecipSmith(d, t[p]);
}

// S_1(z[p]) on the lanes of active[p] (|z| ∈ [1e-100, 1e100], Re z ≥ 0); 0 elsewhere. Each
// region runs when any lane of any of the P vectors lies in it.
template <int P>
HWY_INLINE void E1Scaled(D d, const C* z, const M* active, C* out) {
  M series[P], taylor[P], fraction[P];
  bool any[3] = {false, false, false};
  for (int p = 0; p < P; ++p) {
    const V r = hn::Sqrt(CNorm(CSelect(active[p], z[p], CSet(d, 1, 0))));
    series[p] = hn::And(active[p], hn::Or(hn::Lt(r, hn::Set(d, detail::e1_series_radius)),
                                          hn::Lt(hn::Add(r, z[p].re), hn::Set(d, detail::e1_series_band))));
    const M rest = hn::AndNot(series[p], active[p]);
    taylor[p] = hn::And(rest, hn::Le(r, hn::Set(d, detail::e1_taylor_radius)));
    fraction[p] = hn::AndNot(taylor[p], rest);
    any[0] = any[0] || !hn::AllFalse(d, series[p]);
    any[1] = any[1] || !hn::AllFalse(d, taylor[p]);
    any[2] = any[2] || !hn::AllFalse(d, fraction[p]);
    out[p] = CSet(d, 0, 0);
  }
  C part[P];
  if (any[0]) {
    E1Series<P>(d, z, series, part);
    for (int p = 0; p < P; ++p) out[p] = CSelect(series[p], part[p], out[p]);
  }
  if (any[1]) {
    E1Taylor<P>(d, z, taylor, part);
    for (int p = 0; p < P; ++p) out[p] = CSelect(taylor[p], part[p], out[p]);
  }
  if (any[2]) {
    E1Fraction<P>(d, z, fraction, part);
    for (int p = 0; p < P; ++p) out[p] = CSelect(fraction[p], part[p], out[p]);
  }
}

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // HAZE_AIRLIGHT_EXPINT_BATCH_INL_H_
