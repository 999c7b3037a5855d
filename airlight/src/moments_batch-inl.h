// The trigonometric moments' routes, vectorised: the lane-wise transcription of moments.cpp,
// function by function, for a vector of segments of ClosedFormBatch (batch.cpp).
//
//  SegmentEnds       segment_ends: v, Δv, Δθ and the log prefactor, formed as in moments.cpp
//                    (u by geometry.cpp's double-double ray_light_u: UOfT).
//  ChooseRoutes      the route choice of trig_moments (same tests in the same order).
//  ShortIntervalSum  moments_short, the 12-point Gauss-Legendre rule (sin/cos of δ/2 ≤ 0.1 by
//                    Taylor polynomials, as sin_cos_small).
//  MomentZero        M_0 = 2 Im J_1 through S_1 at both ends (expint_batch-inl.h).
//  RecurrenceSum     the routes k ≥ 1 (trig_moment_sum): M_0, then per lane
//  ForwardSum        the forward recurrence or
//  OlverSum          Olver's boundary-value solve (olver_route_sum): OlverEliminate goes on
//                    until the last lane has reached its own stopping index K (the first of
//                    moments.cpp's four levels whose boundary estimate holds for the lane's
//                    ends, the ends' asymptotic series evaluated lane-wise by EndSeries as
//                    end_series does), AdjointBackSubstitution (solve_level) and BlockSums
//                    (block_sums) start each lane there; PowerLanes, ParticularEnd and
//                    SeriesBoundary are power_double, particular_boundary and
//                    series_boundary.
// Each runs over the vector with per-lane masks; the sums Σ γ_k M_k are accumulated in the
// scalar order.
//
// Per-target code, included by batch.cpp (see batch_complex-inl.h).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "expint_detail.hpp"
#include "haze/airlight/batch.hpp"
#include "haze/airlight/gauss_legendre.hpp"

#if defined(HAZE_AIRLIGHT_MOMENTS_BATCH_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef HAZE_AIRLIGHT_MOMENTS_BATCH_INL_H_
#undef HAZE_AIRLIGHT_MOMENTS_BATCH_INL_H_
#else
#define HAZE_AIRLIGHT_MOMENTS_BATCH_INL_H_
#endif

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "batch_complex-inl.h"
#include "expint_batch-inl.h"

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// v = u + sqrt(1 + u²) without cancellation, s = sqrt(1 + u²) (v_of_u in moments.cpp).
HWY_INLINE void VOfU(D d, V u, V& v, V& s) {
  const V one = hn::Set(d, 1.0);
  const V au = hn::Abs(u);
  // hypot(1, u) = |u| to rounding once |u| > 1e8.
  s = hn::IfThenElse(hn::Gt(au, hn::Set(d, 1e8)), au, hn::Sqrt(hn::Add(hn::Mul(u, u), one)));
  v = hn::IfThenElse(hn::Ge(u, hn::Zero(d)), hn::Add(u, s), hn::Div(one, hn::Sub(s, u)));
}

// u = (t - x_h)/h with x_h = x_h + x_h_lo in double-double (ray_light_u in geometry.cpp).
HWY_INLINE V UOfT(D d, V t, V xh, V xh_lo, V h) {
  // two_sum(t, -x_h)
  const V nxh = hn::Neg(xh);
  const V s = hn::Add(t, nxh);
  const V bb = hn::Sub(s, t);
  const V e = hn::Add(hn::Sub(t, hn::Sub(s, bb)), hn::Sub(nxh, bb));
  // + (-x_h_lo): two_sum(s, -x_h_lo), then the low parts, then quick_two_sum.
  const V nlo = hn::Neg(xh_lo);
  const V s2 = hn::Add(s, nlo);
  const V bb2 = hn::Sub(s2, s);
  V e2 = hn::Add(hn::Sub(s, hn::Sub(s2, bb2)), hn::Sub(nlo, bb2));
  e2 = hn::Add(e2, e);
  const V hi = hn::Add(s2, e2);
  const V lo = hn::Sub(e2, hn::Sub(hi, s2));
  (void)d;
  return hn::Div(hn::Add(hi, lo), h);
}

// Quantities at one end of the interval (end_at in moments.cpp); v = +∞ gives e = i, 0, 0.
struct End {
  C e;
  V one_minus_sin, re_inv;
};

HWY_INLINE End EndAt(D d, V v) {
  const V one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const M small = hn::Le(v, one);
  const V w = hn::IfThenElse(small, v, hn::Div(one, v));
  const V w2 = hn::Mul(w, w);
  const V den = hn::Add(one, w2);
  const V tw = hn::Mul(two, w);
  const V e_re = hn::Div(tw, den);
  const V e_im = hn::Div(hn::IfThenElse(small, hn::Sub(w2, one), hn::Sub(one, w2)), den);
  const V oms = hn::Div(hn::IfThenElse(small, two, hn::Mul(tw, w)), den);
  const V re_inv = hn::Div(w, den);
  return {{e_re, e_im}, oms, re_inv};
}

