// The seed paper's closed form, eq. 22 with eq. 29-30, as printed (see paper.hpp).
//
// ---------------------------------------------------------------------------------------
// Setting (eq. 4-7, conventions §1-2). With u = (t - x_h)/h and v = u + sqrt(1 + u²),
//   dt/d² = du/(h(1+u²)),  du/(1+u²) = 2 dv/(v²+1),  t + d = x_h + h·v,
// so the reduced integral of method.hpp is
//   A(t0, t1) = e^{-σt t0} · (2/h) e^{σt (t0 - x_h)} ∫_{v_a}^{v_b} e^{-Hv}/(v²+1) Φ_c D_c dv,
// where e^{σt(t0 - x_h)} is the paper's prefactor e^{κt(x_a - x_h)} (eq. 6: extinction from
// the segment start x_a = t0) and e^{-σt t0} converts it to extinction from the eye.
// The cosines (eq. 6): with sin θ = (v²-1)/(v²+1), cos θ = 2v/(v²+1) (θ = atan u),
//   μ = -sin θ = -(v²-1)/(v²+1),   ς = d_el sin θ + d_c cos θ = (d_el(v²-1) + 2 d_c v)/(v²+1).
//
// Eq. 16-17: μ^p = (1-v²)^p/(v²+1)^p, so d_Φ(p, 2r) = (-1)^r C(p, r), zero for odd k.
// Eq. 18-19: (d_el(v²-1) + 2 d_c v)^q = Σ_l C(q,l)(2d_c v)^l d_el^{q-l} Σ_r C(q-l,r) v^{2r}(-1)^{q-l-r};
//   collecting v^k (k = l + 2r) gives eq. 19, l ≡ k (mod 2), l ≤ q - |q - k|.
// Eq. 20-21 (garbled in the text): the product of eq. 16 and eq. 18 is a double sum over
//   (p, q) with denominator (v²+1)^{p+q}; grouping by n = p + q,
//     c(n) = 1,   d(n, k) = Σ_{p+q=n} c_Φ(p) c_I(q) Σ_{k1+k2=k} d_Φ(p, k1) d_I(q, k2),
//   i.e. the convolution of the two coefficient sequences, N = N_Φ + N_I - 1 (eq. 20).
// Eq. 22: A = e^{-σt t0}(2/h) e^{σt(t0-x_h)} Σ_n c(n) Σ_{k=0}^{2n} d(n,k) [F_{n+1,k}]_{v_a}^{v_b}
//   with F_{m,n}(v) the antiderivative of e^{av} v^n/(v²+1)^m, a = -H.
//
// Eq. 23-29, re-derived (lines 2-3 of eq. 29 are garbled in the text). Partial fractions
// (eq. 23-26, expanded at v = i with w = v - i and (w + 2i)^{-m} by the binomial series):
//   1/(v²+1)^m = Σ_{l=0}^{m-1} (-1)^l C(m-1+l, m-1) [ (2i)^{-(m+l)} (v-i)^{-(m-l)} + conj ],
// so for real v the integrand is 2 Re of the (v - i) half. Eq. 27: with v^n = Σ_k C(n,k)
// i^{n-k} w^k and e^{av} = e^{ia} e^{aw}, each pole order p = m - l gives
//   ∫ e^{aw} w^{k-p} dw:  k < p  ->  the second known integral (after eq. 28) with q = p - k,
//                         k ≥ p  ->  the first known integral with s = k - p.
// The prefactor 2 (-1)^l (2i)^{-(m+l)} i^{n-k} = 2^{1-m-l} i^{n-k-m+l}. Taking real parts
// (E of eq. 30 is Re(e^{ia} i^{-j} Ei(av - ia)) = Re(i^j e^{-ia} Ei(av + ia))):
//
//   F_{m,n}(v) = 2^{1-m} Σ_{l=0}^{m-1} 2^{-l} C(m-1+l, m-1) { L1 + L2 + L3 },
//   L1 = Σ_{k=0}^{min(m-1-l, n)} C(n,k) a^{q}/q! · E(a, v, m-n-l+k),                q = m-1-l-k
//   L2 = -Σ_{k=0}^{min(m-1-l, n)} C(n,k) e^{av} Σ_{j=1}^{q} (j-1)!/q! · a^{q-j}/(v²+1)^j
//          Σ_{i ≤ j, i ≡ m-n-l+k-j (mod 2)} (-1)^{(m-n-l+k-j+i)/2} C(j,i) v^i,
//   L3 = (e^{av}/a) Σ_{k=0}^{n-m+l} C(n,k) Σ_{j=0}^{s} s!/j! · (-a)^{-(s-j)}
//          Σ_{i ≤ j, i ≡ k-m+l-j (mod 2)} (-1)^{(k-m+l-j+i)/2} C(j,i) v^i,            s = n-m+l-k
// L1 and L2 are the printed first and second lines of eq. 29 (the terms 1/(v - i)^j of the
// second known integral become (v + i)^j/(v²+1)^j, whose real part against i^{-(m-n-l+k)}
// is the inner sum over i). L3 is the third line: the k of the text is n minus the k of
// eq. 27 (C(n,k) is symmetric), and (v - i)^j against i^{k-m+l} gives its inner sum.
// Verification: a 50-digit mpmath transcription of L1-L3 matches mpmath quadrature to 5e-22
// for m ≤ 6, n ≤ 2m+2, a ∈ {-0.05, -0.5, -3}; this double code matches long-double
// Gauss-Legendre to 4e-11 for m ≤ 3, n ≤ 2m-2, a ∈ [-3, -0.05] (tests/airlight/test_paper.cpp).
// The sign (-1)^{p/2} stands for Re(i^p), p even. L3 is the polynomial part of the partial
// fraction expansion of v^n/(v²+1)^m: it vanishes identically when n < 2m, which covers
// every integral of eq. 22 (n = k ≤ 2(m-1)); it explains the paper's empirical remark in §4
// that this line always sums to zero for the air-light integral (confirmed at 50 digits). As
// printed it is still evaluated here, and in double it returns rounding noise of size
// ~e^{av}·s!/|a|^{s+1}, which dominates the error at small H (PaperMethod(true) drops it).
//
// Eq. 30: E(a,v,j) = (-1)^{⌊j/2⌋} i_{1-(j mod 2)}(a,v) with
//   i_0 = sin a Re Ei(av+ia) - cos a Im Ei(av+ia),  i_1 = cos a Re Ei(av+ia) + sin a Im Ei(av+ia),
// evaluated once per end point (as the paper's §4 advises).
// At v = +∞ (t1 = ∞, a < 0): e^{av}·poly → 0 and Ei(av + ia) → -iπ (Im(av + ia) = a < 0),
// so only L1 survives, with i_0 = π cos a, i_1 = -π sin a.
// ---------------------------------------------------------------------------------------
#include "haze/methods/paper.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "haze/airlight/expint.hpp"

