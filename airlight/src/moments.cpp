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
//                   it goes, from an estimate of the boundary value M_{K+1} and the sensitivity
//                   Π|c'_j| of M_N to it, in four levels (the first whose estimate holds):
//                   levels 0 and 1, a finite interval whose two ends' asymptotic series
//                   (end_series, repeated integration by parts) converge at K + 1: sensitivity
//                   < 1e-2 and < 1e-4; level 2, the same with the far end possibly at
//                   infinity: < 1e-6; level 3, any ends, the one-term particular solution:
//                   < 1e-12. At order 96 the series levels stop at a fifth (finite intervals)
//                   to a half (infinite ones) of level 3's K (~200 steps instead of ~1000 for
//                   H ≈ 0.5). M_0 still comes from its closed form. trig_moment_sum (the scalar
//                   ClosedFormMethod::evaluate) folds this solve into the segment's sum: T
//                   depends on H only, so the elimination at an H solves the adjoint
//                   z = T^{-T} γ per level, and every interval at that H is two polynomials of
//                   degree K in e^{iθa}, e^{iθb} (block_sums), no division.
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
//                   (MomentWorkspace::far_tail_depth: a requested tolerance stops earlier,
//                   with the bound derived in closed_form.cpp.)
#include "haze/airlight/moments.hpp"

#include "expint_detail.hpp"
#include "moments_detail.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "haze/airlight/expint.hpp"
#include "haze/airlight/gauss_legendre.hpp"
#include "simd_detail.hpp"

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
// v = u + sqrt(1 + u²) without cancellation for u < 0, and s = sqrt(1 + u²).
// (s as the batched kernels form it: sqrt(u² + 1), |u| past 1e8, where they agree with hypot.)
inline void v_of_u(double u, double& v, double& s) {
  s = std::abs(u) > 1e8 ? std::abs(u) : std::sqrt(u * u + 1.0);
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

// sin x and cos x for |x| ≤ 0.1 by their Taylor polynomials through x^11 and x^10 (exact to
// < 1e-18 relative there), each step rounded as moments_batch-inl.h's ShortIntervalSum.
inline void sin_cos_small(double x, double& sn, double& cs) {
  using detail::mul_add_rounded;
  const double x2 = x * x;
  double sp = -1.0 / 39916800;
  sp = mul_add_rounded(sp, x2, 1.0 / 362880);
  sp = mul_add_rounded(sp, x2, -1.0 / 5040);
  sp = mul_add_rounded(sp, x2, 1.0 / 120);
  sp = mul_add_rounded(sp, x2, -1.0 / 6);
  sn = mul_add_rounded(sp * x2, x, x);
  double cp = -1.0 / 3628800;
  cp = mul_add_rounded(cp, x2, 1.0 / 40320);
  cp = mul_add_rounded(cp, x2, -1.0 / 720);
  cp = mul_add_rounded(cp, x2, 1.0 / 24);
  cp = mul_add_rounded(cp, x2, -0.5);
  cs = mul_add_rounded(cp, x2, 1.0);
}

// On this route Δθ = 2 atan(Δv/(1 + v_a v_b)) ≤ 2Δv/(1 + v_a²) ≤ 0.2, so every node's
// δ/2 ≤ 0.1 (and the far tail's pieces are shorter still).
void moments_short(const SegmentEnds& s, const End& a, std::span<cplx> out, int nodes) {
  const GaussLegendreRule& gl = gauss_legendre(nodes);
  for (auto& m : out) m = 0;
  const double half = 0.5 * s.dtheta;
  const double q = 1 + s.v_a * s.v_a;
  double dv[12], f[12];
  cplx rot[12];
  for (int j = 0; j < nodes; ++j) {
    const double delta = half * (1 + gl.nodes[j]);  // θ_j - θa
    // v(θa + δ) - v_a = q tan(δ/2) / (1 - v_a tan(δ/2)) (tangent addition) = q s/(c - v_a s)
    // with s, c the sine and cosine of δ/2; e^{iδ} = (c² - s², 2sc).
    double sn, cs;
    sin_cos_small(0.5 * delta, sn, cs);
    dv[j] = -(s.H * (q * sn / (cs - s.v_a * sn)));
    rot[j] = cplx((cs - sn) * (cs + sn), 2 * (sn * cs));
  }
  detail::lane_exp_n(dv, f, nodes);  // every e^{-H (v_j - v_a)} in one call
  // M_k = Σ_j w_j f_j e^{ikθ_j}, the powers by running products per node. The loop over k is
  // outside so that the twelve nodes' products are independent chains (the order of every
  // operation, and so every bit, is that of a loop over nodes outside: each M_k still adds
  // the nodes in order j = 0..11, as the kernels' ShortIntervalSum does).
  double er[12], ei[12], pr[12], pi[12];
  for (int j = 0; j < nodes; ++j) {
    const cplx e = detail::cmul(a.e, rot[j]);
    er[j] = e.real();
    ei[j] = e.imag();
    pr[j] = half * gl.weights[j] * f[j];
    pi[j] = 0;
  }
  for (auto& m : out) {
    double mr = 0, mi = 0;
    for (int j = 0; j < nodes; ++j) {
      mr += pr[j];
      mi += pi[j];
      const double tr = pr[j] * er[j] - pi[j] * ei[j];
      pi[j] = pr[j] * ei[j] + pi[j] * er[j];
      pr[j] = tr;
    }
    m = cplx(mr, mi);
  }
}

// The far-tail route (see the top of the file): M_1..M_N into out[1..N] (out[0] is left to the
// closed form). False, with out untouched, where the pieces would not be short.
bool moments_far_tail(const SegmentEnds& s, double depth, int nodes, std::span<cplx> out, std::vector<cplx>& scratch) {
  const std::size_t n = out.size() - 1;
  const double step = 2 / s.H;
  const double v_end = s.v_a + std::min(s.dv, depth / s.H);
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
    moments_short(sub, end_at(v0), piece, nodes);
    const double weight = std::exp(-2.0 * p);  // e^{-H (v0 - v_a)}
    for (std::size_t k = 1; k <= n; ++k) out[k] += weight * piece[k];
    if (v1 >= v_end) break;
  }
  return true;
}

