// Trigonometric moments M_k = ∫_{θa}^{θb} e^{-H (v(θ) - v_a)} e^{ikθ} dθ (see moments.hpp and
// the derivation in closed_form.cpp). Three exact routes and one short-interval rule:
//
//  zero_extinction  H = 0: M_0 = Δθ, M_k = e^{ik θc}·2 sin(kΔθ/2)/k (θc the midpoint).
//  forward          M_0 and M_1 in closed form through S_1(z) = e^z E_1(z) at the two ends,
//                   then the three-term recurrence (integration by parts of (1 - sin θ) f' = -H f)
//                     M_{k+1} = [2(ik - H) M_k + (k - 1) M_{k-1} - 2 B_k] / (k + 1),
//                     B_k = [(1 - sin θ) f(θ) e^{ikθ}]_{θa}^{θb},
//                   run upward. Its homogeneous solution with p_1 = 1 grows like
//                   e^{2 sqrt(H k)}/k, which multiplies the rounding error of M_1; the route is
//                   taken only where that growth (computed, not guessed) stays small (see kForwardGrowthLimit).
//  olver            the same recurrence as a boundary-value problem. Because the coefficient of
//                   M_{k-1} vanishes at k = 1, the equations k ≥ 1 leave one free constant,
//                   which multiplies the growing homogeneous solution: the bounded M_k are the
//                   unique solution. Gaussian elimination forward (Olver 1967) to a K chosen as
//                   it goes, when the sensitivity Π|c'_j| of M_N to M_{K+1} is < 1e-12, with
//                   M_{K+1} from the recurrence's asymptotic particular solution.
//                   M_0 still comes from its closed form. trig_moment_sum (the scalar
//                   ClosedFormMethod::evaluate) folds this solve into the segment's sum: T
//                   depends on H only, so from the second interval at an H on, the adjoint
//                   z = T^{-T} γ (from the first solve's pivots and K) gives each interval as
//                   two polynomials of degree K in e^{iθa}, e^{iθb} (block_sums), no division.
//  short_interval   where the difference of antiderivatives would cancel (an interval short
//                   against the scales of e^{-Hv} and e^{iNθ}): a 12-point Gauss–Legendre rule
//                   in θ. There the integrand's bandwidth β = (N Δθ + H Δv)/2 ≤ 2 and its
//                   nearest singularity (θ = π/2) is ≥ 10 interval lengths away, which bounds
//                   the rule's error below 1e-17 relative (measured ≤ 3e-15 including rounding
//                   in the tests).
//  far tail         (reported as short_interval) a segment starting many optical depths past
//                   the closest approach of a light near the ray's line, H v_a > 100 with H < 1,
//                   where the forward route would lose H v_a digits' factor and Olver's route
//                   needs ~(18/√H)² steps (more than its 2^20 limit for H < 3e-4, where it
//                   stopped unconverged: errors up to 3e-7 found by tests/airlight/
//                   test_property.cpp). There θ is within 2/v_a of π/2 and the integrand is
//                   e^{-H(v - v_a)} times a function that barely changes over the decay length
//                   1/H, so [v_a, min(v_b, v_a + 46/H)] is cut into pieces with H Δv = 2, each
//                   short as above (Δv = 2/H ≤ 0.02 v_a; N Δθ ≤ 4N/(H v_a²) ≤ 4e-4 N H), and
//                   the 12-point rule on each is summed with the weight e^{-2p} of piece p.
//                   Beyond 46/H the integrand is below e^{-46} = 1e-20 of its start.
#include "haze/airlight/moments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "haze/airlight/expint.hpp"
#include "haze/airlight/numerical.hpp"
#include "haze/airlight/simd.hpp"