// moments.cpp end_series lane by lane, on the lanes of `active`: returns the lanes whose series
// converged, with their Σ_m i^m ε_m in sum (each lane stops at its own term, as the scalar).
HWY_INLINE M EndSeries(D d, const End& e, V H, V kk, double tolerance, M active, C& sum) {
  using detail::kEndSeriesTerms;
  using detail::kInverseInteger;
  const V one = hn::Set(d, 1.0), zero = hn::Zero(d);
  const V tol = hn::Set(d, tolerance), diverge = hn::Set(d, detail::kEndSeriesDiverge);
  const V q = e.one_minus_sin;
  M act = hn::And(active, hn::Gt(q, zero));
  const V kinv = hn::Div(one, kk), hk = hn::Mul(H, kinv), iq = hn::Div(one, hn::IfThenElse(act, q, one));
  act = hn::And(act, hn::Le(hn::Mul(hk, iq), hn::Set(d, detail::kEndSeriesFirstTermLimit)));
  const V qd[4] = {hn::Neg(e.e.im), hn::Neg(e.e.re), e.e.im, e.e.re};
  V Q[kEndSeriesTerms], t[kEndSeriesTerms], u[kEndSeriesTerms];
  t[0] = one;
  u[0] = zero;
  V r = one;
  double fact = 1;
  V re = one, im = zero, prev = one;
  M ok = hn::FirstN(d, 0);
  for (int m = 0; m + 1 < kEndSeriesTerms && !hn::AllFalse(d, act); ++m) {
    if (m >= 1) {
      r = hn::Mul(hn::Mul(r, kinv), hn::Set(d, kInverseInteger[m]));
      Q[m] = hn::Mul(qd[m & 3], r);
    }
    V acc = zero;
    for (int j = m; j >= 1; --j) acc = hn::Add(acc, hn::Mul(Q[j], u[m + 1 - j]));
    acc = hn::Add(acc, hn::Mul(hk, t[m]));
    const V tn = hn::Neg(hn::Mul(hn::Mul(acc, iq), hn::Set(d, kInverseInteger[m + 1])));
    t[m + 1] = tn;
    u[m + 1] = hn::Mul(hn::Set(d, static_cast<double>(m + 1)), tn);
    fact = fact * static_cast<double>(m + 1);
    const V ev = hn::Mul(hn::Set(d, fact), tn);
    switch ((m + 1) & 3) {  // i^{m+1} ε_{m+1}
      case 0: re = hn::IfThenElse(act, hn::Add(re, ev), re); break;
      case 1: im = hn::IfThenElse(act, hn::Add(im, ev), im); break;
      case 2: re = hn::IfThenElse(act, hn::Sub(re, ev), re); break;
      default: im = hn::IfThenElse(act, hn::Sub(im, ev), im); break;
    }
    const V ae = hn::Abs(ev);
    const M conv = hn::And(act, hn::And(hn::Lt(ae, tol), hn::Lt(prev, tol)));
    ok = hn::Or(ok, conv);
    const M fail = m + 1 > 4 ? hn::And(act, hn::And(hn::Gt(ae, prev), hn::Gt(ae, diverge))) : hn::FirstN(d, 0);
    act = hn::AndNot(hn::Or(conv, fail), act);
    prev = ae;
  }
  sum = {re, im};
  return ok;
}

// The 12-point Gauss-Legendre rule on [-1, 1] (as in moments.cpp).
// The ray's values in a vector: the same on every lane, or each lane's own (per-lane mode:
// BatchRay::lane_h set, `ray`'s lane_* arrays those of this one vector, γ k-major with stride
// Lanes(d); ClosedFormBatch copies them into aligned buffers).
struct RayLanes {
  const BatchRay* ray;
  bool per_lane;
  std::size_t lanes;
  V h, x_h, x_h_lo, log_h;

  RayLanes(D d, const BatchRay& r)
      : ray(&r),
        per_lane(r.lane_h != nullptr),
        lanes(hn::Lanes(d)),
        h(per_lane ? hn::Load(d, r.lane_h) : hn::Set(d, r.h)),
        x_h(per_lane ? hn::Load(d, r.lane_x_h) : hn::Set(d, r.x_h)),
        x_h_lo(per_lane ? hn::Load(d, r.lane_x_h_lo) : hn::Set(d, r.x_h_lo)),
        log_h(per_lane ? hn::Load(d, r.lane_log_h) : hn::Set(d, r.log_h)) {}
  V GammaRe(D d, int k) const {
    return per_lane ? hn::Load(d, ray->lane_gamma_re + static_cast<std::size_t>(k) * lanes)
                    : hn::Set(d, ray->gamma_re[k]);
  }
  V GammaIm(D d, int k) const {
    return per_lane ? hn::Load(d, ray->lane_gamma_im + static_cast<std::size_t>(k) * lanes)
                    : hn::Set(d, ray->gamma_im[k]);
  }
  // 2 Re(γ_k M_k)
  V GammaTerm(D d, int k, C m) const {
    const V two = hn::Set(d, 2.0);
    return hn::Mul(two, hn::Sub(hn::Mul(GammaRe(d, k), m.re), hn::Mul(GammaIm(d, k), m.im)));
  }
};