// 1/w for the moderate |w| of the recurrences (no scaling needed, no library NaN recovery),
// and complex products and |w|² written out as the batched kernels form them.
using detail::cmul;
using detail::norm2;
inline cplx reciprocal(cplx w) { return detail::recip_plain(w); }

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
    g2 = std::max(g2, norm2(p1));
    if (g2 > cap2) break;
  }
  return std::sqrt(g2);
}

}  // namespace

static_assert(detail::kOlverLevels == sizeof(OlverAdjoint::K) / sizeof(OlverAdjoint::K[0]));

MomentWorkspace::MomentWorkspace() = default;
MomentWorkspace::~MomentWorkspace() = default;
MomentWorkspace::MomentWorkspace(const MomentWorkspace& o)
    : c(o.c), d(o.d), piece(o.piece), sums(o.sums), far_tail_depth(o.far_tail_depth), short_nodes(o.short_nodes),
      cache(o.cache ? std::make_unique<MomentCache>(*o.cache) : nullptr) {}
MomentWorkspace& MomentWorkspace::operator=(const MomentWorkspace& o) {
  if (this != &o) *this = MomentWorkspace(o);
  return *this;
}
MomentWorkspace::MomentWorkspace(MomentWorkspace&&) noexcept = default;
MomentWorkspace& MomentWorkspace::operator=(MomentWorkspace&&) noexcept = default;

void MomentWorkspace::forget_gamma() {
  if (cache)
    for (auto& e : cache->per_h) e.valid = false;
}

int MomentWorkspace::olver_level() const {
  int level = -1;
  if (cache)
    for (const auto& e : cache->per_h)
      if (e.valid)
        for (int l = 0; l < detail::kOlverLevels; ++l)
          if (e.level[l].solved && (level < 0 || l < level)) level = l;
  return level;
}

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
    s.dtheta = 2 * detail::lane_atan2_first_quadrant(1.0, s.v_a);  // θb = π/2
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
  s.dtheta = 2 * detail::lane_atan2_first_quadrant(s.dv, 1 + s.v_a * s.v_b);
  return s;
}

