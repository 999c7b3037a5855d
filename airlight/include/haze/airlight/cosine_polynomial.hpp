#pragma once
// Angular distributions as polynomials in a cosine (seed paper §3.2).
//
// A CosinePolynomial is a function f(x) on x ∈ [-1, 1] stored as a Legendre series
// f(x) = Σ_n c_n P_n(x). Legendre coefficients are the stable representation: they are
// bounded by the function itself, whereas the monomial coefficients of the same
// polynomial grow like 2^n (paper eq. 13 converts between the two).
//
// Two uses, with the conventions of docs/conventions.md §1:
//  - a phase function Φ(μ) in 1/sr, μ = ω_in·ω_out (μ = +1 forward); the stored series
//    already includes the 1/(4π): a phase given by the paper's a_n (eq. 11) is stored as
//    c_n = a_n / (4π);
//  - a light distribution D(ς), dimensionless, ς = cosine from the light's axis.
//
// Numerical code here never throws. The named constructors in `phase::` and
// `distribution::` throw std::invalid_argument where the header says so (a parameter
// outside the function's physical range); everything else documents its domain. All of it
// is thread-safe (the one shared table, of recurrence factors, is built on first use).
#include <span>
#include <string>
#include <vector>

namespace haze::airlight {

class CosinePolynomial {
 public:
  // The constant 1 (isotropic light distribution).
  CosinePolynomial();

  // f(x) = Σ c_n P_n(x). Trailing zero coefficients are trimmed (order() is the degree);
  // an empty span gives the zero polynomial (one coefficient, 0).
  static CosinePolynomial from_legendre(std::span<const double> c);
  // f(x) = Σ p_n x^n, the polynomial as is (no normalisation). Converted by Horner's
  // scheme in the Legendre basis, f ← x·f + p_n, where x·P_k = ((k+1) P_{k+1} + k P_{k-1})
  // /(2k+1) has positive weights summing to 1: the conversion never amplifies rounding, so
  // the Legendre coefficients are exact to a few ulps of Σ|p_n| at any order.
  static CosinePolynomial from_power(std::span<const double> p);

  // Polynomial degree (0 for a constant).
  int order() const { return static_cast<int>(m_legendre.size()) - 1; }
  // Legendre coefficients c_0..c_order.
  const std::vector<double>& legendre() const { return m_legendre; }
  // Monomial coefficients p_0..p_order (paper eq. 13, its factorial ratios formed by
  // recurrence). Each p_n is exact to a few ulps of the sum of the moduli of its eq. 13
  // terms, but the monomial form itself is ill-conditioned: Σ|p_n| grows like
  // (1+√2)^order · max|c_n|, and rounding the p_n to doubles already perturbs the
  // polynomial by ulp·Σ|p_n|. Measured round trip from_power(power()) for O(1)
  // coefficients, max error relative to max|c_n|: 4e-16 at order 8, 5e-13 at 16, 4e-10 at
  // 24, 1e-7 at 32, 0.5 at 48 (about 0.33 digits lost per order; nothing left near 48).
  // Domain: order ≤ 800 (finite there, |p_n| up to 1e303; the coefficients overflow to ±inf
  // or NaN by order 1000). Use the Legendre form for anything but low orders.
  std::vector<double> power() const;

  // f(x) by Clenshaw's recurrence for |x| < 1/2 and, for |x| ≥ 1/2, by Clenshaw's method on
  // the recurrence in difference form (Reinsch's modification; plain Clenshaw loses
  // order²/100 ulps at x = ±1). x outside [-1, 1] is clamped. Stable at any order: error a
  // few ulps of Σ|c_n| (measured ≤ 16 ulps up to order 2000, endpoints included).
  double operator()(double x) const;
  // max |f| on [-1, 1]. f is a trigonometric polynomial of degree order in θ = acos x, so on
  // a grid uniform in θ with spacing h (here 8·(order+1)+1 points) the best sample is within
  // (order·h)²/8 · max|f| of the maximum (Bernstein's inequality). Every sample local
  // maximum within twice that margin of the best one is refined by golden-section search in
  // θ over its two neighbouring grid intervals, evaluated as operator() does; the endpoints
  // are evaluated exactly. Error ≤ 1e-9 relative, in practice a few ulps (measured ≤ 12 ulps
  // of the stored polynomial's maximum up to order 1000); never above the true maximum by
  // more than rounding. Costs 0.15 ms at order 100, 9 ms at 1000.
  double max_abs() const;
  // min f on [-1, 1] (same method), with error ≤ 1e-9 · max|f|.
  double min_value() const;

  // 2π ∫_{-1}^{1} f(x) dx = 4π c_0: the integral over the sphere of a function of one cosine.
  double sphere_integral() const;
  // Asymmetry ∫ x f dω / ∫ f dω = c_1 / (3 c_0) (the g of a phase function). Domain
  // c_0 ≠ 0; returns 0 when c_0 = 0.
  double asymmetry() const;

  // The scalar multiple s·f (e.g. a distribution rescaled to max D = 1).
  CosinePolynomial operator*(double s) const;