// A vector of segments' ends (segment_ends in moments.cpp): v_a, s_a = sqrt(1 + u_a²), v_b,
// Δv, Δθ, H = σt h and the log prefactor; v_b = Δv = +∞ on the lanes with t1 = +∞.
struct Ends {
  M valid, t1_inf;
  V H, va, sa, vb, dv, dtheta, log_prefactor;
};

HWY_INLINE Ends SegmentEnds(D d, const RayLanes& r, V sig, V t0, V t1) {
  const V one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V inf = hn::Set(d, std::numeric_limits<double>::infinity());
  Ends s;
  s.valid = hn::Gt(t1, t0);
  s.t1_inf = hn::Eq(t1, inf);
  const V t1f = hn::IfThenElse(s.t1_inf, t0, t1);
  V sb;
  VOfU(d, UOfT(d, t0, r.x_h, r.x_h_lo, r.h), s.va, s.sa);
  VOfU(d, UOfT(d, t1f, r.x_h, r.x_h_lo, r.h), s.vb, sb);
  s.H = hn::Mul(sig, r.h);
  s.log_prefactor = hn::Sub(hn::Neg(hn::Mul(sig, hn::Add(t0, hn::Mul(r.h, s.sa)))), r.log_h);
  const V du = hn::Div(hn::Sub(t1f, t0), r.h);
  const V ssum = hn::Add(s.sa, sb);
  s.dv = hn::Mul(du, hn::Add(hn::Div(s.va, ssum), hn::Div(s.vb, ssum)));
  s.dtheta = hn::Mul(two, Atan2FirstQuadrant(d, hn::IfThenElse(s.t1_inf, one, s.dv),
                                             hn::IfThenElse(s.t1_inf, s.va, hn::Add(one, hn::Mul(s.va, s.vb)))));
  s.vb = hn::IfThenElse(s.t1_inf, inf, s.vb);
  s.dv = hn::IfThenElse(s.t1_inf, inf, s.dv);
  return s;
}

// The short-interval route (moments_short): the 12-point Gauss-Legendre rule in θ, M_k
// accumulated node by node into `mom`, and Σ γ_k M_k in the scalar order.
HWY_INLINE V ShortIntervalSum(D d, const RayLanes& r, int n, const Ends& s, M short_lanes,
                              std::vector<double>& mom) {
  const GaussLegendreRule& gl = gauss_legendre(12);
  const std::size_t lanes = hn::Lanes(d);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V va = s.va, H = s.H;
  if (mom.size() < 2 * lanes * (n + 1)) mom.resize(2 * lanes * (n + 1));
  std::fill(mom.begin(), mom.begin() + 2 * lanes * (n + 1), 0.0);
  const End a = EndAt(d, va);
  const V half = hn::Mul(hn::Set(d, 0.5), s.dtheta);
  const V q = hn::Add(one, hn::Mul(va, va));
  for (int j = 0; j < 12; ++j) {
    const V delta = hn::Mul(half, hn::Set(d, 1 + gl.nodes[j]));
    // tan(δ/2) and e^{iδ} = (c² - s², 2sc) from the sine and cosine of x = δ/2. On this
    // route Δθ = 2 atan(Δv/(1 + v_a v_b)) ≤ 2Δv/(1 + v_a²) ≤ 0.2, so x ≤ 0.1 and the Taylor
    // polynomials through x^11 (sine) and x^10 (cosine) are exact to < 1e-18 relative there
    // (moments.cpp sin_cos_small).
    const V hd = hn::Mul(hn::Set(d, 0.5), delta);
    const V x2 = hn::Mul(hd, hd);
    V sp = hn::Set(d, -1.0 / 39916800);
    sp = MulAddRounded(sp, x2, hn::Set(d, 1.0 / 362880));
    sp = MulAddRounded(sp, x2, hn::Set(d, -1.0 / 5040));
    sp = MulAddRounded(sp, x2, hn::Set(d, 1.0 / 120));
    sp = MulAddRounded(sp, x2, hn::Set(d, -1.0 / 6));
    const V sn = MulAddRounded(hn::Mul(sp, x2), hd, hd);
    V cp = hn::Set(d, -1.0 / 3628800);
    cp = MulAddRounded(cp, x2, hn::Set(d, 1.0 / 40320));
    cp = MulAddRounded(cp, x2, hn::Set(d, -1.0 / 720));
    cp = MulAddRounded(cp, x2, hn::Set(d, 1.0 / 24));
    cp = MulAddRounded(cp, x2, hn::Set(d, -0.5));
    const V cs = MulAddRounded(cp, x2, one);
    // v(θa + δ) - v_a = q tan(δ/2)/(1 - v_a tan(δ/2)) = q s/(c - v_a s): one division.
    const V dvj = hn::Div(hn::Mul(q, sn), hn::Sub(cs, hn::Mul(va, sn)));
    const V f = hn::Exp(d, hn::Neg(hn::Mul(H, hn::IfThenElse(short_lanes, dvj, zero))));
    const C rot{hn::Mul(hn::Sub(cs, sn), hn::Add(cs, sn)), hn::Mul(two, hn::Mul(sn, cs))};
    const C e = CMul(a.e, rot);
    C ek{hn::Mul(hn::Mul(half, hn::Set(d, gl.weights[j])), f), zero};
    for (int k = 0; k <= n; ++k) {
      double* mk = mom.data() + 2 * lanes * k;
      hn::StoreU(hn::Add(hn::LoadU(d, mk), ek.re), d, mk);
      hn::StoreU(hn::Add(hn::LoadU(d, mk + lanes), ek.im), d, mk + lanes);
      ek = CMul(ek, e);
    }
  }
  V sum = hn::Mul(r.GammaRe(d, 0), hn::LoadU(d, mom.data()));
  for (int k = 1; k <= n; ++k) {
    const double* mk = mom.data() + 2 * lanes * k;
    sum = hn::Add(sum, hn::Mul(two, hn::Sub(hn::Mul(r.GammaRe(d, k), hn::LoadU(d, mk)),
                                            hn::Mul(r.GammaIm(d, k), hn::LoadU(d, mk + lanes)))));
  }
  return sum;
}

