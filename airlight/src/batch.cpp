// Batched closed-form segments and S_1 = e^z E_1(z), vectorised with Highway (see batch.hpp).
//
// Every kernel here is the lane-wise transcription of a scalar routine, so the derivations,
// regions and error analyses are those of moments.cpp and expint.cpp:
//
//  S_1(z)      the three regions of expint_e1_scaled (power series for |z| < 1 or
//              |z| + Re z < 1.8; Taylor series about the nearest node of the 1/4-grid for
//              |z| ≤ 5.8, nodes gathered from expint.cpp's table; the J-fraction from its tail
//              beyond, each lane starting at its own a-priori term count), each evaluated only
//              when some lane needs it and merged by masked selects. The two ends of a vector
//              of segments run in the same loops (two independent dependency chains). The
//              series runs until every lane has converged (converged lanes are frozen; the test
//              runs every second term); the Taylor series takes the term count its lanes'
//              |z - z0|/|z0| require (≤ 25, the scalar count). Lanes with |z| outside
//              [1e-100, 1e100] (where |z|² would under- or overflow) are left to the scalar code,
//              as are lanes on trig_moments' far-tail route (H < 1, H v_a > 100).
//  segments    segment_ends (v, Δv, Δθ and the log prefactor, formed as in moments.cpp), the
//              route choice of trig_moments (same tests in the same order), and then per lane
//              the short-interval Gauss-Legendre rule, the forward recurrence or Olver's
//              boundary-value solve, each run over the vector with per-lane masks: Olver's
//              elimination goes on until the last lane has reached its own stopping index K
//              (the first of moments.cpp's four levels whose boundary estimate holds for the
//              lane's ends, the ends' asymptotic series evaluated lane-wise as end_series does),
//              and the adjoint's back substitution and blocked sums start each lane there.
//              The sums Σ γ_k M_k are accumulated in the scalar order.
//  elementary  exp, log and atan from hwy/contrib/math (≤ 1-4 ulp), sin/cos in the series
//              region from it too and, on the short interval (δ/2 ≤ 0.1), from Taylor
//              polynomials; atan2 for the first quadrant as atan of the smaller over the larger.
//              The Taylor region's term count is each lane's own (as the scalar's).
// No differences from the scalar path: it uses these elementary functions (one lane of the
// same Highway routines, batch_lanes.cpp), writes complex products, |w|² and 1/w out as
// here, takes sqrt(u² + 1) where this takes it, and on Olver's route runs the same adjoint
// (y during the elimination, z back from K, the blocked sums of moments.cpp block_sums). The
// library is compiled with -ffp-contract=off, so the only fused multiply-adds are the explicit
// ones (inside Highway's functions and the block Horner), the same in both paths. The two
// give the same bits on every lane (tests/airlight/test_batch.cpp). Batches of ≤ 4 lanes run
// on the AVX2 kernels when the CPU has them (closed_form_batch).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "haze/airlight/batch.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>

#include "expint_detail.hpp"
#include "haze/airlight/expint.hpp"
#include "haze/airlight/gauss_legendre.hpp"

#include "batch_complex-inl.h"
#include "expint_batch-inl.h"

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void E1ScaledBatch(const double* HWY_RESTRICT re, const double* HWY_RESTRICT im,
                   double* HWY_RESTRICT out_re, double* HWY_RESTRICT out_im, std::size_t count) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  HWY_ALIGN double br[kMaxLanes], bi[kMaxLanes], orr[kMaxLanes], oi[kMaxLanes];
  for (std::size_t i = 0; i < count; i += lanes) {
    const std::size_t n = std::min(lanes, count - i);
    for (std::size_t j = 0; j < lanes; ++j) {
      br[j] = re[i + std::min(j, n - 1)];
      bi[j] = im[i + std::min(j, n - 1)];
    }
    const C z{hn::Load(d, br), hn::Load(d, bi)};
    const V r = hn::Sqrt(CNorm(z));
    const M ok = hn::And(hn::Ge(r, hn::Set(d, kTinyZ)), hn::Le(r, hn::Set(d, kHugeZ)));
    C s;
    E1Scaled<1>(d, &z, &ok, &s);
    hn::Store(s.re, d, orr);
    hn::Store(s.im, d, oi);
    for (std::size_t j = 0; j < n; ++j) {
      if (!(std::hypot(br[j], bi[j]) >= kTinyZ && std::hypot(br[j], bi[j]) <= kHugeZ) ||
          !(orr[j] == orr[j])) {
        const std::complex<double> v = expint_e1_scaled({br[j], bi[j]});
        orr[j] = v.real();
        oi[j] = v.imag();
      }
      out_re[i + j] = orr[j];
      out_im[i + j] = oi[j];
    }
  }
}