 private:
  std::vector<double> m_legendre{1.0};
};

// Legendre coefficients of the product of the Legendre series a and b (size a.size() +
// b.size() - 1, not trimmed; empty if either is empty), by exact linearisation:
//  - up to ~4e6 terms (orders ~200 × 200), Adams–Neumann's formula, whose weights are
//    positive: each c_k is exact to a few ulps of Σ|terms| (of c_k itself when a and b have
//    positive coefficients, as HG, Mie-like phases and spot lights do); 1 ms at 100 × 100;
//  - above, sampling at the order(a) + order(b) + 1 Gauss–Legendre nodes (which integrate
//    the projections onto P_0..P_{order(a)+order(b)} exactly) and projecting: c_k exact to a
//    few ulps of max|a·b| times √k; 40 ms at 1000 × 1000.
std::vector<double> legendre_product(const std::vector<double>& a, const std::vector<double>& b);

// Named phase functions Φ(μ), normalised so that ∫ Φ dω = 1 (1/sr).
namespace phase {
CosinePolynomial isotropic();                    // 1/(4π)
// (1 + a1 μ)/(4π) (Eddington; paper Table 2: a_0 = 1, a_1). Throws std::invalid_argument
// unless |a1| ≤ 1 (Φ ≥ 0).
CosinePolynomial linear_anisotropic(double a1);
CosinePolynomial rayleigh();                     // 3/(16π)(1 + μ²)
// The seed paper's [SH81] hazy and murky Mie forms (as used by Nishita et al. 1987; sources
// at the definition), normalised:
CosinePolynomial hazy_mie();                     // (1 + 9((1+μ)/2)^8)/(8π) (order 8)
CosinePolynomial murky_mie();                    // 33(1 + 50((1+μ)/2)^32)/(332π) (order 32)
// Paper eq. 11 coefficients a_n (a_0 = 1 means normalised; not renormalised here).
CosinePolynomial legendre(std::span<const double> a);
// Henyey–Greenstein truncated to Legendre order N: a_n = (2n+1) g^n, n ≤ N (paper Table 2).
// Throws std::invalid_argument unless |g| < 1 and order ≥ 0. Trailing coefficients that
// underflow to 0 are trimmed.
CosinePolynomial henyey_greenstein(double g, int order);
// max_μ |Φ_N(μ) - Φ_HG(μ)| / max_μ Φ_HG(μ) for the truncation at order N, in closed form:
// every omitted term (2n+1)|g|^n P_n has its maximum modulus at the peak μ = sign(g),
// all with the same sign there, so the error is the tail
//   Σ_{n>N} (2n+1)|g|^n / Σ_{n≥0} (2n+1)|g|^n = |g|^{N+1} ((2N+3)(1-|g|) + 2|g|) / (1+|g|).
// Domain |g| < 1, N ≥ 0.
double henyey_greenstein_truncation_error(double g, int order);
// Henyey–Greenstein with the fewest Legendre terms that meet tol: the smallest N with
// henyey_greenstein_truncation_error(g, N) ≤ tol, i.e. maximum absolute error over
// μ ∈ [-1, 1] at most tol times the peak Φ_HG(sign g) ("a scene models no more than it
// needs"). Capped at max_order when no order up to it meets tol. Throws
// std::invalid_argument unless |g| < 1, tol ≥ 0 and max_order ≥ 0.
CosinePolynomial henyey_greenstein_tol(double g, double tol, int max_order = 512);
// Exact HG value (1 - g²)/(4π (1 + g² - 2gμ)^{3/2}), |g| < 1, μ ∈ [-1, 1].
double henyey_greenstein_value(double g, double mu);
// n-th derivative of the HG phase in μ (paper eq. 14):
//   Φ^{(n)}(μ) = (1-g²)/(4π (1+g²-2gμ)^{3/2+n}) · (g/2)^n (2n+1)!/n!,
// formed as Φ(μ) · Π_{k=1}^{n} g(2k+1)/(1+g²-2gμ). |g| < 1, μ ∈ [-1, 1], n ≥ 0 (n < 0 is
// treated as 0). Overflows to ±inf only where the true value exceeds the double range.
double henyey_greenstein_derivative(double g, double mu, int n);
// Taylor expansion about μ0 from derivatives f^{(k)}(μ0), k = 0..N (paper eq. 15), not
// renormalised. Eq. 15's sums are formed by the in-place Taylor shift (repeated synthetic
// division, no factorials), then converted by from_power. An empty span gives 0.
CosinePolynomial from_taylor(std::span<const double> derivatives, double mu0);
}  // namespace phase

// Named light distributions D(ς), dimensionless.
namespace distribution {
CosinePolynomial isotropic();  // 1
// ς^n, the paper's spotlight (which also lights ς < 0). Precondition: n even and ≥ 0, so
// that D ≥ 0; callers validate (the CLI rejects odd n). Not checked here: odd n returns ς^n,
// negative behind the light, and n < 0 returns 1. Legendre coefficients in closed form
// (positive, O(n), exact to ~n/2 ulps).
CosinePolynomial spot(int n);
// Σ b_n P_n(ς).
CosinePolynomial legendre(std::span<const double> b);
// A "light ball" after the paper's Fig. 6 (Table 3: six terms, Legendre orders 0, 2, 4, 6, 8,
// 10 — §5's text says "only 2 Legendre coefficients", we follow the table; the paper does
// not print the coefficients). Ours is
//   D(ς) = (1 + 10 cos²(5ϑ)) / 11 = (6 + 5 T_10(ς)) / 11,   ς = cos ϑ,
// six bright rings 36° apart (ϑ = 0°, 36°, ..., 180°), 1/11 between them: max D = 1,
// min D = 1/11. Its Legendre coefficients are exact rationals, listed at the definition.
CosinePolynomial light_ball();
}  // namespace distribution

}  // namespace haze::airlight
