// Exponential integrals E_1, E_n (scaled) and Ei in double precision.
//
// Notation: S_n(z) = e^z E_n(z), E_n(z) = ∫_1^∞ e^{-zt} t^{-n} dt (DLMF 8.19.1, 6.2.1),
// Ei(z) = γ + log z + Σ_{k≥1} z^k/(k·k!) (DLMF 6.6.1 continued to complex z with the
// principal log; cut along the negative real axis).
//
// expint_e1_scaled(z), Re z ≥ 0, z ≠ 0
//   Within 1e-100 ≤ |z| ≤ 1e100 each region below runs operation for operation as the
//   batched kernels (expint_batch-inl.h) run it: their exp, log, atan, sin and cos
//   (Highway's, on one lane; expint_detail.hpp), |z|² and 1/w written out, 1/k multiplied, the
//   series' stopping test after every second term, the Taylor node rounded half to even and
//   each argument's own term count, so that the scalar and batched closed forms give the same
//   bits.
//   |z| < 1, or |z| + Re z < 1.8 (near the negative imaginary axis, where the fraction is
//             slowest): e^z · (power series of E_1, DLMF 6.6.2). The series' terms sum in magnitude to
//             about e^{|z|}/|z| against |E_1| ≈ e^{-Re z}/|z|: the cancellation e^{|z|+Re z}
//             costs 4 ulp at |z| = 1 and grows past the continued fraction's error beyond
//             |z| ≈ 1.3 (measured: 20 ulp at 1.4, 150 ulp at 3, 7e3 at 5.5).
//   1 ≤ |z| ≤ 5.8 (outside the series band): Taylor series about the nearest node of a
//             grid of spacing 1/4, from S' = S - 1/z (e1_scaled_taylor); up to 25 terms
//             (fewer where ρ = |z - z0|/|z0| < 0.2 lets ρ^n fall below 1e-17), ≤ 3 ulp added
//             to the node values.
//   |z| > 5.8: the J-fraction 1/(z+1 - 1/(z+3 - 4/(z+5 - ...))) (DLMF 8.19.17 contracted),
//             evaluated once from the tail with an a-priori term count (e1_cf_terms: a bound
//             on the modified-Lentz counts measured over the half plane, 10% to spare),
//             1/t as conj(t)/|t|² inside and Smith's reciprocal for the last step. Lentz's running product alone reached 45 ulp near
//             z = ±1.15i (~150 terms); the tail evaluation keeps ≤ 6.4 ulp. Terms: 223 at
//             |z| = 1, 36 at |z| = 10, 16 for |z| ≥ 64. |z| up to 1e300
//             needs no special case (the fraction is 1/(z + O(1))). Measured (callgrind, 40960 arguments
//             z = H(v - i) spread as in renders, grid set-up included): 1400 instructions
//             per call against 7500 for counting the fraction's terms by Lentz first and
//             dividing with libgcc's __divdc3 everywhere beyond |z| = 1.
//   Tiny |z| (1e-300): the series is -γ - log z to rounding. z = 0 (outside the domain,
//   E_1 diverges) returns DBL_MAX.
//
// expint_en_scaled(z, S_1..S_N), Re z ≥ 0
//   The recurrence S_{n+1} = (1 - z S_n)/n has the homogeneous solution (-z)^{n-1}/(n-1)!,
//   so an error is multiplied by |z|/n per forward step and by n/|z| per backward step:
//   forward is stable for n ≥ |z|, backward for n ≤ |z|. Hence a pivot m = clamp(⌊|z|⌋, 1, N):
//   S_m directly (series-based S_1 if m = 1, else the continued fraction above for E_m:
//   a_i = -i(m-1+i), b_i = z+m+2i), backward to n = 1 and forward to n = N. No step
//   cancels more than a factor 2 (|z S_n| ≤ |1 - z S_n| for n ≥ |z| and vice versa).
//   E_n(0) = 1/(n-1), n ≥ 2, is returned for z = 0 (S_1 as DBL_MAX).
//
// expint_ei(z), any z (z = 0 gives -DBL_MAX)
//   Re z ≤ 0:               Ei(z) = -e^z S_1(-z) + iπ·sgn(Im z), with S_1 above (Re(-z) ≥ 0).
//                           sgn uses the sign bit, so on the cut Ei(x ± i0) = Ei(x) ± iπ
//                           (x < 0), the convention of expint.hpp; std::log agrees.
//   Re z > 0, |z| ≥ 50:     asymptotic e^z/z Σ k!/z^k + iπ·sgn(Im z) (0 on the real axis).
//   Re z > 0, |z| < 1 or |z| - Re z < 1 (a parabola about the positive real axis):
//                           power series; its cancellation is e^{|z| - Re z} < e.
//   Re z > 0 elsewhere:     -e^z S_1(-z) + iπ·sgn(Im z) with the continued fraction for S_1
//                           at Re(-z) < 0, which converges there because -z stays away from
//                           the cut (|w| + Re w ≥ 1 for w = -z).
//   Overflow: |Ei| exceeds DBL_MAX for Re z ≳ 716; components are then clamped to ±DBL_MAX.
//   Where Ei is near a zero (x ≈ 0.3725) only absolute accuracy holds.
//
// ACCURACY (relative error |f - f_mpmath|/|f_mpmath|, IEEE double, x86-64, tables from
// tests/airlight/expint_reference/make_expint_reference.py, 30-digit mpmath references
// each confirmed by a second formula; ulp = 2^-52):
//   function   domain (grid)                                    points  max       rms
//   S_1        |z| < 1, Re z ≥ 0 (log |z| 1e-10..1e5 × 25 args,  1875   1.1e-15   2.1e-16
//              dense 0.25..4)                                             (5.0 ulp)
//   S_1        1 ≤ |z| < 10                                      1776   2.0e-15   2.1e-16
//   S_1        10 ≤ |z| ≤ 1e5                                     874   2.9e-16   9.9e-17
//   S_1        Re z = 0 exactly, 1e-10 ≤ |z| ≤ 1e5                362   1.1e-15   1.9e-16
//   (S_1 with the kernels' elementary functions, ≤ 1-4 ulp against libm's ≤ 1: 1.4e-15 at
//   1 ≤ |z| < 10 before.)
//   S_n        n ≤ 200, |z| < 1 (22 radii × 5 args × 26 n)        780   3.0e-16   6.5e-17
//   S_n        1 ≤ |z| < 10                                       650   1.4e-15   2.2e-16
//   S_n        10 ≤ |z| < 1000                                   1040   3.1e-16   9.4e-17
//   S_n        1000 ≤ |z| ≤ 1e5                                   390   2.2e-16   8.1e-17
//   Ei         |z| < 1, whole plane (log |z| 1e-10..1e5 × 48 args) 2839  9.3e-16   1.4e-16
//   Ei         1 ≤ |z| < 50                                      3921   1.2e-15   1.6e-16
//   Ei         |z| ≥ 50 (Re z ≤ 700)                             1091   6.8e-16   1.5e-16
//   Ei         Re z < 0, incl. the paper's -H(v ± i)             4016   5.0e-16   1.1e-16
//   Ei         negative real axis, Im z = ±0                      324   3.3e-16   7.1e-17
//   (Ei points with |Ei| < 1e-3, next to its real zero, are excluded.) Tests assert 1e-14.
#include "haze/airlight/expint.hpp"