// The forward route's lanes among `work` (trig_moments' test): those whose growth G of the
// homogeneous solution (homogeneous_growth, run until every lane is past the cap) is ≤ 10,
// with G max(1, H v_a) ≤ 100.
HWY_INLINE M ForwardLanes(D d, int n, V H, V hva, M work) {
  if (n < 1) return work;
  const V one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const double cap = 10, cap2 = cap * cap;
  C p0 = CSet(d, 0, 0), p1 = CSet(d, 1, 0);
  V g2 = one;
  const V mH = hn::Neg(H);
  for (int k = 1; k < n; ++k) {
    const C c{hn::Mul(two, mH), hn::Set(d, 2.0 * k)};
    const C p2 = CScale(CAdd(CMul(c, p1), CScale(p0, hn::Set(d, k - 1.0))), hn::Set(d, 1.0 / (k + 1)));
    p0 = p1;
    p1 = p2;
    g2 = hn::Max(g2, CNorm(p1));
    if (hn::AllFalse(d, hn::And(work, hn::Le(g2, hn::Set(d, cap2))))) break;
  }
  const V growth = hn::Sqrt(g2);
  return hn::And(work, hn::And(hn::Le(growth, hn::Set(d, cap)),
                               hn::Le(hn::Mul(growth, hn::Max(one, hva)), hn::Set(d, 100.0))));
}

// M_0 = 2 Im J_1, J_1 = S_1(H(v_a - i)) - e^{-HΔv} S_1(H(v_b - i)) (moments_impl), on the
// lanes of `work`; fb = e^{-HΔv} (0 for t1 = +∞).
struct ClosedFormM0 {
  C j1;
  V m0, fb;
};

HWY_INLINE ClosedFormM0 MomentZero(D d, const Ends& s, V hva, M work) {
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V H = s.H;
  ClosedFormM0 r;
  r.fb = hn::IfThenElse(s.t1_inf, zero, hn::Exp(d, hn::Neg(hn::Mul(H, hn::IfThenElse(s.t1_inf, zero, s.dv)))));
  const C za{hva, hn::Neg(H)};
  const C zb{hn::Mul(H, hn::IfThenElse(s.t1_inf, one, s.vb)), hn::Neg(H)};
  const M with_b = hn::And(work, hn::Gt(r.fb, zero));
  const C zab[2] = {za, zb};
  const M mab[2] = {work, with_b};
  C s1[2];
  E1Scaled<2>(d, zab, mab, s1);
  const C s1a = s1[0], s1b = s1[1];
  r.j1 = CSub(s1a, CScale(s1b, r.fb));
  r.m0 = hn::Mul(two, r.j1.im);
  return r;
}

// The two ends' quantities the routes k ≥ 1 share: End of each, and the weights
// w_a = 1 - sin θa, w_b = (1 - sin θb) e^{-HΔv} of B_k.
struct RouteEnds {
  End a, b;
  V wa, wb, fb;
};