namespace {

// The cache entry of H in ws (a fresh one, evicting the oldest of three, if H is not there).
OlverAdjoint& cache_entry(MomentWorkspace& ws, double H, std::size_t n) {
  if (!ws.cache) ws.cache = std::make_unique<MomentCache>();
  MomentCache& cache = *ws.cache;
  for (auto& e : cache.per_h)
    if (e.valid && e.H == H && e.n == n) return e;
  OlverAdjoint& e = cache.per_h[cache.next_slot];
  cache.next_slot = (cache.next_slot + 1) % 3;
  e.valid = true;
  e.H = H;
  e.n = n;
  e.growth = homogeneous_growth(H, n, kForwardGrowthLimit);
  e.steps = 0;
  e.c_prev = e.y_prev = 0;
  e.sensitivity2 = 1;
  for (auto& K : e.K) K = 0;
  for (auto& l : e.level) l.solved = false;
  return e;
}

// Olver's elimination at e.H for the adjoint solve T^T z = g, g_k = γ_k (k ≤ N), 0 beyond,
// continued from where it stopped until `level`'s stopping index is reached (recording every
// level passed on the way). With T = L U, L lower bidiagonal (diagonal m_k, subdiagonal
// a_k = -(k - 1)), U unit upper (superdiagonal c'_k = c_k/m_k): U^T y = g runs in the same
// loop, y_1 = g_1, y_k = g_k - c'_{k-1} y_{k-1}; y_k and 1/m_k are kept for solve_level.
// c'_{k-1} and y_{k-1} are carried in registers: the pivot chain (a division per step) is the
// loop's critical path, and reading them back from memory put a store-to-load forwarding
// delay on it.
void eliminate(OlverAdjoint& e, int level, std::span<const cplx> gamma) {
  constexpr std::size_t k_limit = 1 << 20;  // cannot be reached for H > 0 (growth e^{2√(Hk)})
  const double H = e.H;
  const std::size_t n = e.n;
  std::size_t k = e.steps;
  cplx c_prev = e.c_prev, y_prev = e.y_prev;
  double sensitivity2 = e.sensitivity2;
  while (e.K[level] == 0) {
    ++k;
    if (k + 1 >= e.y.size()) {
      e.y.resize(2 * (k + 1));
      e.inv_m.resize(2 * (k + 1));
    }
    const double kd = static_cast<double>(k);
    const cplx bcoef = -2.0 * cplx(-H, kd);
    const double ak = -(kd - 1);
    const cplx g = k < gamma.size() ? gamma[k] : cplx(0, 0);
    y_prev = k == 1 ? g : g - cmul(c_prev, y_prev);
    e.y[k] = y_prev;
    const cplx m = k == 1 ? bcoef : bcoef - ak * c_prev;
    const cplx inv_m = reciprocal(m);
    e.inv_m[k] = inv_m;
    c_prev = (kd + 1) * inv_m;
    if (k >= n) {
      sensitivity2 *= norm2(c_prev);  // squared, to avoid a square root per step
      for (int l = 0; l < detail::kOlverLevels; ++l)
        if (e.K[l] == 0 && (sensitivity2 < detail::kOlverLevelSensitivity2[l] || k >= k_limit)) e.K[l] = k;
    }
  }
  e.steps = k;
  e.c_prev = c_prev;
  e.y_prev = y_prev;
  e.sensitivity2 = sensitivity2;
}

// L^T z = y for the system truncated at `level`'s K: z_K+1 = 0, z_j = (y_j + j z_{j+1}) / m_j
// as z_j = a_j + b_j z_{j+1} with a_j = y_j/m_j and b_j = j/m_j (off the latency chain), each
// product written out as the batched kernels form it; then z in blocks for block_sums.
const OlverAdjoint::Level& solve_level(OlverAdjoint& e, int level) {
  OlverAdjoint::Level& l = e.level[level];
  if (l.solved) return l;
  const std::size_t K = e.K[level];
  if (l.z.size() < K + 1) l.z.resize(K + 1);
  cplx z = 0;
  for (std::size_t j = K; j >= 1; --j) {
    const double jd = static_cast<double>(j);
    const cplx im = e.inv_m[j];
    // (the kernels form a_j and b_j in the elimination)
    const cplx aj = cmul(e.y[j], im), bj(im.real() * jd, im.imag() * jd);
    z = aj + cmul(bj, z);
    l.z[j] = z;
  }
  l.solved = true;
  // Blocked, transposed copy for block_sums: J ≥ K/B blocks, a multiple of 8 (whole SIMD
  // vectors; the extra blocks are zero), wr[r·J + j] = Re z_{jB+r+1}.
  const std::size_t B = detail::kAdjointBlock;
  const std::size_t J = ((K + B - 1) / B + 7) / 8 * 8;
  l.blocks = J;
  l.wr.assign(B * J, 0.0);
  l.wi.assign(B * J, 0.0);
  for (std::size_t i = 0; i < K; ++i) {
    l.wr[(i % B) * J + i / B] = l.z[i + 1].real();
    l.wi[(i % B) * J + i / B] = l.z[i + 1].imag();
  }
  return l;
}

// x^p by binary powering (a few ulps times log2 p: the boundary estimate enters the moments
// multiplied by the sensitivity, ≤ 1e-2), each step written out as the batched kernels do it.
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
// B = kAdjointBlock coefficients, Σ_k z_k x^k = x Σ_j q_j X^j, X = x^B (by squaring),
// q_j = Σ_{r<B} w_{jB+r} x^r. The J block polynomials run as independent Horner chains across
// j (SIMD lanes, simd.hpp; fused multiply-adds where the target has them), then the outer
// Horner in X (J steps, rounded twice per step), so a chain of roundings is B + J long
// instead of K and the latency chain J instead of K. The batched kernels run the same
// operations on each lane (moments_batch-inl.h BlockSums), so both paths give the same bits.
void block_sums(std::size_t J, const std::vector<double>& wr, const std::vector<double>& wi, cplx xa, cplx xb,
                std::vector<double>& scratch, cplx& pa, cplx& pb) {
  const std::size_t B = detail::kAdjointBlock;
  scratch.resize(4 * J);
  block_polynomials_2(wr.data(), wi.data(), B, J, xa, xb, scratch.data());
  const double* qar = scratch.data();
  const double* qai = qar + J;
  const double* qbr = qai + J;
  const double* qbi = qbr + J;
  cplx Xa = xa, Xb = xb;
  for (std::size_t s = 1; s < B; s *= 2) {
    Xa = cmul(Xa, Xa);
    Xb = cmul(Xb, Xb);
  }
  cplx sa = 0, sb = 0;
  for (std::size_t j = J; j-- > 0;) {
    const cplx ta = cmul(sa, Xa), tb = cmul(sb, Xb);
    sa = cplx(ta.real() + qar[j], ta.imag() + qai[j]);
    sb = cplx(tb.real() + qbr[j], tb.imag() + qbi[j]);
  }
  pa = cmul(xa, sa);
  pb = cmul(xb, sb);
}

// Olver's boundary value M_{K+1}, by one of two estimates.
//
// end_series: the asymptotic expansion of each end's contribution for large k. A finite
// interval's moment is M_k = T_k(θa) - f_b T_k(θb), T_k(θe) = ∫_{θe}^{π/2} G(θ) e^{ikθ} dθ with
// G = f/f(θe), and repeated integration by parts (G and its derivatives vanish at π/2) gives
//   T_k(θe) ~ -e^{ikθe} Σ_{m≥0} (-1)^m G^{(m)}(θe) / (ik)^{m+1} = e^{ikθe} (i/k) Σ_m i^m ε_m,
// ε_m = G^{(m)}(θe)/k^m. G solves (1 - sin θ) G' = -H G, so with the Taylor coefficients q_j of
// q(θe + δ) = 1 - sin(θe + δ) (j! q_j cycling through -cos θe, sin θe, cos θe, -sin θe from
// j = 1; q_0 = 1 - sin θe) and t_m = G^{(m)}/(m! k^m), the equation's δ^m coefficient gives
//   t_{m+1} = -[(H/k) t_m + Σ_{j=1}^{m} (q_j/k^j) (m + 1 - j) t_{m+1-j}] / ((m + 1) q_0),
// t_0 = 1, ε_m = m! t_m: one multiply-add per (m, j), no derivative formulas.
// The terms fall like max(H/(kq), 1/(k·(π/2 - θe)))^m while that is small, so the series is
// summed until two consecutive terms are below `tol` of the first (converged) or stopped when
// a term grows or the first is above 1/2 (failed: the end is too close to π/2 for this k; see
// moments_impl for what then).
// Why the expansion can be used although the moments also contain a part that it misses: the
// part of T_k that no integration by parts sees (a saddle point of e^{-Hv} e^{ikθ(v)} at
// |v| ≈ √(2k/H)) is common to both ends of a finite interval and cancels in M_k exactly; for
// an interval to infinity it remains, of size ~e^{H v_a - 2√(kH)}, but it solves the
// homogeneous recurrence as its minimal solution, so the elimination damps its neglect by the
// square of the sensitivity (hence level 2's tighter threshold). Measured against the
// old estimate below and the mpmath tables: tests/airlight/test_moments.cpp and test_segments.cpp.
// (GCC's vectoriser pairs the products' loads across u_m, stored by the previous term, and a
// 16-byte load over a just-stored 8-byte value is not forwarded: measured 2x slower.)
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-vectorize")))
#endif
bool end_series(const End& end, double H, double kk, double tol, cplx& sum) {
  using detail::kEndSeriesTerms;
  using detail::kInverseInteger;
  const double sn = end.e.imag(), cs = end.e.real(), q = end.one_minus_sin;
  if (!(q > 0)) return false;
  const double kinv = 1.0 / kk, hk = H * kinv, iq = 1.0 / q;
  if (!(hk * iq <= detail::kEndSeriesFirstTermLimit)) return false;
  const double qd[4] = {-sn, -cs, sn, cs};  // j! q_j for j mod 4 = 0, 1, 2, 3 (j ≥ 1)
  double Q[kEndSeriesTerms], t[kEndSeriesTerms], u[kEndSeriesTerms];  // q_j/k^j, t_m, m t_m
  t[0] = 1;
  u[0] = 0;
  double r = 1, fact = 1;  // k^{-j}/j!, (m + 1)!
  double re = 1, im = 0, prev = 1;
  for (int m = 0; m + 1 < kEndSeriesTerms; ++m) {
    if (m >= 1) {
      r = (r * kinv) * kInverseInteger[m];
      Q[m] = qd[m & 3] * r;
    }
    // The oldest terms first and the newest (u_m, t_m) last: the sum's chain of additions then
    // runs while the previous term is still being formed.
    double acc = 0;
    for (int j = m; j >= 1; --j) acc = acc + Q[j] * u[m + 1 - j];
    acc = acc + hk * t[m];
    const double tn = -((acc * iq) * kInverseInteger[m + 1]);
    t[m + 1] = tn;
    u[m + 1] = static_cast<double>(m + 1) * tn;
    fact = fact * static_cast<double>(m + 1);
    const double e = fact * tn;  // ε_{m+1}
    switch ((m + 1) & 3) {  // i^{m+1} ε_{m+1}
      case 0: re = re + e; break;
      case 1: im = im + e; break;
      case 2: re = re - e; break;
      default: im = im - e; break;
    }
    const double ae = std::abs(e);
    if (ae < tol && prev < tol) {
      sum = {re, im};
      return true;
    }
    if (m + 1 > 4 && ae > prev && ae > detail::kEndSeriesDiverge) return false;
    prev = ae;
  }
  return false;
}

// M_{K+1} from the two ends' series sums (kk = K + 1, x^{kk} by binary powering):
//   (i/kk) (x_a^{kk} Σ_a - f_b x_b^{kk} Σ_b),  the far end left out where w_b = 0.
cplx series_boundary(double kk, std::size_t p, const End& a, const End& b, double fb, bool with_b, cplx sum_a,
                     cplx sum_b) {
  const double kinv = 1.0 / kk;
  const cplx ta = cmul(power_double(a.e, p), sum_a);
  cplx tb = 0;
  if (with_b) {
    const cplx t = cmul(power_double(b.e, p), sum_b);
    tb = cplx(t.real() * fb, t.imag() * fb);
  }
  const cplx diff(ta.real() - tb.real(), ta.imag() - tb.imag());
  return {-(diff.imag() * kinv), diff.real() * kinv};
}

// The one-term estimate (the last level, any ends): the particular solution of the recurrence for each
// end's geometric right-hand side -2 w e^{ikθ}, for k ≫ 1
//   M_k ≈ X_b e^{ikθb} - X_a e^{ikθa},  X = -w / (H + cos θ - ik (1 - sin θ)),
// which cuts the error of the start from |M_K| to O(|M_K|/(K (1 - sin θ))) (measured 100-
// 1000x), so that a sensitivity of 1e-12 leaves errors below 1e-15·max|M_k| with about half
// the steps that M_K = 0 needs for 1e-17.
cplx particular_boundary(double H, double kk, std::size_t p, const End& a, const End& b, double wa, double wb) {
  auto particular = [&](double w, const End& end) -> cplx {
    if (w == 0) return 0;
    const cplx r = reciprocal(cplx(H + end.e.real(), -(kk * end.one_minus_sin)));
    return cmul(cplx(r.real() * -w, r.imag() * -w), power_double(end.e, p));
  };
  return particular(wb, b) - particular(wa, a);
}

// M_{K+1} by `level`'s estimate for these ends (K that level's stopping index): on the series
// levels only where both ends' series converge at K + 1, and on the first levels only with a
// finite far end (w_b ≠ 0), false otherwise; on the last level always.
bool level_boundary(int level, double H, std::size_t K, const End& a, const End& b, double wa, double wb, double fb,
                    cplx& boundary) {
  const double kk = static_cast<double>(K + 1);
  if (level + 1 == detail::kOlverLevels) {
    boundary = particular_boundary(H, kk, K + 1, a, b, wa, wb);
    return true;
  }
  const bool with_b = wb != 0;
  if (!with_b && level < detail::kOlverFirstInfiniteLevel) return false;
  // The far end first: nearer π/2, its series fails more often.
  const double tol = detail::kOlverLevelSeriesTolerance[level];
  cplx sum_a, sum_b = 0;
  if ((with_b && !end_series(b, H, kk, tol, sum_b)) || !end_series(a, H, kk, tol, sum_a)) return false;
  boundary = series_boundary(kk, K + 1, a, b, fb, with_b, sum_a, sum_b);
  return true;
}

// Σ_{k=1}^{N} γ_k M_k on Olver's route from the adjoint z_1..z_K (one level's) in blocks:
//   Σ z_k d_k - (K + 1) z_K M_{K+1},  d_k = -2 (w_b e^{ikθb} - w_a e^{ikθa}),
// with M_{K+1} the boundary value of that level.
cplx adjoint_sum(const OlverAdjoint::Level& l, std::size_t K, const End& a, const End& b, double wa, double wb,
                 cplx boundary, std::vector<double>& scratch) {
  cplx pa, pb;
  block_sums(l.blocks, l.wr, l.wi, a.e, wb != 0 ? b.e : cplx(0, 0), scratch, pa, pb);
  const double kk = static_cast<double>(K + 1);
  const cplx d(wb * pb.real() - wa * pa.real(), wb * pb.imag() - wa * pa.imag());
  const cplx zk(l.z[K].real() * kk, l.z[K].imag() * kk);
  const cplx t = cmul(zk, boundary);
  return {d.real() * -2.0 - t.real(), d.imag() * -2.0 - t.imag()};
}

// Olver's route for trig_moment_sum: the first level whose boundary estimate holds for these
// ends (levels 0, 1 for a finite interval whose two series converge at that level's K + 1,
// level 2 where the series converge there, level 3 otherwise), its elimination and adjoint
// from the cache.
cplx olver_route_sum(OlverAdjoint& e, std::span<const cplx> gamma, const End& a, const End& b, double wa, double wb,
                     double fb, std::vector<double>& scratch) {
  for (int level = 0;; ++level) {
    eliminate(e, level, gamma);
    cplx boundary;
    if (level_boundary(level, e.H, e.K[level], a, b, wa, wb, fb, boundary))
      return adjoint_sum(solve_level(e, level), e.K[level], a, b, wa, wb, boundary, scratch);
  }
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
      moments_short(s, a, out, ws.short_nodes);
      return MomentRoute::short_interval;
    }
  }

  const End b = end_at(s.v_b);
  const double fb = std::isinf(s.dv) ? 0.0 : detail::lane_exp(-(s.H * s.dv));  // f(θb)/f(θa)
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

  if (s.H < 1 && s.H * s.v_a > kForwardLossLimit && moments_far_tail(s, ws.far_tail_depth, ws.short_nodes, out, ws.piece))
    return MomentRoute::short_interval;

  if (entry) {
    // trig_moment_sum: every interval at this H (the first too) through the adjoint, so that
    // the value does not depend on what was evaluated before, and the batched kernels (which
    // run the same elimination, the same levels, the same adjoint solve and this sum per
    // lane) give the same bits.
    *olver_sum = olver_route_sum(*entry, gamma, a, b, wa, wb, fb, ws.sums);
    *summed = true;
    return MomentRoute::olver;
  }
  // Olver for the moments themselves: equations k = 1..K-1,
  //   a_k M_{k-1} + b_k M_k + c_k M_{k+1} = d_k,  a_k = -(k - 1), b_k = -2(ik - H), c_k = k + 1,
  // d_k = -2 B_k, eliminated forward to the first level whose boundary estimate holds for
  // these ends (as olver_route_sum), then back substitution from that estimate of M_{K+1}.
  auto& cp = ws.c;
  auto& dp = ws.d;
  cp.resize(std::max<std::size_t>(cp.size(), n + 2));
  dp.resize(std::max<std::size_t>(dp.size(), n + 2));
  cplx ea = a.e, eb = b.e;
  double sensitivity2 = 1;
  std::size_t k = 1;
  constexpr std::size_t k_limit = 1 << 20;
  bool crossed[detail::kOlverLevels] = {};
  cplx next = 0;
  cplx c_prev = 0, d_prev = 0;
  for (;; ++k) {
    if (k + 1 >= cp.size()) cp.resize(2 * (k + 1));
    if (k + 1 >= dp.size()) dp.resize(2 * (k + 1));
    const double kd = static_cast<double>(k);
    const cplx bcoef = -2.0 * cplx(-s.H, kd);
    const double ak = -(kd - 1);
    const cplx m = k == 1 ? bcoef : bcoef - ak * c_prev;
    const cplx inv_m = reciprocal(m);
    c_prev = (kd + 1) * inv_m;
    cp[k] = c_prev;
    const cplx dk = -2.0 * (wb * eb - wa * ea);
    ea *= a.e;
    eb *= b.e;
    d_prev = (k == 1 ? dk : dk - ak * d_prev) * inv_m;
    dp[k] = d_prev;
    if (k < n) continue;
    sensitivity2 *= norm2(c_prev);
    bool stop = false;
    for (int l = 0; l < detail::kOlverLevels && !stop; ++l) {
      if (crossed[l] || !(sensitivity2 < detail::kOlverLevelSensitivity2[l] || k >= k_limit)) continue;
      crossed[l] = true;
      stop = level_boundary(l, s.H, k, a, b, wa, wb, fb, next);
    }
    if (stop) break;
  }
  for (std::size_t j = k; j >= 1; --j) {
    const cplx y = dp[j] - cp[j] * next;
    if (j <= n) out[j] = y;
    next = y;
  }
  return MomentRoute::olver;
}

}  // namespace