#include "expint_detail.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace haze::airlight {
namespace {

constexpr double k_euler = 0.57721566490153286060651209008240243;
constexpr double k_pi = std::numbers::pi;
constexpr double k_eps = std::numeric_limits<double>::epsilon();

// S_1 is summed as a power series for |z| < k_e1_series_radius and for |z| + Re z below
// k_e1_series_band (see expint_e1_scaled).
constexpr double k_e1_series_radius = 1.0;
constexpr double k_e1_series_band = 1.8;
// Ei for Re z > 0: asymptotic series for |z| ≥ 50, power series for |z| < 1 or in the band
// |z| - Re z < 1 about the positive real axis, continued fraction for S_1(-z) elsewhere.
constexpr double k_ei_asymptotic_radius = 50.0;
constexpr double k_ei_series_band = 1.0;

// E_1(z) = -γ - log z - Σ_{k≥1} (-z)^k/(k·k!) (DLMF 6.6.2), summed until the next term is
// below half an ulp of the running result. Valid for any z ≠ 0 off the cut; used for |z| ≤ 1-2.
complex e1_series(complex z) {
  const complex head = -k_euler - std::log(z);
  complex term = 1.0;
  complex sum = 0.0;
  for (int k = 1; k < 500; ++k) {
    term *= -z / static_cast<double>(k);
    const complex add = term / static_cast<double>(k);
    sum += add;
    if (std::norm(add) <= 0.25 * k_eps * k_eps * std::norm(head - sum)) break;
  }
  return head - sum;
}

using detail::cmul;
using detail::norm2;
using detail::recip_plain;

// e^z E_1(z) through the power series, as expint_batch-inl.h's E1Series (the kernels'
// elementary functions, 1/k multiplied, the stopping test after every second term).
complex e1_series_scaled(complex z) {
  const double r = std::sqrt(norm2(z));
  const double arg = std::copysign(detail::lane_atan2_first_quadrant(std::abs(z.imag()), z.real()), z.imag());
  const complex head(-k_euler - detail::lane_log(r), -arg);
  const complex mz(-z.real(), -z.imag());
  complex term = 1.0, sum = 0.0;
  for (int k = 1; k < 500; k += 2) {
    const double inv_k = 1.0 / k, inv_k1 = 1.0 / (k + 1);
    term = cmul(term, complex(mz.real() * inv_k, mz.imag() * inv_k));
    sum += complex(term.real() * inv_k, term.imag() * inv_k);
    term = cmul(term, complex(mz.real() * inv_k1, mz.imag() * inv_k1));
    const complex add(term.real() * inv_k1, term.imag() * inv_k1);
    sum += add;
    if (norm2(add) <= 0.25 * k_eps * k_eps * norm2(head - sum)) break;
  }
  const complex e1 = head - sum;
  const double ex = detail::lane_exp(z.real());
  return cmul(complex(ex * detail::lane_cos(z.imag()), ex * detail::lane_sin(z.imag())), e1);
}

inline complex reciprocal(complex w) {
  const double x = w.real(), y = w.imag();
  if (std::abs(x) >= std::abs(y)) {
    const double r = y / x, d = 1.0 / (x + y * r);
    return {d, -r * d};
  }
  const double r = x / y, d = 1.0 / (x * r + y);
  return {r * d, -d};
}

// Terms of the J-fraction for S_1 needed at z (|z| ≥ 1, Re z ≥ 0), a priori: the largest
// modified-Lentz count over arg z ∈ [-π/2, π/2] at |z|² = 2^j, measured for j = 0..30
// (201 at |z| = 1, 126 at 2, 59 at 4, 32 at 8, 18 at 16, ≤ 13 beyond 32, ≤ 10 beyond 64).
// The counts decrease with |z|, so the entry of the grid point below |z| bounds it; 10% and
// 2 terms more are taken. The K-th approximant, evaluated from the tail, is then converged to
// rounding: one backward pass replaces Lentz's forward pass plus the re-evaluation.
inline int e1_cf_terms(complex z) {
  static constexpr int counts[31] = {201, 141, 126, 80, 59, 41, 32, 25, 18, 14, 12, 13, 9, 10, 10, 8,
                                     8,   7,   9,   8,  7,  7,  9,  6,  8,  6,  7,  7,  7, 6,  5};
  int e;
  std::frexp(std::norm(z), &e);  // |z|² ∈ [2^{e-1}, 2^e)
  const int j = std::clamp(e - 1, 0, 30);
  return (j >= 12 ? 14 : counts[j] + counts[j] / 10) + 2;
}

complex e1_scaled_cf(complex z) {
  const int terms = e1_cf_terms(z);
  complex t = z + static_cast<double>(1 + 2 * terms);
  for (int i = terms; i >= 1; --i) {
    const double a = -static_cast<double>(i) * static_cast<double>(i);
    t = z + static_cast<double>(2 * i - 1) + a * reciprocal(t);
  }
  return reciprocal(t);
}

// The same fraction as expint_batch-inl.h's E1Fraction (1/t as conj(t)/|t|² within the
// fraction, for 5.8 < |z| ≤ 1e100; Smith's reciprocal for the last step, whose rounding is not
// damped).
complex e1_scaled_cf_plain(complex z) {
  const int terms = e1_cf_terms(z);
  complex t(z.real() + static_cast<double>(1 + 2 * terms), z.imag());
  for (int i = terms; i >= 1; --i) {
    const double a = -static_cast<double>(i) * static_cast<double>(i);
    const complex r = recip_plain(t);
    t = complex((z.real() + static_cast<double>(2 * i - 1)) + a * r.real(), z.imag() + a * r.imag());
  }
  return reciprocal(t);
}

int en_cf_terms(int n, complex z) {
  constexpr double tiny = 1e-300;
  complex c = z + static_cast<double>(n);
  if (c == 0.0) c = tiny;
  complex d = 0.0;
  int i = 1;
  for (; i < 5000; ++i) {
    const double a = -static_cast<double>(i) * static_cast<double>(n - 1 + i);
    const complex b = z + static_cast<double>(n + 2 * i);
    d = b + a * d;
    if (d == 0.0) d = tiny;
    c = b + a / c;
    if (c == 0.0) c = tiny;
    d = 1.0 / d;
    if (std::abs(c * d - 1.0) <= k_eps) break;
  }
  return i;
}

complex en_scaled_cf(int n, complex z) {
  const int terms = en_cf_terms(n, z) + 2;
  complex t = z + static_cast<double>(n + 2 * terms);
  for (int i = terms; i >= 1; --i) {
    const double a = -static_cast<double>(i) * static_cast<double>(n - 1 + i);
    t = z + static_cast<double>(n + 2 * (i - 1)) + a / t;
  }
  return 1.0 / t;
}

// Ei(z) = γ + log z + Σ_{k≥1} z^k/(k·k!) (DLMF 6.6.1, principal log). For Re z > 0 the
// terms' magnitudes sum to about e^{|z|}/|z| against |Ei| ≈ e^{Re z}/|z|: the loss is
// e^{|z| - Re z}, small in the band |z| - Re z < 1 around the positive real axis.
complex ei_series(complex z) {
  const complex head = k_euler + std::log(z);
  complex term = 1.0;
  complex sum = 0.0;
  for (int k = 1; k < 1000; ++k) {
    term *= z / static_cast<double>(k);
    const complex add = term / static_cast<double>(k);
    sum += add;
    if (std::abs(add) <= 0.5 * k_eps * std::abs(head + sum)) break;
  }
  return head + sum;
}

// Ei(z) ~ e^z/z Σ_{k≥0} k!/z^k + iπ·sign(Im z)  (DLMF 6.12.1 with Ei = -E_1(-z) ± iπ),
// for |z| ≥ 50 and Re z > 0. The series is divergent: summed until a term is below half an
// ulp (k ≈ 20 at |z| = 50; the smallest term, at k ≈ |z|, is e^{-50}). The constant iπ·sign
// is exact away from the positive real axis; within its Stokes layer (|arg z| ≲ |z|^{-1/2})
// the true constant moves smoothly from -iπ to iπ, but there |e^z/z| > e^{40} and the
// difference is below 1e-17 relative. On the real axis the constant is 0 (Ei(x) is real).
complex ei_asymptotic(complex z) {
  complex term = 1.0;
  complex sum = 1.0;
  for (int k = 1; k < 200; ++k) {
    term *= static_cast<double>(k) / z;
    sum += term;
    if (std::abs(term) <= 0.5 * k_eps * std::abs(sum)) break;
  }
  const double s = z.imag() == 0.0 ? 0.0 : (std::signbit(z.imag()) ? -1.0 : 1.0);
  // e^z/z; past Re z = 700 as exp(z - log z) (finite up to Re z ≈ 709.78 + log|z|, but
  // rounding z - log z costs |z|·ε relative, so not used below).
  const complex lead = z.real() < 700.0 ? std::exp(z) / z : std::exp(z - std::log(z));
  return lead * sum + complex(0.0, s * k_pi);
}

// Ei overflows double for Re z ≳ 716; such components are returned as ±DBL_MAX.
double clamp_finite(double x) {
  if (std::isnan(x)) return 0.0;
  if (std::isinf(x)) return std::copysign(std::numeric_limits<double>::max(), x);
  return x;
}

// Taylor expansion of S_1 about the nodes of a grid, for 1 ≤ |z| ≤ 6 where the fraction
// needs 40-200 terms. S = e^z E_1 satisfies S' = S - 1/z, so the Taylor coefficients about z0,
// a_n = S^{(n)}(z0)/n!, obey a_0 = S(z0), a_n = (a_{n-1} + (-1/z0)^n)/n. The nodes are the
// points of spacing 1/4 in the half plane (|z - z0| ≤ √2/8 ≈ 0.177, |z0| ≥ 0.82), and the
// series converges like (|z - z0|/|z0|)^n ≤ 0.22^n: 25 terms reach rounding. S(z0) at the
// nodes comes from the fraction once, on first use (1225 values, about a millisecond).
struct E1TaylorGrid {
  static constexpr double step = 0.25;
  static constexpr int nx = 25, ny = 49;  // Re z0 ∈ [0, 6], Im z0 ∈ [-6, 6]
  complex value[nx][ny];
  E1TaylorGrid() {
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const complex z0(i * step, (j - (ny - 1) / 2) * step);
        // Nodes nearest to |z| ≥ 1 have |z0| ≥ 0.82; those below 1 take the series.
        const double r2 = std::norm(z0);
        value[i][j] = r2 < 0.25 ? complex(0) : r2 < 1 ? std::exp(z0) * e1_series(z0) : e1_scaled_cf(z0);
      }
  }
};