// The forward route (trig_moments): M_1 from J_1, then M_{k+1} upward; Σ_{k≥1} 2 Re(γ_k M_k)
// added to `sum` in the scalar order.
HWY_INLINE V ForwardSum(D d, const RayLanes& r, int n, V H, const RouteEnds& e, const ClosedFormM0& m0c,
                        V sum) {
  const V zero = hn::Zero(d), two = hn::Set(d, 2.0);
  const End& a = e.a;
  const End& b = e.b;
  const V wa = e.wa, wb = e.wb, fb = e.fb;
  const V b0 = hn::Sub(wb, wa);
  C mk{hn::Sub(hn::Neg(hn::Mul(H, m0c.m0)), b0),
       hn::Sub(hn::Mul(two, hn::Sub(a.re_inv, hn::Mul(fb, b.re_inv))), hn::Mul(hn::Mul(two, H), m0c.j1.re))};
  C mkm1{m0c.m0, zero};
  sum = hn::Add(sum, r.GammaTerm(d, 1, mk));
  C ea = a.e, eb = b.e;
  const V mH = hn::Neg(H);
  for (int k = 1; k < n; ++k) {
    const C bk = CSub(CScale(eb, wb), CScale(ea, wa));
    const C c{hn::Mul(two, mH), hn::Set(d, 2.0 * k)};
    const C num = CSub(CAdd(CMul(c, mk), CScale(mkm1, hn::Set(d, k - 1.0))), CScale(bk, two));
    const C mk1 = CScale(num, hn::Set(d, 1.0 / (k + 1)));
    sum = hn::Add(sum, r.GammaTerm(d, k + 1, mk1));
    ea = CMul(ea, a.e);
    eb = CMul(eb, b.e);
    mkm1 = mk;
    mk = mk1;
  }
  return sum;
}

// Olver: a_k M_{k-1} + b_k M_k + c_k M_{k+1} = d_k, a_k = -(k-1), b_k = -2(ik - H),
// c_k = k + 1, d_k = -2 B_k; the elimination forward, each lane to its own K, then the adjoint
// z = T^{-T} γ and Σ z_k d_k (trig_moment_sum's Olver route, operation for operation).
// `buf` holds, per step and lane, b_k and a_k (then z_k), read by the adjoint's back
// substitution: row k at k·OlverStride(d), b re, b im, a re, a im, Lanes(d) each.
HWY_INLINE std::size_t OlverStride(D d) { return 4 * hn::Lanes(d); }

// The elimination's result: the last step run (the largest K), each lane's K, which lanes
// stopped on the one-term level, and the series levels' sums of the two ends.
struct OlverElimination {
  std::size_t k;
  V k_stop;
  M one_term;
  C ser_a, ser_b;
};

// The elimination forward with y = U^{-T} g alongside (moments.cpp eliminate), each lane
// stopping at the first of the four levels whose boundary estimate holds for its ends
// (olver_route_sum, level_boundary; level 0 only for lanes with a finite far end). Lanes
// still pending after kBatchOlverMaxSteps are added to to_scalar.
HWY_INLINE OlverElimination OlverEliminate(D d, const RayLanes& r, int n, V H, const RouteEnds& e,
                                           M olver, M& to_scalar, std::vector<double>& buf) {
  const std::size_t lanes = hn::Lanes(d), stride = OlverStride(d);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  M pending = olver;
  V sens2 = one;
  OlverElimination out{0, zero, hn::FirstN(d, 0), CSet(d, 0, 0), CSet(d, 0, 0)};
  const M finite_b = hn::Ne(e.wb, zero);
  M open[detail::kOlverLevels];
  for (int l = 0; l < detail::kOlverLevels; ++l)
    open[l] = l < detail::kOlverFirstInfiniteLevel ? hn::And(olver, finite_b) : olver;
  C cprev = CSet(d, 0, 0), y = CSet(d, 0, 0);
  std::size_t k = 1;
  for (;; ++k) {
    if (buf.size() < (k + 1) * stride) buf.resize(std::max(buf.size() * 2, (k + 1) * stride + 64 * stride));
    const double kd = static_cast<double>(k);
    // U^T y = g: y_1 = g_1, y_k = g_k - c'_{k-1} y_{k-1} (g_k = γ_k to N, 0 beyond).
    const C g = k <= static_cast<std::size_t>(n)
                    ? C{r.GammaRe(d, static_cast<int>(k)), r.GammaIm(d, static_cast<int>(k))}
                    : CSet(d, 0, 0);
    y = k > 1 ? CSub(g, CMul(cprev, y)) : g;
    const C bcoef{hn::Mul(two, H), hn::Set(d, -2.0 * kd)};
    const C m = k > 1 ? CSub(bcoef, CScale(cprev, hn::Set(d, -(kd - 1)))) : bcoef;
    const C inv_m = CRecip(d, m);
    cprev = CScale(inv_m, hn::Set(d, kd + 1));
    // For L^T z = y below: z_k = a_k + b_k z_{k+1}, a_k = y_k/m_k, b_k = k/m_k.
    const C ak = CMul(y, inv_m), bk = CScale(inv_m, hn::Set(d, kd));
    double* row = buf.data() + k * stride;
    hn::StoreU(bk.re, d, row);
    hn::StoreU(bk.im, d, row + lanes);
    hn::StoreU(ak.re, d, row + 2 * lanes);
    hn::StoreU(ak.im, d, row + 3 * lanes);
    if (k >= static_cast<std::size_t>(n)) {
      sens2 = hn::IfThenElse(pending, hn::Mul(sens2, CNorm(cprev)), sens2);
      for (int l = 0; l < detail::kOlverLevels; ++l) {
        const M cross = hn::And(pending, hn::And(open[l], hn::Lt(sens2, hn::Set(d, detail::kOlverLevelSensitivity2[l]))));
        if (hn::AllFalse(d, cross)) continue;
        open[l] = hn::AndNot(cross, open[l]);
        M done = cross;
        if (l + 1 < detail::kOlverLevels) {
          const V kk = hn::Set(d, kd + 1);
          C sa, sb;
          // The far end first (as moments.cpp): a only where b converged or is at infinity.
          const double tol = detail::kOlverLevelSeriesTolerance[l];
          const M ok_b = EndSeries(d, e.b, H, kk, tol, hn::And(cross, finite_b), sb);
          const M b_fine = hn::And(cross, hn::Or(ok_b, hn::Not(finite_b)));
          const M ok_a = EndSeries(d, e.a, H, kk, tol, b_fine, sa);
          done = hn::And(ok_a, b_fine);
          out.ser_a = CSelect(done, sa, out.ser_a);
          out.ser_b = CSelect(done, sb, out.ser_b);
        } else {
          out.one_term = hn::Or(out.one_term, cross);
        }
        out.k_stop = hn::IfThenElse(done, hn::Set(d, kd), out.k_stop);
        pending = hn::AndNot(done, pending);
      }
      if (hn::AllFalse(d, pending)) break;
      if (k >= kBatchOlverMaxSteps) {  // left to the scalar path
        to_scalar = hn::Or(to_scalar, pending);
        break;
      }
    }
  }
  out.k = k;
  return out;
}