// ---------------------------------------------------------------------------------------
// Segments.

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
struct GaussLegendre12 {
  std::vector<double> x, w;
  GaussLegendre12() { gauss_legendre_rule(12, x, w); }
};

// In per-lane mode (BatchRay::lane_h set) `ray`'s lane_* arrays are those of this one vector
// (ClosedFormBatch copies them into aligned buffers; γ k-major with stride Lanes(d)).
struct Work {
  const BatchRay* ray;
  BatchScratch* scratch;
};

// One vector of lanes; out and scalar are arrays of Lanes(d) entries.
void SegmentChunk(const Work& w, const double* sig_p, const double* t0_p, const double* t1_p,
                  double* out, unsigned char* scalar) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  const BatchRay& ray = *w.ray;
  const int n = ray.order;
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V inf = hn::Set(d, std::numeric_limits<double>::infinity());
  const V sig = hn::Load(d, sig_p), t0 = hn::Load(d, t0_p), t1 = hn::Load(d, t1_p);
  // The ray's values, or each lane's own (per-lane mode).
  const bool per_lane = ray.lane_h != nullptr;
  const V h = per_lane ? hn::Load(d, ray.lane_h) : hn::Set(d, ray.h);
  const V x_h = per_lane ? hn::Load(d, ray.lane_x_h) : hn::Set(d, ray.x_h);
  const V x_h_lo = per_lane ? hn::Load(d, ray.lane_x_h_lo) : hn::Set(d, ray.x_h_lo);
  const V log_h = per_lane ? hn::Load(d, ray.lane_log_h) : hn::Set(d, ray.log_h);
  const auto gamma_re = [&](int k) {
    return per_lane ? hn::Load(d, ray.lane_gamma_re + static_cast<std::size_t>(k) * lanes)
                    : hn::Set(d, ray.gamma_re[k]);
  };
  const auto gamma_im = [&](int k) {
    return per_lane ? hn::Load(d, ray.lane_gamma_im + static_cast<std::size_t>(k) * lanes)
                    : hn::Set(d, ray.gamma_im[k]);
  };
  // segment_ends.
  const M valid = hn::Gt(t1, t0);
  const M t1_inf = hn::Eq(t1, inf);
  const V t1f = hn::IfThenElse(t1_inf, t0, t1);
  V va, sa, vb, sb;
  VOfU(d, UOfT(d, t0, x_h, x_h_lo, h), va, sa);
  VOfU(d, UOfT(d, t1f, x_h, x_h_lo, h), vb, sb);
  const V H = hn::Mul(sig, h);
  const V log_prefactor = hn::Sub(hn::Neg(hn::Mul(sig, hn::Add(t0, hn::Mul(h, sa)))), log_h);
  const V du = hn::Div(hn::Sub(t1f, t0), h);
  const V ssum = hn::Add(sa, sb);
  V dv = hn::Mul(du, hn::Add(hn::Div(va, ssum), hn::Div(vb, ssum)));
  const V dtheta = hn::Mul(two, Atan2FirstQuadrant(d, hn::IfThenElse(t1_inf, one, dv),
                                                   hn::IfThenElse(t1_inf, va, hn::Add(one, hn::Mul(va, vb)))));
  vb = hn::IfThenElse(t1_inf, inf, vb);
  dv = hn::IfThenElse(t1_inf, inf, dv);

  // Routes, in trig_moments' order: empty, σt = 0, short interval, then forward or Olver.
  const M live = hn::And(valid, hn::Gt(dv, zero));
  const M finite_dv = hn::Not(t1_inf);
  const V beta = hn::Mul(hn::Set(d, 0.5), hn::Add(hn::Mul(hn::Set(d, static_cast<double>(n)), dtheta), hn::Mul(H, dv)));
  const M short_interval =
      hn::And(finite_dv, hn::And(hn::Le(beta, two),
                                 hn::Le(dv, hn::Mul(hn::Set(d, 0.1), hn::Sqrt(hn::Add(one, hn::Mul(va, va)))))));
  const V hva = hn::Mul(H, va);
  const M outside = hn::Or(hn::Or(hn::Lt(H, hn::Set(d, kTinyZ)), hn::Gt(H, hn::Set(d, kHugeZ))),
                           hn::Gt(hva, hn::Set(d, kHugeZ)));
  M to_scalar = hn::And(live, outside);  // includes H = 0
  const M short_lanes = hn::AndNot(to_scalar, hn::And(live, short_interval));
  const M work = hn::AndNot(short_interval, hn::AndNot(to_scalar, live));
  V sum = zero;
  V sum_short = zero;
  if (!hn::AllFalse(d, short_lanes)) {
    // moments_short: the 12-point Gauss-Legendre rule in θ, M_k accumulated node by node.
    static const GaussLegendre12 gl;
    auto& mom = w.scratch->moments;
    if (mom.size() < 2 * lanes * (n + 1)) mom.resize(2 * lanes * (n + 1));
    std::fill(mom.begin(), mom.begin() + 2 * lanes * (n + 1), 0.0);
    const End a = EndAt(d, va);
    const V half = hn::Mul(hn::Set(d, 0.5), dtheta);
    const V q = hn::Add(one, hn::Mul(va, va));
    for (int j = 0; j < 12; ++j) {
      const V delta = hn::Mul(half, hn::Set(d, 1 + gl.x[j]));
      // tan(δ/2) and e^{iδ} = (c² - s², 2sc) from the sine and cosine of x = δ/2. On this
      // route Δθ = 2 atan(Δv/(1 + v_a v_b)) ≤ 2Δv/(1 + v_a²) ≤ 0.2, so x ≤ 0.1 and the Taylor
      // polynomials through x^11 (sine) and x^10 (cosine) are exact to < 1e-18 relative there.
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
      C ek{hn::Mul(hn::Mul(half, hn::Set(d, gl.w[j])), f), zero};
      for (int k = 0; k <= n; ++k) {
        double* mk = mom.data() + 2 * lanes * k;
        hn::StoreU(hn::Add(hn::LoadU(d, mk), ek.re), d, mk);
        hn::StoreU(hn::Add(hn::LoadU(d, mk + lanes), ek.im), d, mk + lanes);
        ek = CMul(ek, e);
      }
    }
    sum_short = hn::Mul(gamma_re(0), hn::LoadU(d, mom.data()));
    for (int k = 1; k <= n; ++k) {
      const double* mk = mom.data() + 2 * lanes * k;
      sum_short = hn::Add(sum_short, hn::Mul(two, hn::Sub(hn::Mul(gamma_re(k), hn::LoadU(d, mk)),
                                                          hn::Mul(gamma_im(k), hn::LoadU(d, mk + lanes)))));
    }
  }
  if (!hn::AllFalse(d, work)) {
    // Growth of the homogeneous solution (homogeneous_growth), to the first k beyond the cap.
    M forward = work;
    if (n >= 1) {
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
      forward = hn::And(work, hn::And(hn::Le(growth, hn::Set(d, cap)),
                                      hn::Le(hn::Mul(growth, hn::Max(one, hva)), hn::Set(d, 100.0))));
    }
    // trig_moments' far-tail route (H < 1, H v_a > 100: pieces of the 12-point rule, tried
    // before Olver's, whose solve there can need 2^20 steps) is left to the scalar code.
    const M far_tail = hn::AndNot(forward, hn::And(work, hn::And(hn::Lt(H, one), hn::Gt(hva, hn::Set(d, 100.0)))));
    to_scalar = hn::Or(to_scalar, far_tail);
    const M olver = hn::AndNot(far_tail, hn::AndNot(forward, work));

    // M_0 = 2 Im J_1, J_1 = S_1(H(v_a - i)) - e^{-HΔv} S_1(H(v_b - i)).
    const V fb = hn::IfThenElse(t1_inf, zero, hn::Exp(d, hn::Neg(hn::Mul(H, hn::IfThenElse(t1_inf, zero, dv)))));
    const C za{hva, hn::Neg(H)};
    const C zb{hn::Mul(H, hn::IfThenElse(t1_inf, one, vb)), hn::Neg(H)};
    const M with_b = hn::And(work, hn::Gt(fb, zero));
    const C zab[2] = {za, zb};
    const M mab[2] = {work, with_b};
    C s1[2];
    E1Scaled<2>(d, zab, mab, s1);
    const C s1a = s1[0], s1b = s1[1];
    const C j1 = CSub(s1a, CScale(s1b, fb));
    const V m0 = hn::Mul(two, j1.im);
    const V g0 = gamma_re(0);
    sum = hn::Mul(g0, m0);
    if (n >= 1) {
      const End a = EndAt(d, va), b = EndAt(d, vb);
      const V wb = hn::Mul(b.one_minus_sin, fb), wa = a.one_minus_sin;
      auto gamma_term = [&](int k, C m) {  // 2 Re(γ_k M_k)
        return hn::Mul(two, hn::Sub(hn::Mul(gamma_re(k), m.re), hn::Mul(gamma_im(k), m.im)));
      };
      V sum_forward = sum, sum_olver = sum;
      if (!hn::AllFalse(d, forward)) {
        // M_1 from J_1 (see trig_moments), then M_{k+1} upward.
        const V b0 = hn::Sub(wb, wa);
        C mk{hn::Sub(hn::Neg(hn::Mul(H, m0)), b0),
             hn::Sub(hn::Mul(two, hn::Sub(a.re_inv, hn::Mul(fb, b.re_inv))), hn::Mul(hn::Mul(two, H), j1.re))};
        C mkm1{m0, zero};
        sum_forward = hn::Add(sum_forward, gamma_term(1, mk));
        C ea = a.e, eb = b.e;
        const V mH = hn::Neg(H);
        for (int k = 1; k < n; ++k) {
          const C bk = CSub(CScale(eb, wb), CScale(ea, wa));
          const C c{hn::Mul(two, mH), hn::Set(d, 2.0 * k)};
          const C num = CSub(CAdd(CMul(c, mk), CScale(mkm1, hn::Set(d, k - 1.0))), CScale(bk, two));
          const C mk1 = CScale(num, hn::Set(d, 1.0 / (k + 1)));
          sum_forward = hn::Add(sum_forward, gamma_term(k + 1, mk1));
          ea = CMul(ea, a.e);
          eb = CMul(eb, b.e);
          mkm1 = mk;
          mk = mk1;
        }
      }
      if (!hn::AllFalse(d, olver)) {
        // Olver: a_k M_{k-1} + b_k M_k + c_k M_{k+1} = d_k, a_k = -(k-1), b_k = -2(ik - H),
        // c_k = k + 1, d_k = -2 B_k; the elimination forward, each lane to its own K, then
        // the adjoint z = T^{-T} γ and Σ z_k d_k (trig_moment_sum's Olver route, operation for
        // operation, each lane to its own K).
        // Per step and lane: b_k and a_k (then z_k), read by the adjoint's back substitution.
        auto& buf = w.scratch->olver;
        const std::size_t stride = 4 * lanes;
        M pending = olver;
        V sens2 = one, k_stop = zero;
        // Stopping levels (moments.cpp olver_route_sum): a lane stops at the first level whose
        // boundary estimate holds for its ends; level 0 only for lanes with a finite far end.
        const M finite_b = hn::Ne(wb, zero);
        M open[detail::kOlverLevels];
        for (int l = 0; l < detail::kOlverLevels; ++l)
          open[l] = l < detail::kOlverFirstInfiniteLevel ? hn::And(olver, finite_b) : olver;
        M one_term = hn::FirstN(d, 0);
        C ser_a = CSet(d, 0, 0), ser_b = CSet(d, 0, 0);
        C cprev = CSet(d, 0, 0), y = CSet(d, 0, 0);
        std::size_t k = 1;
        for (;; ++k) {
          if (buf.size() < (k + 1) * stride) buf.resize(std::max(buf.size() * 2, (k + 1) * stride + 64 * stride));
          const double kd = static_cast<double>(k);
          // U^T y = g: y_1 = g_1, y_k = g_k - c'_{k-1} y_{k-1} (g_k = γ_k to N, 0 beyond).
          const C g = k <= static_cast<std::size_t>(n) ? C{gamma_re(static_cast<int>(k)), gamma_im(static_cast<int>(k))}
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
                const M ok_b = EndSeries(d, b, H, kk, tol, hn::And(cross, finite_b), sb);
                const M b_fine = hn::And(cross, hn::Or(ok_b, hn::Not(finite_b)));
                const M ok_a = EndSeries(d, a, H, kk, tol, b_fine, sa);
                done = hn::And(ok_a, b_fine);
                ser_a = CSelect(done, sa, ser_a);
                ser_b = CSelect(done, sb, ser_b);
              } else {
                one_term = hn::Or(one_term, cross);
              }
              k_stop = hn::IfThenElse(done, hn::Set(d, kd), k_stop);
              pending = hn::AndNot(done, pending);
            }
            if (hn::AllFalse(d, pending)) break;
            if (k >= kBatchOlverMaxSteps) {  // left to the scalar path
              to_scalar = hn::Or(to_scalar, pending);
              break;
            }
          }
        }
        // L^T z = y from each lane's K down: z_j = (y_j + j z_{j+1}) / m_j, z_{K+1} = 0, as
        // z_j = a_j + b_j z_{j+1} (moments.cpp solve_level); z into a's place.
        const std::size_t B = detail::kAdjointBlock;
        constexpr std::size_t G = 4;  // blocks per pass of the blocked sums (independent chains)
        const std::size_t J = (k + B * G - 1) / (B * G) * G;
        if (buf.size() < (J * B + 1) * stride) buf.resize((J * B + 1) * stride);
        for (std::size_t j = k + 1; j <= J * B; ++j)  // zero coefficients beyond the last K
          std::fill_n(buf.data() + j * stride + 2 * lanes, 2 * lanes, 0.0);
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
        // Σ_k z_k x^k at both ends in blocks of B (moments.cpp block_sums, lane-wise: the
        // block Horner with the same fused multiply-adds, X = x^B by squaring, the outer
        // Horner rounded twice per step; coefficients beyond a lane's K are zero, which leaves
        // a Horner chain at +0, so leading zero blocks change nothing).
        const C xa = a.e, xb = CSelect(hn::Eq(wb, zero), CSet(d, 0, 0), b.e);
        C Xa = xa, Xb = xb;
        for (std::size_t sq = 1; sq < B; sq *= 2) {
          Xa = CMul(Xa, Xa);
          Xb = CMul(Xb, Xb);
        }
        C sa = CSet(d, 0, 0), sb = CSet(d, 0, 0);
        // Where every lane's far end is at infinity (w_b = 0, x_b = 0) the b polynomial is 0
        // (as the scalar path's Horner at x = 0 gives) and is skipped.
        const bool with_b = !hn::AllTrue(d, hn::Eq(wb, zero));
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
        const C pa = CMul(xa, sa), pb = CMul(xb, sb);
        // Boundary value with e^{i(K+1)θ} by binary powering (moments.cpp power_double).
        const V kk = hn::Add(k_stop, one);
        auto power = [&](C x) {
          C r = CSet(d, 1, 0), y = x;
          V p = kk;
          while (!hn::AllFalse(d, hn::Gt(p, zero))) {
            const V half_p = hn::Floor(hn::Mul(p, hn::Set(d, 0.5)));
            const M odd = hn::Gt(hn::Sub(p, hn::Mul(two, half_p)), zero);
            r = CSelect(odd, CMul(r, y), r);
            y = {hn::Sub(hn::Mul(y.re, y.re), hn::Mul(y.im, y.im)), hn::Mul(hn::Mul(two, y.re), y.im)};
            p = half_p;
          }
          return r;
        };
        // e^{i(K+1)θ} at both ends, once for whichever estimate each lane takes.
        const C pow_a = power(a.e), pow_b = power(b.e);
        auto particular = [&](V wgt, const End& e, C pow_e) {
          const C den{hn::Add(H, e.e.re), hn::Neg(hn::Mul(kk, e.one_minus_sin))};
          const C p = CMul(CScale(CRecip(d, den), hn::Neg(wgt)), pow_e);
          return CSelect(hn::Eq(wgt, zero), CSet(d, 0, 0), p);
        };
        // The series levels: (i/kk)(x_a^{kk} Σ_a - f_b x_b^{kk} Σ_b) (moments.cpp series_boundary).
        auto series = [&]() {
          const V kinv = hn::Div(one, kk);
          const C ta = CMul(pow_a, ser_a);
          const C tb = CSelect(finite_b, CScale(CMul(pow_b, ser_b), fb), CSet(d, 0, 0));
          const C diff = CSub(ta, tb);
          return C{hn::Neg(hn::Mul(diff.im, kinv)), hn::Mul(diff.re, kinv)};
        };
        const C boundary = hn::AllFalse(d, one_term)   ? series()
                           : hn::AllTrue(d, one_term) ? CSub(particular(wb, b, pow_b), particular(wa, a, pow_a))
                                                    : CSelect(one_term, CSub(particular(wb, b, pow_b), particular(wa, a, pow_a)), series());
        const C dsum{hn::Sub(hn::Mul(wb, pb.re), hn::Mul(wa, pa.re)), hn::Sub(hn::Mul(wb, pb.im), hn::Mul(wa, pa.im))};
        const C t = CMul(CScale(z_K, kk), boundary);
        const C os{hn::Sub(hn::Mul(dsum.re, hn::Set(d, -2.0)), t.re), hn::Sub(hn::Mul(dsum.im, hn::Set(d, -2.0)), t.im)};
        sum_olver = hn::Add(hn::Mul(g0, m0), hn::Mul(two, os.re));
      }
      sum = hn::IfThenElse(forward, sum_forward, sum_olver);
    }
    sum = hn::IfThenElseZero(work, sum);
  }
  sum = hn::IfThenElse(short_lanes, sum_short, sum);
  // e^{log prefactor} · sum, combined in the exponent; 0 for a zero or non-finite sum.
  const M nonzero = hn::And(hn::Ne(sum, zero), hn::Lt(hn::Abs(sum), inf));
  const V log_abs = hn::Log(d, hn::IfThenElse(nonzero, hn::Abs(sum), one));
  const V expo = hn::IfThenElse(nonzero, hn::Add(log_prefactor, log_abs), zero);
  to_scalar = hn::Or(to_scalar, hn::And(nonzero, hn::Gt(expo, hn::Set(d, 700.0))));
  const V value = hn::IfThenElseZero(nonzero, hn::CopySign(hn::Exp(d, hn::Min(expo, hn::Set(d, 700.0))), sum));
  hn::Store(value, d, out);
  HWY_ALIGN double flag[kMaxLanes];
  hn::Store(hn::IfThenElseZero(to_scalar, one), d, flag);
  for (std::size_t i = 0; i < lanes; ++i) scalar[i] = flag[i] != 0;
}