const E1TaylorGrid& e1_taylor_grid() {
  static const E1TaylorGrid grid;
  return grid;
}

// The node nearest to z (rounded half to even, as the kernels' Round) and the term count of
// its own ρ (detail::e1_taylor_term_count), as expint_batch-inl.h's E1Taylor.
complex e1_scaled_taylor(complex z) {
  const auto& g = e1_taylor_grid();
  const int half = (E1TaylorGrid::ny - 1) / 2;
  const double fi = std::clamp(std::nearbyint(z.real() * (1 / E1TaylorGrid::step)), 0.0, E1TaylorGrid::nx - 1.0);
  const double fj = std::clamp(std::nearbyint(z.imag() * (1 / E1TaylorGrid::step)), -1.0 * half, 1.0 * half);
  const complex z0(fi * E1TaylorGrid::step, fj * E1TaylorGrid::step);
  const complex delta(z.real() - z0.real(), z.imag() - z0.imag());
  const complex inv = reciprocal(z0);
  const complex w(-inv.real(), -inv.imag());
  const int terms = detail::e1_taylor_term_count(std::sqrt(norm2(delta) * norm2(inv)));
  complex a = g.value[static_cast<int>(fi)][static_cast<int>(fj) + half], p = 1.0, dn = 1.0, sum = a;
  for (int n = 1; n <= terms; ++n) {
    p = cmul(p, w);
    const double inv_n = 1.0 / n;
    a = complex((a.real() + p.real()) * inv_n, (a.imag() + p.imag()) * inv_n);
    dn = cmul(dn, delta);
    sum += cmul(a, dn);
  }
  return sum;
}

}  // namespace