// L^T z = y from each lane's K down: z_j = (y_j + j z_{j+1}) / m_j, z_{K+1} = 0, as
// z_j = a_j + b_j z_{j+1} (moments.cpp solve_level); z into a's place. Returns z_K.
HWY_INLINE C AdjointBackSubstitution(D d, std::vector<double>& buf, std::size_t k, V k_stop) {
  const std::size_t lanes = hn::Lanes(d), stride = OlverStride(d);
  C z = CSet(d, 0, 0), z_K = CSet(d, 0, 0);
  for (std::size_t j = k; j >= 1; --j) {
    double* row = buf.data() + j * stride;
    const C bj{hn::LoadU(d, row), hn::LoadU(d, row + lanes)};
    const C aj{hn::LoadU(d, row + 2 * lanes), hn::LoadU(d, row + 3 * lanes)};
    const V jd = hn::Set(d, static_cast<double>(j));
    z = CSelect(hn::Le(jd, k_stop), CAdd(aj, CMul(bj, z)), CSet(d, 0, 0));
    z_K = CSelect(hn::Eq(jd, k_stop), z, z_K);
    hn::StoreU(z.re, d, row + 2 * lanes);
    hn::StoreU(z.im, d, row + 3 * lanes);
  }
  return z_K;
}

// Σ_k z_k x^k at both ends in blocks of B (moments.cpp block_sums, lane-wise: the block Horner
// with the same fused multiply-adds, X = x^B by squaring, the outer Horner rounded twice per
// step; coefficients beyond a lane's K are zero, which leaves a Horner chain at +0, so leading
// zero blocks change nothing). Where every lane's far end is at infinity (x_b = 0 on every
// lane, with_b false) the b polynomial is 0 (as the scalar path's Horner at x = 0 gives) and
// is skipped.
HWY_INLINE void BlockSums(D d, std::vector<double>& buf, std::size_t k, C xa, C xb, bool with_b,
                          C& pa, C& pb) {
  const std::size_t lanes = hn::Lanes(d), stride = OlverStride(d);
  const V zero = hn::Zero(d);
  const std::size_t B = detail::kAdjointBlock;
  constexpr std::size_t G = 4;  // blocks per pass of the blocked sums (independent chains)
  const std::size_t J = (k + B * G - 1) / (B * G) * G;
  if (buf.size() < (J * B + 1) * stride) buf.resize((J * B + 1) * stride);
  for (std::size_t j = k + 1; j <= J * B; ++j)  // zero coefficients beyond the last K
    std::fill_n(buf.data() + j * stride + 2 * lanes, 2 * lanes, 0.0);
  C Xa = xa, Xb = xb;
  for (std::size_t sq = 1; sq < B; sq *= 2) {
    Xa = CMul(Xa, Xa);
    Xb = CMul(Xb, Xb);
  }
  C sa = CSet(d, 0, 0), sb = CSet(d, 0, 0);
  for (std::size_t top = J; top > 0; top -= G) {
    V par[G], pai[G], pbr[G], pbi[G];
    for (std::size_t q = 0; q < G; ++q) par[q] = pai[q] = pbr[q] = pbi[q] = zero;
    for (std::size_t r = B; r-- > 0;) {
      for (std::size_t q = 0; q < G; ++q) {
        const double* row = buf.data() + ((top - 1 - q) * B + r + 1) * stride;
        const V cr = hn::LoadU(d, row + 2 * lanes), ci = hn::LoadU(d, row + 3 * lanes);
        const V npr = hn::MulAdd(par[q], xa.re, hn::NegMulAdd(pai[q], xa.im, cr));
        const V npi = hn::MulAdd(par[q], xa.im, hn::MulAdd(pai[q], xa.re, ci));
        par[q] = npr;
        pai[q] = npi;
        if (with_b) {
          const V nqr = hn::MulAdd(pbr[q], xb.re, hn::NegMulAdd(pbi[q], xb.im, cr));
          const V nqi = hn::MulAdd(pbr[q], xb.im, hn::MulAdd(pbi[q], xb.re, ci));
          pbr[q] = nqr;
          pbi[q] = nqi;
        }
      }
    }
    for (std::size_t q = 0; q < G; ++q) {  // blocks top-1, top-2, ... in the outer Horner
      const C ta = CMul(sa, Xa), tb = CMul(sb, Xb);
      sa = {hn::Add(ta.re, par[q]), hn::Add(ta.im, pai[q])};
      sb = {hn::Add(tb.re, pbr[q]), hn::Add(tb.im, pbi[q])};
    }
  }
  pa = CMul(xa, sa);
  pb = CMul(xb, sb);
}