namespace haze::methods {

using namespace haze::airlight;  // the integrand's types and special functions
namespace {

constexpr int k_max_factorial = 170;

const std::array<double, k_max_factorial + 1>& factorials() {
  static const std::array<double, k_max_factorial + 1> table = [] {
    std::array<double, k_max_factorial + 1> f{};
    f[0] = 1.0;
    for (int i = 1; i <= k_max_factorial; ++i) f[i] = f[i - 1] * i;
    return f;
  }();
  return table;
}

double factorial(int n) { return n < 0 ? 0.0 : factorials()[std::min(n, k_max_factorial)]; }

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  // Multiplicative form, exact in double for the sizes used here (n ≤ ~120).
  double r = 1.0;
  k = std::min(k, n - k);
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// Re(i^p) for even p: (-1)^{p/2}; 0 for odd p.
double re_i_power(int p) {
  if (p % 2 != 0) return 0.0;
  return ((p / 2) % 2 == 0) ? 1.0 : -1.0;
}

// Everything eq. 29 needs at one end point v.
struct EndPoint {
  double a = 0;
  double v = 0;
  double i0 = 0, i1 = 0;  // eq. 30
  double eav = 0;         // e^{av}
  bool infinite = false;  // v = +∞: only L1
};

EndPoint end_point(double a, double v) {
  EndPoint p;
  p.a = a;
  p.v = v;
  if (std::isinf(v)) {
    p.infinite = true;
    p.i0 = std::numbers::pi * std::cos(a);
    p.i1 = -std::numbers::pi * std::sin(a);
    return p;
  }
  const complex ei = expint_ei(complex(a * v, a));
  p.i0 = std::sin(a) * ei.real() - std::cos(a) * ei.imag();
  p.i1 = std::cos(a) * ei.real() + std::sin(a) * ei.imag();
  p.eav = std::exp(a * v);
  return p;
}

// Σ_{i=0}^{j} Re(i^{base+i}) C(j,i) v^i, i.e. the printed Σ_{i ≡ base (mod 2)} (-1)^{(base+i)/2}
// C(j,i) v^i: the inner sums of eq. 29's lines 2 and 3 with base = m-n-l+k-j and k-m+l-j.
double inner_sum(int base, int j, double v) {
  double sum = 0.0;
  double vi = 1.0;
  for (int i = 0; i <= j; ++i, vi *= v) {
    const double s = re_i_power(base + i);
    if (s != 0.0) sum += s * binomial(j, i) * vi;
  }
  return sum;
}

double antiderivative(const EndPoint& p, int m, int n, bool skip_line3 = false) {
  const double a = p.a;
  const double v = p.v;
  double total = 0.0;
  for (int l = 0; l <= m - 1; ++l) {
    double line1 = 0.0, line2 = 0.0, line3 = 0.0;
    for (int k = 0; k <= std::min(m - 1 - l, n); ++k) {
      const int q = m - 1 - l - k;
      const int j_e = m - n - l + k;
      line1 += binomial(n, k) * std::pow(a, q) / factorial(q) * paper_e_function(p.i0, p.i1, j_e);
      if (p.infinite) continue;
      double s2 = 0.0;
      for (int j = 1; j <= q; ++j) {
        // Σ_i (-1)^{(j_e - j + i)/2} C(j,i) v^i over i ≡ j_e - j (mod 2) = Σ_i Re(i^{j_e-j+i}).
        s2 += factorial(j - 1) / factorial(q) * std::pow(a, q - j) / std::pow(v * v + 1.0, j) *
              inner_sum(j_e - j, j, v);
      }
      line2 -= binomial(n, k) * p.eav * s2;
    }
    if (!p.infinite && !skip_line3) {
      for (int k = 0; k <= n - m + l; ++k) {
        const int s = n - m + l - k;
        double s3 = 0.0;
        for (int j = 0; j <= s; ++j) {
          s3 += factorial(s) / factorial(j) / std::pow(-a, s - j) * inner_sum(k - m + l - j, j, v);
        }
        line3 += binomial(n, k) * s3;
      }
      line3 *= p.eav / a;
    }
    total += binomial(m - 1 + l, m - 1) / std::ldexp(1.0, l) * (line1 + line2 + line3);
  }
  return total / std::ldexp(1.0, m - 1);
}

}  // namespace

double paper_e_function(double i0, double i1, int j) {
  const int half = j >= 0 ? j / 2 : -((-j + 1) / 2);  // ⌊j/2⌋
  const int odd = ((j % 2) + 2) % 2;                  // j mod 2 in {0, 1}
  const double sign = (half % 2 == 0) ? 1.0 : -1.0;
  return sign * (odd ? i0 : i1);
}

double paper_antiderivative(double a, double v, int m, int n) {
  return antiderivative(end_point(a, v), m, n);
}

double paper_antiderivative_without_line3(double a, double v, int m, int n) {
  return antiderivative(end_point(a, v), m, n, true);
}

double paper_antiderivative_at_infinity(double a, int m, int n) {
  return antiderivative(end_point(a, std::numeric_limits<double>::infinity()), m, n);
}

void PaperMethod::prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
                          const CosinePolynomial& distribution) {
  m_geometry = geometry;
  const std::vector<double> c_phi = phase.power();         // eq. 9 / 13
  const std::vector<double> c_i = distribution.power();    // eq. 10
  const int n_phi = static_cast<int>(c_phi.size());        // N_Φ
  const int n_i = static_cast<int>(c_i.size());            // N_I
  m_order = n_phi + n_i - 2;
  const int width = 2 * m_order + 1;
  m_d.assign(static_cast<std::size_t>((m_order + 1) * width), 0.0);
  const double d_el = geometry.d_el;
  const double d_c = geometry.d_c;
  // d_I(q, k), eq. 19, for q < N_I.
  std::vector<std::vector<double>> d_light(n_i);
  for (int q = 0; q < n_i; ++q) {
    d_light[q].assign(2 * q + 1, 0.0);
    for (int k = 0; k <= 2 * q; ++k) {
      double sum = 0.0;
      for (int l = k % 2; l <= q - std::abs(q - k); l += 2) {
        const int e = q - (k + l) / 2;
        sum += ((e % 2 == 0) ? 1.0 : -1.0) * std::pow(2.0 * d_c, l) * std::pow(d_el, q - l) *
               binomial(q, l) * binomial(q - l, (k - l) / 2);
      }
      d_light[q][k] = sum;
    }
  }
  // d(n, k), eq. 21 (convolution), with c(n) = 1.
  for (int p = 0; p < n_phi; ++p) {
    for (int q = 0; q < n_i; ++q) {
      const double c = c_phi[p] * c_i[q];
      if (c == 0.0) continue;
      const int n = p + q;
      for (int r = 0; r <= p; ++r) {  // d_Φ(p, 2r) = (-1)^r C(p, r), eq. 17
        const double dphi = ((r % 2 == 0) ? 1.0 : -1.0) * binomial(p, r);
        for (int k2 = 0; k2 <= 2 * q; ++k2) {
          m_d[static_cast<std::size_t>(n * width + 2 * r + k2)] += c * dphi * d_light[q][k2];
        }
      }
    }
  }
}