void ClosedFormBatch(const BatchRay& ray, const double* HWY_RESTRICT sigma_t, const double* HWY_RESTRICT t0,
                     const double* HWY_RESTRICT t1, std::size_t count, double* HWY_RESTRICT out,
                     unsigned char* HWY_RESTRICT scalar, BatchScratch& scratch) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  BatchRay chunk = ray;  // per-lane mode: lane_* point at this vector's aligned copies
  const Work w{&chunk, &scratch};
  HWY_ALIGN double bs[kMaxLanes], b0[kMaxLanes], b1[kMaxLanes], bo[kMaxLanes];
  HWY_ALIGN double bh[kMaxLanes], bxh[kMaxLanes], bxl[kMaxLanes], blh[kMaxLanes];
  unsigned char bf[kMaxLanes];
  const bool per_lane = ray.lane_h != nullptr;
  const std::size_t terms = static_cast<std::size_t>(ray.order) + 1;
  double* gre = nullptr;
  double* gim = nullptr;
  if (per_lane) {
    // γ of one vector, k-major: re[k·lanes + j], then im; 64-byte aligned via the offset.
    if (scratch.gamma.size() < 2 * terms * lanes + 8) scratch.gamma.resize(2 * terms * lanes + 8);
    double* base = scratch.gamma.data();
    while (reinterpret_cast<std::uintptr_t>(base) % (lanes * sizeof(double)) != 0 &&
           base < scratch.gamma.data() + 8)
      ++base;
    gre = base;
    gim = base + terms * lanes;
    chunk.lane_h = bh;
    chunk.lane_x_h = bxh;
    chunk.lane_x_h_lo = bxl;
    chunk.lane_log_h = blh;
    chunk.lane_gamma_re = gre;
    chunk.lane_gamma_im = gim;
  }
  for (std::size_t i = 0; i < count; i += lanes) {
    // Each vector through aligned buffers; a short last vector repeats its last lane.
    const std::size_t n = std::min(lanes, count - i);
    for (std::size_t j = 0; j < lanes; ++j) {
      const std::size_t src = i + std::min(j, n - 1);
      bs[j] = sigma_t[src];
      b0[j] = t0[src];
      b1[j] = t1[src];
      if (per_lane) {
        bh[j] = ray.lane_h[src];
        bxh[j] = ray.lane_x_h[src];
        bxl[j] = ray.lane_x_h_lo[src];
        blh[j] = ray.lane_log_h[src];
        for (std::size_t k = 0; k < terms; ++k) {
          gre[k * lanes + j] = ray.lane_gamma_re[k * count + src];
          gim[k * lanes + j] = ray.lane_gamma_im[k * count + src];
        }
      }
    }
    SegmentChunk(w, bs, b0, b1, bo, bf);
    for (std::size_t j = 0; j < n; ++j) {
      out[i + j] = bo[j];
      scalar[i + j] = bf[j];
    }
  }
}