// x^p by binary powering, each lane to its own p (moments.cpp power_double).
HWY_INLINE C PowerLanes(D d, C x, V p) {
  const V zero = hn::Zero(d), two = hn::Set(d, 2.0);
  C r = CSet(d, 1, 0), y = x;
  while (!hn::AllFalse(d, hn::Gt(p, zero))) {
    const V half_p = hn::Floor(hn::Mul(p, hn::Set(d, 0.5)));
    const M odd = hn::Gt(hn::Sub(p, hn::Mul(two, half_p)), zero);
    r = CSelect(odd, CMul(r, y), r);
    y = {hn::Sub(hn::Mul(y.re, y.re), hn::Mul(y.im, y.im)), hn::Mul(hn::Mul(two, y.re), y.im)};
    p = half_p;
  }
  return r;
}

// One end's term of the one-term particular solution (moments.cpp particular_boundary):
// -w x^{kk} / (H + e - i kk (1 - sin θ)), 0 where w = 0.
HWY_INLINE C ParticularEnd(D d, V H, V kk, V wgt, const End& e, C pow_e) {
  const V zero = hn::Zero(d);
  const C den{hn::Add(H, e.e.re), hn::Neg(hn::Mul(kk, e.one_minus_sin))};
  const C p = CMul(CScale(CRecip(d, den), hn::Neg(wgt)), pow_e);
  return CSelect(hn::Eq(wgt, zero), CSet(d, 0, 0), p);
}

// The series levels' boundary value (i/kk)(x_a^{kk} Σ_a - f_b x_b^{kk} Σ_b) (moments.cpp
// series_boundary).
HWY_INLINE C SeriesBoundary(D d, V kk, C pow_a, C pow_b, M finite_b, V fb, C ser_a, C ser_b) {
  const V kinv = hn::Div(hn::Set(d, 1.0), kk);
  const C ta = CMul(pow_a, ser_a);
  const C tb = CSelect(finite_b, CScale(CMul(pow_b, ser_b), fb), CSet(d, 0, 0));
  const C diff = CSub(ta, tb);
  return C{hn::Neg(hn::Mul(diff.im, kinv)), hn::Mul(diff.re, kinv)};
}

// Olver's route (moments.cpp olver_route_sum): the elimination, the adjoint and
// g_0 M_0 + 2 Re(Σ z_k d_k - (K + 1) z_K M_{K+1}) with each lane's level's boundary value
// (adjoint_sum).
HWY_INLINE V OlverSum(D d, const RayLanes& r, int n, V H, const RouteEnds& e, const ClosedFormM0& m0c,
                      M olver, M& to_scalar, std::vector<double>& buf) {
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const End& a = e.a;
  const End& b = e.b;
  const V wa = e.wa, wb = e.wb;
  const OlverElimination el = OlverEliminate(d, r, n, H, e, olver, to_scalar, buf);
  const C z_K = AdjointBackSubstitution(d, buf, el.k, el.k_stop);
  const C xa = a.e, xb = CSelect(hn::Eq(wb, zero), CSet(d, 0, 0), b.e);
  C pa, pb;
  BlockSums(d, buf, el.k, xa, xb, !hn::AllTrue(d, hn::Eq(wb, zero)), pa, pb);
  // Boundary value with e^{i(K+1)θ} at both ends, once for whichever estimate each lane takes.
  const V kk = hn::Add(el.k_stop, one);
  const C pow_a = PowerLanes(d, a.e, kk), pow_b = PowerLanes(d, b.e, kk);
  const M finite_b = hn::Ne(wb, zero);
  auto particular = [&]() {
    return CSub(ParticularEnd(d, H, kk, wb, b, pow_b), ParticularEnd(d, H, kk, wa, a, pow_a));
  };
  auto series = [&]() {
    return SeriesBoundary(d, kk, pow_a, pow_b, finite_b, e.fb, el.ser_a, el.ser_b);
  };
  const C boundary = hn::AllFalse(d, el.one_term)  ? series()
                     : hn::AllTrue(d, el.one_term) ? particular()
                                                   : CSelect(el.one_term, particular(), series());
  const C dsum{hn::Sub(hn::Mul(wb, pb.re), hn::Mul(wa, pa.re)), hn::Sub(hn::Mul(wb, pb.im), hn::Mul(wa, pa.im))};
  const C t = CMul(CScale(z_K, kk), boundary);
  const C os{hn::Sub(hn::Mul(dsum.re, hn::Set(d, -2.0)), t.re), hn::Sub(hn::Mul(dsum.im, hn::Set(d, -2.0)), t.im)};
  return hn::Add(hn::Mul(r.GammaRe(d, 0), m0c.m0), hn::Mul(two, os.re));
}