RoutePlan plan_route(const SegmentEnds& s, std::size_t n, double far_tail_depth) {
  // The tests of moments_impl in its order (the far tail's piece-length test is assumed to
  // pass: it fails only for orders above ~1/Δθ of a piece, where Olver's route then runs).
  RoutePlan p;
  if (!(s.dv > 0)) {
    p.route = MomentRoute::short_interval;
    return p;
  }
  if (s.H == 0) return p;
  if (std::isfinite(s.dv)) {
    const double beta = 0.5 * (static_cast<double>(n) * s.dtheta + s.H * s.dv);
    if (beta <= 2 && s.dv <= 0.1 * std::sqrt(1 + s.v_a * s.v_a)) {
      p.route = MomentRoute::short_interval;
      p.pieces = 1;
      return p;
    }
  }
  p.route = MomentRoute::forward;
  if (n == 0) return p;
  const double growth = homogeneous_growth(s.H, n, kForwardGrowthLimit);
  if (growth <= kForwardGrowthLimit && growth * std::max(1.0, s.H * s.v_a) <= kForwardLossLimit) return p;
  if (s.H < 1 && s.H * s.v_a > kForwardLossLimit) {
    p.route = MomentRoute::short_interval;
    p.pieces = std::ceil(0.5 * std::min(s.H * s.dv, far_tail_depth));
    return p;
  }
  p.route = MomentRoute::olver;
  const double root = std::sqrt(static_cast<double>(n)) + 10 / std::sqrt(s.H);
  p.olver_steps = root * root;
  return p;
}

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