double PaperMethod::evaluate(double sigma_t, double t0, double t1) {
  if (!(t1 > t0)) return 0.0;
  const double h = m_geometry.h;
  const double a = -sigma_t * h;  // a = -H
  // Eq. 5 and 7, as printed.
  const double ua = (t0 - m_geometry.x_h) / h;
  const double va = ua + std::sqrt(1.0 + ua * ua);
  const EndPoint pa = end_point(a, va);
  EndPoint pb;
  if (std::isinf(t1)) {
    pb = end_point(a, t1);
  } else {
    const double ub = (t1 - m_geometry.x_h) / h;
    pb = end_point(a, ub + std::sqrt(1.0 + ub * ub));
  }
  const int width = 2 * m_order + 1;
  double sum = 0.0;
  for (int n = 0; n <= m_order; ++n) {
    for (int k = 0; k <= 2 * n; ++k) {
      const double d = m_d[static_cast<std::size_t>(n * width + k)];
      if (d == 0.0) continue;
      sum += d * (antiderivative(pb, n + 1, k, m_skip_line3) - antiderivative(pa, n + 1, k, m_skip_line3));
    }
  }
  // Eq. 22's prefactor (κs taken out), extinction converted to start at the eye.
  const double value =
      std::exp(-sigma_t * t0) * (2.0 / h) * std::exp(sigma_t * (t0 - m_geometry.x_h)) * sum;
  if (!std::isfinite(value)) {
    ++m_non_finite;
    return 0.0;
  }
  // Where the formula has lost every digit its value can be astronomically large (1e270 was
  // seen); a caller multiplying by σs·I or summing pixels would overflow to Inf. Such values
  // are clamped to ±1e200 and counted with the non-finite ones: charting still shows them as
  // failures, and nothing downstream becomes Inf.
  if (std::abs(value) > kPaperValueLimit) {
    ++m_non_finite;
    return std::copysign(kPaperValueLimit, value);
  }
  return value;
}

std::unique_ptr<SegmentMethod> make_paper_method() { return std::make_unique<PaperMethod>(); }

}  // namespace haze::methods