std::size_t BatchLanes() { return hn::Lanes(D()); }

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace haze::airlight {

HWY_EXPORT(ClosedFormBatch);
HWY_EXPORT(E1ScaledBatch);
HWY_EXPORT(BatchLanes);

void closed_form_batch(const BatchRay& ray, const double* sigma_t, const double* t0, const double* t1,
                       std::size_t count, double* out, unsigned char* scalar, BatchScratch& scratch) {
#if (HWY_TARGETS & HWY_AVX2) && !(HWY_STATIC_TARGET & HWY_AVX2)
  // Up to 4 lanes (one interval in 3 colour channels): the 4-wide AVX2 kernels, when the CPU
  // has them, rather than a 512-bit vector with half its lanes idle. On CPUs that execute
  // 512-bit operations as two 256-bit halves (AMD Zen 4, this machine) this is measured 1.25x
  // faster at 3 lanes; elsewhere it costs the same.
  static const bool has_avx2 = (hwy::SupportedTargets() & HWY_AVX2) != 0;
  if (count <= 4 && has_avx2) {
    N_AVX2::ClosedFormBatch(ray, sigma_t, t0, t1, count, out, scalar, scratch);
    return;
  }
#endif
  HWY_DYNAMIC_DISPATCH(ClosedFormBatch)(ray, sigma_t, t0, t1, count, out, scalar, scratch);
}

void expint_e1_scaled_batch(const double* re, const double* im, double* out_re, double* out_im,
                            std::size_t count) {
  HWY_DYNAMIC_DISPATCH(E1ScaledBatch)(re, im, out_re, out_im, count);
}

std::size_t batch_lanes() { return HWY_DYNAMIC_DISPATCH(BatchLanes)(); }

}  // namespace haze::airlight
#endif