// The routes of a vector of segments, in trig_moments' order (moments_impl): empty (Δv = 0 or
// t1 ≤ t0), σt = 0 or |z| outside the vector S_1's domain (to the scalar path), the short
// interval, then forward or Olver; the far-tail route (H < 1, H v_a > 100: pieces of the
// 12-point rule, tried before Olver's, whose solve there can need 2^20 steps) is left to the
// scalar code. Every lane is in at most one of short_lanes, forward, olver and to_scalar.
struct Routes {
  M short_lanes, work, forward, olver, to_scalar;
  V hva;  // H v_a
};

HWY_INLINE Routes ChooseRoutes(D d, int n, const Ends& s) {
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V H = s.H, va = s.va, dv = s.dv;
  Routes r;
  const M live = hn::And(s.valid, hn::Gt(dv, zero));
  const M finite_dv = hn::Not(s.t1_inf);
  const V beta = hn::Mul(hn::Set(d, 0.5), hn::Add(hn::Mul(hn::Set(d, static_cast<double>(n)), s.dtheta), hn::Mul(H, dv)));
  const M short_interval =
      hn::And(finite_dv, hn::And(hn::Le(beta, two),
                                 hn::Le(dv, hn::Mul(hn::Set(d, 0.1), hn::Sqrt(hn::Add(one, hn::Mul(va, va)))))));
  r.hva = hn::Mul(H, va);
  const M outside = hn::Or(hn::Or(hn::Lt(H, hn::Set(d, kTinyZ)), hn::Gt(H, hn::Set(d, kHugeZ))),
                           hn::Gt(r.hva, hn::Set(d, kHugeZ)));
  r.to_scalar = hn::And(live, outside);  // includes H = 0
  r.short_lanes = hn::AndNot(r.to_scalar, hn::And(live, short_interval));
  r.work = hn::AndNot(short_interval, hn::AndNot(r.to_scalar, live));
  r.forward = r.olver = hn::FirstN(d, 0);
  if (hn::AllFalse(d, r.work)) return r;
  r.forward = ForwardLanes(d, n, H, r.hva, r.work);
  const M far_tail =
      hn::AndNot(r.forward, hn::And(r.work, hn::And(hn::Lt(H, one), hn::Gt(r.hva, hn::Set(d, 100.0)))));
  r.to_scalar = hn::Or(r.to_scalar, far_tail);
  r.olver = hn::AndNot(far_tail, hn::AndNot(r.forward, r.work));
  return r;
}

// Σ γ_k M_k on the lanes of routes.work (0 elsewhere): M_0 in closed form, then the forward
// recurrence or Olver's solve per lane (trig_moment_sum); lanes Olver leaves unconverged are
// added to to_scalar.
HWY_INLINE V RecurrenceSum(D d, const RayLanes& r, int n, const Ends& s, const Routes& routes,
                           M& to_scalar, BatchScratch& scratch) {
  const ClosedFormM0 m0c = MomentZero(d, s, routes.hva, routes.work);
  V sum = hn::Mul(r.GammaRe(d, 0), m0c.m0);
  if (n >= 1) {
    RouteEnds e{EndAt(d, s.va), EndAt(d, s.vb), hn::Zero(d), hn::Zero(d), m0c.fb};
    e.wb = hn::Mul(e.b.one_minus_sin, m0c.fb);
    e.wa = e.a.one_minus_sin;
    V sum_forward = sum, sum_olver = sum;
    if (!hn::AllFalse(d, routes.forward)) sum_forward = ForwardSum(d, r, n, s.H, e, m0c, sum);
    if (!hn::AllFalse(d, routes.olver))
      sum_olver = OlverSum(d, r, n, s.H, e, m0c, routes.olver, to_scalar, scratch.olver);
    sum = hn::IfThenElse(routes.forward, sum_forward, sum_olver);
  }
  return hn::IfThenElseZero(routes.work, sum);
}

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // HAZE_AIRLIGHT_MOMENTS_BATCH_INL_H_