namespace detail {
static_assert(E1TaylorGrid::step == e1_taylor_step && E1TaylorGrid::nx == e1_taylor_nx &&
              E1TaylorGrid::ny == e1_taylor_ny && k_e1_series_radius == e1_series_radius &&
              k_e1_series_band == e1_series_band);
const complex* e1_taylor_node_values() { return &e1_taylor_grid().value[0][0]; }
int e1_cf_term_count(complex z) { return e1_cf_terms(z); }
}  // namespace detail

complex expint_e1_scaled(complex z) {
  if (z == 0.0) return std::numeric_limits<double>::max();
  // The series' cancellation is e^{|z| + Re z}: the region |z| + Re z < k_e1_series_band
  // (a parabola opening toward the negative imaginary and real axes) keeps it below e^band,
  // and takes from the fraction the points near the imaginary axis where it is slowest.
  // Within 1e-100 ≤ |z| ≤ 1e100 (the batched kernels' domain) every region is evaluated
  // operation for operation as there; outside it with libm and Smith's reciprocal.
  const double r = std::sqrt(norm2(z));
  if (r >= 1e-100 && r <= 1e100) {
    if (r < k_e1_series_radius || r + z.real() < k_e1_series_band) return e1_series_scaled(z);
    if (r <= detail::e1_taylor_radius) return e1_scaled_taylor(z);
    return e1_scaled_cf_plain(z);
  }
  if (std::abs(z) < k_e1_series_radius) return std::exp(z) * e1_series(z);
  return e1_scaled_cf(z);
}