namespace haze::airlight {
namespace {

using cplx = std::complex<double>;
constexpr double inf = std::numeric_limits<double>::infinity();
// The forward route multiplies rounding errors by the growth G of the homogeneous solution,
// and the closed form of M_1 loses a further factor max(1, H·v_a) (its real and imaginary
// parts cancel when the segment starts many optical depths past the closest approach). It is
// taken while G ≤ 10 and G·max(1, H v_a) ≤ 100; the Olver route otherwise. (Olver needs
// ~(18/√H)² steps, so for small H and large v_a the forward route is both the cheaper and,
// measured, the more accurate one.)
constexpr double kForwardGrowthLimit = 10;
constexpr double kForwardLossLimit = 100;
// Olver's route stops when the sensitivity of M_N to the boundary value M_{K+1} drops below
// this (with the asymptotic boundary value below; see trig_moments).
constexpr double kOlverSensitivity = 1e-12;

// v = u + sqrt(1 + u²) without cancellation for u < 0, and s = sqrt(1 + u²).
inline void v_of_u(double u, double& v, double& s) {
  s = std::hypot(1.0, u);
  v = u >= 0 ? u + s : 1.0 / (s - u);
}

// Quantities at one end of the interval.
struct End {
  cplx e;                // e^{iθ} = (2v + i(v² - 1))/(v² + 1)
  double one_minus_sin;  // 1 - sin θ = 2/(1 + v²)
  double re_inv;         // Re 1/(v - i) = v/(1 + v²)
};

inline End end_at(double v) {
  if (std::isinf(v)) return {cplx(0, 1), 0, 0};
  if (v <= 1) {
    const double d = 1 + v * v;
    return {cplx(2 * v / d, (v * v - 1) / d), 2 / d, v / d};
  }
  const double w = 1 / v, d = 1 + w * w;
  return {cplx(2 * w / d, (1 - w * w) / d), 2 * w * w / d, w / d};
}

// The 12-point Gauss–Legendre rule on [-1, 1] (computed once).
struct GaussLegendre12 {
  std::vector<double> x, w;
  GaussLegendre12() { gauss_legendre_rule(12, x, w); }
};

const GaussLegendre12& gauss_legendre_12() {
  static const GaussLegendre12 rule;
  return rule;
}

void moments_zero_extinction(const SegmentEnds& s, const End& a, std::span<cplx> out) {
  out[0] = s.dtheta;
  // e^{ikθc} by repeated multiplication; e^{iθc} = e^{iθa} e^{iΔθ/2}.
  const cplx ec = a.e * std::polar(1.0, 0.5 * s.dtheta);
  cplx ek = ec;
  for (std::size_t k = 1; k < out.size(); ++k) {
    out[k] = ek * (2 * std::sin(0.5 * k * s.dtheta) / static_cast<double>(k));
    ek *= ec;
  }
}

void moments_short(const SegmentEnds& s, const End& a, std::span<cplx> out) {
  const auto& gl = gauss_legendre_12();
  for (auto& m : out) m = 0;
  const double half = 0.5 * s.dtheta;
  const double q = 1 + s.v_a * s.v_a;
  for (int j = 0; j < 12; ++j) {
    const double delta = half * (1 + gl.x[j]);  // θ_j - θa
    // v(θa + δ) - v_a = (1 + v_a²) tan(δ/2) / (1 - v_a tan(δ/2)) (tangent addition).
    const double t = std::tan(0.5 * delta);
    const double dvj = q * t / (1 - s.v_a * t);
    const double f = std::exp(-s.H * dvj);
    const cplx e = a.e * std::polar(1.0, delta);
    cplx ek = half * gl.w[j] * f;
    for (auto& m : out) {
      m += ek;
      ek *= e;
    }
  }
}

// The far-tail route (see the top of the file): M_1..M_N into out[1..N] (out[0] is left to the
// closed form). False, with out untouched, where the pieces would not be short.
bool moments_far_tail(const SegmentEnds& s, std::span<cplx> out, std::vector<cplx>& scratch) {
  const std::size_t n = out.size() - 1;
  const double step = 2 / s.H;
  const double v_end = s.v_a + std::min(s.dv, 46 / s.H);
  // The first piece is the widest in θ (θ' = 2/(1 + v²) falls with v).
  const double dtheta0 = 2 * std::atan2(std::min(step, s.dv), 1 + s.v_a * (s.v_a + step));
  if (!(0.5 * (static_cast<double>(n) * dtheta0 + 2) <= 2 && step <= 0.1 * std::sqrt(1 + s.v_a * s.v_a)))
    return false;
  scratch.resize(std::max(scratch.size(), n + 1));
  const std::span<cplx> piece(scratch.data(), n + 1);
  for (std::size_t k = 1; k <= n; ++k) out[k] = 0;
  for (int p = 0;; ++p) {
    const double v0 = s.v_a + p * step, v1 = std::min(v_end, v0 + step);
    if (!(v1 > v0)) break;
    SegmentEnds sub = s;
    sub.v_a = v0;
    sub.v_b = v1;
    sub.dv = v1 - v0;
    sub.dtheta = 2 * std::atan2(sub.dv, 1 + v0 * v1);
    moments_short(sub, end_at(v0), piece);
    const double weight = std::exp(-2.0 * p);  // e^{-H (v0 - v_a)}
    for (std::size_t k = 1; k <= n; ++k) out[k] += weight * piece[k];
    if (v1 >= v_end) break;
  }
  return true;
}

// 1/w for the moderate |w| of the recurrences (no scaling needed, no library NaN recovery).
inline cplx reciprocal(cplx w) {
  const double s = 1 / std::norm(w);
  return {w.real() * s, -w.imag() * s};
}

// Growth of the recurrence's homogeneous solution p_k (p_0 = 0, p_1 = 1) up to k = n,
// stopping early once it exceeds `cap`.
double homogeneous_growth(double H, std::size_t n, double cap) {
  cplx p0 = 0, p1 = 1;
  double g2 = 1;
  const double cap2 = cap * cap;
  for (std::size_t k = 1; k < n; ++k) {
    const cplx p2 = (2.0 * cplx(-H, static_cast<double>(k)) * p1 + static_cast<double>(k - 1) * p0) *
                    (1.0 / static_cast<double>(k + 1));
    p0 = p1;
    p1 = p2;
    g2 = std::max(g2, std::norm(p1));
    if (g2 > cap2) break;
  }
  return std::sqrt(g2);
}

}  // namespace

SegmentEnds segment_ends(const RayLightGeometry& g, double sigma_t, double t0, double t1) {
  SegmentEnds s;
  const double h = g.h;
  s.H = sigma_t * h;
  double sa;
  v_of_u(ray_light_u(g, t0), s.v_a, sa);
  s.log_prefactor = -sigma_t * (t0 + h * sa) - std::log(h);
  if (std::isinf(t1)) {
    s.v_b = inf;
    s.dv = inf;
    s.dtheta = 2 * std::atan2(1.0, s.v_a);  // θb = π/2
    return s;
  }
  double sb;
  v_of_u(ray_light_u(g, t1), s.v_b, sb);
  // v_b - v_a = Δu (v_a + v_b)/(s_a + s_b): from s_b - s_a = (u_b² - u_a²)/(s_a + s_b) and
  // u + s = v; no difference of nearly equal numbers is formed.
  const double du = (t1 - t0) / h;
  const double ssum = sa + sb;
  s.dv = du * (s.v_a / ssum + s.v_b / ssum);
  // θ = 2 atan v - π/2, so Δθ = 2 atan(Δv / (1 + v_a v_b)).
  s.dtheta = 2 * std::atan2(s.dv, 1 + s.v_a * s.v_b);
  return s;
}

namespace {

// The cache entry of H in ws (a fresh one, evicting the oldest of three, if H is not there).
OlverAdjoint& cache_entry(MomentWorkspace& ws, double H, std::size_t n) {
  for (auto& e : ws.per_h)
    if (e.valid && e.H == H && e.n == n) return e;
  OlverAdjoint& e = ws.per_h[ws.next_slot];
  ws.next_slot = (ws.next_slot + 1) % 3;
  e.valid = true;
  e.H = H;
  e.n = n;
  e.growth = homogeneous_growth(H, n, kForwardGrowthLimit);
  e.state = 0;
  e.K = 0;
  return e;
}

// The adjoint solve T^T z = g, g_k = γ_k (k ≤ N), 0 beyond, from the pivots recorded by the
// first direct solve at this H (the same elimination and stopping index K). With
// T = L U, L lower bidiagonal (diagonal m_k, subdiagonal a_k), U unit upper (superdiagonal
// c'_k = c_k/m_k):
//   U^T y = g:  y_k = g_k - c'_{k-1} y_{k-1};   L^T z = y:  z_k = (y_k - a_{k+1} z_{k+1}) / m_k,
// with a_{k+1} = -k.
void solve_adjoint(OlverAdjoint& e, std::span<const cplx> gamma) {
  const std::size_t n = e.n, K = e.K;
  const auto& cp = e.cp;
  const auto& im = e.im;
  e.z.resize(K + 1);
  // y into z (y_k = g_k - c'_{k-1} y_{k-1}), then z in place (z_k = (y_k + k z_{k+1}) / m_k,
  // a_{k+1} = -k, z_{K+1} = 0).
  double yr = 0, yi = 0;
  for (std::size_t j = 1; j <= K; ++j) {
    const double gr = j <= n ? gamma[j].real() : 0.0, gi = j <= n ? gamma[j].imag() : 0.0;
    if (j == 1) {
      yr = gr;
      yi = gi;
    } else {
      const double pr = cp[j - 1].real(), pi = cp[j - 1].imag();
      const double tr = pr * yr - pi * yi, ti = pr * yi + pi * yr;
      yr = gr - tr;
      yi = gi - ti;
    }
    e.z[j] = cplx(yr, yi);
  }
  double zr = 0, zi = 0;
  for (std::size_t j = K; j >= 1; --j) {
    const double jd = static_cast<double>(j);
    const double ur = e.z[j].real() + jd * zr, ui = e.z[j].imag() + jd * zi;
    const double mr = im[j].real(), mi = im[j].imag();
    zr = ur * mr - ui * mi;
    zi = ur * mi + ui * mr;
    e.z[j] = cplx(zr, zi);
  }
  e.state = 2;
  // Blocked, transposed copy for block_sums: B ≈ 2√K, J ≥ K/B a multiple of 8 (whole SIMD
  // vectors; the extra blocks are zero), wr[r·J + j] = Re z_{jB+r+1}.
  std::size_t B = 8;
  while (B * B < 4 * K) B += 4;
  const std::size_t J = ((K + B - 1) / B + 7) / 8 * 8;
  e.block = B;
  e.blocks = J;
  e.wr.assign(B * J, 0.0);
  e.wi.assign(B * J, 0.0);
  for (std::size_t j = 0, i = 0; i < K; ++j)
    for (std::size_t r = 0; r < B && i < K; ++r, ++i) {
      e.wr[r * J + j] = e.z[i + 1].real();
      e.wi[r * J + j] = e.z[i + 1].imag();
    }
}

// x^p by binary powering in long double on split parts (rounded once to double).
inline cplx power(cplx x, std::size_t p) {
  long double rr = 1, ri = 0, yr = x.real(), yi = x.imag();
  while (p) {
    if (p & 1) {
      const long double tr = rr * yr - ri * yi;
      ri = rr * yi + ri * yr;
      rr = tr;
    }
    const long double tr = yr * yr - yi * yi;
    yi = 2 * yr * yi;
    yr = tr;
    p >>= 1;
  }
  return {static_cast<double>(rr), static_cast<double>(ri)};
}

// x^p in double (for the boundary estimate, which enters multiplied by the sensitivity ~1e-12).
inline cplx power_double(cplx x, std::size_t p) {
  double rr = 1, ri = 0, yr = x.real(), yi = x.imag();
  while (p) {
    if (p & 1) {
      const double tr = rr * yr - ri * yi;
      ri = rr * yi + ri * yr;
      rr = tr;
    }
    const double tr = yr * yr - yi * yi;
    yi = 2 * yr * yi;
    yr = tr;
    p >>= 1;
  }
  return {rr, ri};
}

// Σ_{k=1}^{K} z_k x^k at the two ends x = xa, xb, blocked: with w_i = z_{i+1} and blocks of
// B ≈ 2√K coefficients, Σ_k z_k x^k = x Σ_j q_j X^j, X = x^B, q_j = Σ_{r<B} w_{jB+r} x^r. The J
// block polynomials run as independent Horner chains across j (SIMD lanes, simd.hpp; no
// latency chain of length K), X comes from long double powering and the outer Horner in X
// (J steps) runs in long double, so a chain of roundings is ~B + J long instead of K:
// measured on the high-order table this halves the worst error of a plain double Horner.
void block_sums(const OlverAdjoint& e, cplx xa, cplx xb, std::vector<double>& scratch, cplx& pa,
                cplx& pb) {
  const std::size_t B = e.block, J = e.blocks;
  scratch.resize(4 * J);
  block_polynomials_2(e.wr.data(), e.wi.data(), B, J, xa, xb, scratch.data());
  const double* qar = scratch.data();
  const double* qai = qar + J;
  const double* qbr = qai + J;
  const double* qbi = qbr + J;
  // Outer Horner in long double on split parts (no library NaN recovery in the products).
  const cplx Xa = power(xa, B), Xb = power(xb, B);
  const long double xar = Xa.real(), xai = Xa.imag(), xbr = Xb.real(), xbi = Xb.imag();
  long double sar = 0, sai = 0, sbr = 0, sbi = 0;
  for (std::size_t j = J; j-- > 0;) {
    const long double tar = sar * xar - sai * xai + qar[j], tai = sar * xai + sai * xar + qai[j];
    const long double tbr = sbr * xbr - sbi * xbi + qbr[j], tbi = sbr * xbi + sbi * xbr + qbi[j];
    sar = tar;
    sai = tai;
    sbr = tbr;
    sbi = tbi;
  }
  const long double ar = xa.real(), ai = xa.imag(), br = xb.real(), bi = xb.imag();
  pa = cplx(static_cast<double>(sar * ar - sai * ai), static_cast<double>(sar * ai + sai * ar));
  pb = cplx(static_cast<double>(sbr * br - sbi * bi), static_cast<double>(sbr * bi + sbi * br));
}

// trig_moments, and with non-empty gamma trig_moment_sum's Olver route: from the second
// interval at an H on, *summed is set, *olver_sum receives Σ_{k=1}^{N} γ_k M_k and out[1..N]
// is left untouched.
MomentRoute moments_impl(const SegmentEnds& s, std::span<cplx> out, MomentWorkspace& ws,
                         std::span<const cplx> gamma, cplx* olver_sum, bool* summed) {
  if (out.empty()) return MomentRoute::zero_extinction;
  const std::size_t n = out.size() - 1;  // highest order N
  const End a = end_at(s.v_a);
  if (!(s.dv > 0)) {
    for (auto& m : out) m = 0;
    return MomentRoute::short_interval;
  }
  if (s.H == 0) {
    moments_zero_extinction(s, a, out);
    return MomentRoute::zero_extinction;
  }
  // Short interval: both scales of the integrand resolved by the 12-point rule.
  if (std::isfinite(s.dv)) {
    const double beta = 0.5 * (static_cast<double>(n) * s.dtheta + s.H * s.dv);
    if (beta <= 2 && s.dv <= 0.1 * std::sqrt(1 + s.v_a * s.v_a)) {
      moments_short(s, a, out);
      return MomentRoute::short_interval;
    }
  }

  const End b = end_at(s.v_b);
  const double fb = std::isinf(s.dv) ? 0.0 : std::exp(-s.H * s.dv);  // f(θb)/f(θa)
  // J_1 = ∫_{va}^{vb} e^{-H(v - va)} / (v - i) dv = S_1(H(va - i)) - e^{-HΔv} S_1(H(vb - i)).
  cplx j1 = expint_e1_scaled(s.H * cplx(s.v_a, -1));
  if (fb > 0) j1 -= fb * expint_e1_scaled(s.H * cplx(s.v_b, -1));
  // 1/(1 + v²) = Im(1/(v - i)) and dθ = 2 dv/(1 + v²):  M_0 = 2 Im J_1.
  const double m0 = 2 * j1.imag();
  out[0] = m0;
  if (n == 0) return MomentRoute::forward;

  // B_k = (1 - sin θb) f_b e^{ikθb} - (1 - sin θa) e^{ikθa}, by running powers.
  const double wb = b.one_minus_sin * fb, wa = a.one_minus_sin;

  OlverAdjoint* entry = gamma.empty() ? nullptr : &cache_entry(ws, s.H, n);
  const double growth = entry ? entry->growth : homogeneous_growth(s.H, n, kForwardGrowthLimit);
  if (growth <= kForwardGrowthLimit && growth * std::max(1.0, s.H * s.v_a) <= kForwardLossLimit) {
    // M_1: Re M_1 = -H M_0 - B_0 (the recurrence at k = 0, with M_{-1} = conj M_1), and
    // Im M_1 = ∫ f sin θ = M_0 - ∫ f (1 - sin θ) dθ with ∫ f (1 - sin θ) dθ = 4 ∫ e^{..}/(1+v²)² dv
    // = -2 Re[J_2 + i J_1], J_2 = 1/(va - i) - f_b/(vb - i) - H J_1 (by parts):
    // Im M_1 = 2 (Re 1/(va - i) - f_b Re 1/(vb - i)) - 2 H Re J_1.
    const double b0 = wb - wa;
    out[1] = cplx(-s.H * m0 - b0, 2 * (a.re_inv - fb * b.re_inv) - 2 * s.H * j1.real());
    cplx ea = a.e, eb = b.e;  // e^{ikθ} at k = 1
    for (std::size_t k = 1; k < n; ++k) {
      const cplx bk = wb * eb - wa * ea;
      const double kd = static_cast<double>(k);
      out[k + 1] = (2.0 * cplx(-s.H, kd) * out[k] + (kd - 1) * out[k - 1] - 2.0 * bk) * (1.0 / (kd + 1));
      ea *= a.e;
      eb *= b.e;
    }
    return MomentRoute::forward;
  }

  if (s.H < 1 && s.H * s.v_a > kForwardLossLimit && moments_far_tail(s, out, ws.piece))
    return MomentRoute::short_interval;

  if (entry && entry->state >= 1) {
    // Olver through the adjoint (trig_moment_sum): S = Σ z_k d_k - (K + 1) z_K M_{K+1},
    // d_k = -2 (w_b e^{ikθb} - w_a e^{ikθa}), M_{K+1} the asymptotic boundary value below.
    if (entry->state == 1) solve_adjoint(*entry, gamma);
    const std::size_t K = entry->K;
    cplx pa, pb;
    block_sums(*entry, a.e, wb != 0 ? b.e : cplx(0, 0), ws.sums, pa, pb);
    const double kk = static_cast<double>(K + 1);
    auto particular = [&](double w, const End& e) -> cplx {
      if (w == 0) return 0;
      return -w * reciprocal(cplx(s.H + e.e.real(), -kk * e.one_minus_sin)) * power_double(e.e, K + 1);
    };
    const cplx boundary = particular(wb, b) - particular(wa, a);
    *olver_sum = -2.0 * (wb * pb - wa * pa) - kk * entry->z[K] * boundary;
    *summed = true;
    return MomentRoute::olver;
  }
  // Olver: equations k = 1..K-1,  a_k M_{k-1} + b_k M_k + c_k M_{k+1} = d_k with
  // a_k = -(k - 1), b_k = -2(ik - H), c_k = k + 1, d_k = -2 B_k, and M_K = 0.
  // With a cache entry (trig_moment_sum) the pivots go straight into it: they depend on H
  // only and serve the next interval's adjoint solve.
  auto& cp = entry ? entry->cp : ws.c;
  auto& dp = ws.d;
  auto& im = entry ? entry->im : ws.inv_m;
  cp.resize(std::max<std::size_t>(cp.size(), n + 2));
  dp.resize(std::max<std::size_t>(dp.size(), n + 2));
  im.resize(std::max<std::size_t>(im.size(), n + 2));
  cplx ea = a.e, eb = b.e;
  double sensitivity2 = 1;
  std::size_t k = 1;
  constexpr std::size_t k_limit = 1 << 20;  // cannot be reached for H > 0 (growth e^{2√(Hk)})
  for (;; ++k) {
    // Each buffer grows on its own (dp is shared by the cache entries' pivot buffers).
    if (k + 1 >= cp.size()) cp.resize(2 * (k + 1));
    if (k + 1 >= dp.size()) dp.resize(2 * (k + 1));
    if (k + 1 >= im.size()) im.resize(2 * (k + 1));
    const double kd = static_cast<double>(k);
    const cplx bk = wb * eb - wa * ea;
    ea *= a.e;
    eb *= b.e;
    const cplx bcoef = -2.0 * cplx(-s.H, kd);
    const cplx dk = -2.0 * bk;
    const double ak = -(kd - 1);
    cplx m, rhs;
    if (k == 1) {
      m = bcoef;
      rhs = dk;
    } else {
      m = bcoef - ak * cp[k - 1];
      rhs = dk - ak * dp[k - 1];
    }
    const cplx inv_m = reciprocal(m);
    im[k] = inv_m;
    cp[k] = (kd + 1) * inv_m;
    dp[k] = rhs * inv_m;
    if (k >= n) {
      sensitivity2 *= std::norm(cp[k]);  // squared, to avoid a square root per step
      if (sensitivity2 < kOlverSensitivity * kOlverSensitivity || k >= k_limit) break;
    }
  }
  if (entry) {
    entry->K = k;
    entry->state = 1;
  }
  // Back substitution from the boundary value M_{K+1} estimated by the particular solution of
  // the recurrence for each end's geometric right-hand side -2 w e^{ik θ}: for k ≫ 1,
  //   M_k ≈ X_b e^{ikθb} - X_a e^{ikθa},  X = -w / (H + cos θ - ik (1 - sin θ)),
  // which cuts the error of the start from |M_K| to O(|M_K|/(K (1 - sin θ))) (measured 100-
  // 1000x), so that a sensitivity of 1e-12 leaves errors below 1e-15·max|M_k| with about half
  // the steps that M_K = 0 needs for 1e-17.
  const double kk = static_cast<double>(k + 1);
  auto particular = [&](double w, const End& e, cplx ek) -> cplx {
    if (w == 0) return 0;
    return -w * reciprocal(cplx(s.H + e.e.real(), -kk * e.one_minus_sin)) * ek;
  };
  cplx next = particular(wb, b, eb) - particular(wa, a, ea);
  for (std::size_t j = k; j >= 1; --j) {
    const cplx y = dp[j] - cp[j] * next;
    if (j <= n) out[j] = y;
    next = y;
  }
  return MomentRoute::olver;
}

}  // namespace

MomentRoute trig_moments(const SegmentEnds& s, std::span<cplx> out, MomentWorkspace& ws) {
  return moments_impl(s, out, ws, {}, nullptr, nullptr);
}

double trig_moment_sum(const SegmentEnds& s, std::span<const cplx> gamma, std::span<cplx> moments,
                       MomentWorkspace& ws, MomentRoute& route) {
  if (gamma.empty()) {
    route = MomentRoute::zero_extinction;
    return 0;
  }
  cplx olver_sum = 0;
  bool summed = false;
  route = moments_impl(s, moments.first(gamma.size()), ws, gamma, &olver_sum, &summed);
  if (summed) return gamma[0].real() * moments[0].real() + 2 * olver_sum.real();
  double sum = gamma[0].real() * moments[0].real();
  for (std::size_t k = 1; k < gamma.size(); ++k) sum += 2 * (gamma[k] * moments[k]).real();
  return sum;
}

}  // namespace haze::airlight