void expint_en_scaled(complex z, std::span<complex> out) {
  const int count = static_cast<int>(out.size());
  if (count == 0) return;
  if (z == 0.0) {
    out[0] = std::numeric_limits<double>::max();
    for (int n = 2; n <= count; ++n) out[n - 1] = 1.0 / (n - 1);
    return;
  }
  // Pivot m ≈ |z|: backward below it, forward above it (both directions stable there).
  const double r = std::abs(z);
  const int m = r < 1.0 ? 1 : static_cast<int>(std::min<double>(std::floor(r), count));
  out[m - 1] = m == 1 ? expint_e1_scaled(z) : en_scaled_cf(m, z);
  for (int n = m - 1; n >= 1; --n) out[n - 1] = (1.0 - static_cast<double>(n) * out[n]) / z;
  for (int n = m; n < count; ++n) out[n] = (1.0 - z * out[n - 1]) / static_cast<double>(n);
}

complex expint_ei(complex z) {
  if (z == 0.0) return -std::numeric_limits<double>::max();
  const double r = std::abs(z);
  const double s = std::signbit(z.imag()) ? -1.0 : 1.0;
  complex value;
  if (z.real() <= 0.0) {
    value = -std::exp(z) * expint_e1_scaled(-z) + complex(0.0, s * k_pi);
  } else if (r >= k_ei_asymptotic_radius) {
    value = ei_asymptotic(z);
  } else if (r < 1.0 || r - z.real() < k_ei_series_band) {
    value = ei_series(z);
  } else {
    value = -std::exp(z) * en_scaled_cf(1, -z) + complex(0.0, s * k_pi);
  }
  return {clamp_finite(value.real()), clamp_finite(value.imag())};
}

}  // namespace haze::airlight
