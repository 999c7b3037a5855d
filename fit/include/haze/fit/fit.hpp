#pragma once
// haze::fit — Legendre series fitted to a rotationally symmetric profile (a light's D(ς) or a
// tabulated phase function Φ(μ)), with Ceres.
//
// The model. With x = cos θ, the fit is  f(x) = S · Σ_{n=0}^{N} c_n P_n(x),  c_0 = 1, where
//   S = (Σ_j w_j y_j) / (4π),
// y_j the profile's values and w_j the solid angle of node j (solid_angle_weights). Because
// ∫ P_n dω = 4π δ_{n0}, the fit's total  ∫ f dω = 4π S c_0  equals the table's  Σ w_j y_j
// exactly, whatever c_1..c_N are: the flux of a light (lm, with y in cd) or the normalisation of
// a phase function is preserved by construction, and c_1..c_N are the only unknowns.
// For a light this is docs/conventions.md §1 with b_n = c_n (b_0 = 1) and I = S: D = Σ b_n P_n and
// flux = 4π·I·b_0 = 4π·I. For a phase function a_n = c_n (a_0 = 1, paper eq. 11) and the table
// is renormalised to ∫ Φ dω = 1.
//
// The objective (y and f in units of the peak max y_j):
//   Σ_j (w_j / 4π) ρ( (f(x_j) − y_j)² )  +  λ Σ_k (1/K) min(0, f(x̂_k))²
// with ρ(s) = s, or Huber's loss with threshold robust_scale (relative to the peak) when
// `robust`. The second sum is a penalty on negative values at points x̂_k: those of a dense grid
// of max(512, 8(N+1)) points uniform in θ where the fit has been negative, plus every negative
// local minimum found so far (exchange points). After each solve the minimum of f is located on
// a finer grid of 64(N+1) points uniform in θ and refined by golden-section search at every
// local minimum of that grid; λ is raised (10², 10⁴, ... 10¹⁰, at most 8 stages) until that
// minimum is ≥ −1e-7 of the peak. Any negative minimum m left is then
// removed by the flux-preserving lift f ← (f + |m|)·c_0/(c_0 + |m|/S), so the result is ≥ 0 on
// the verification grid (and its local-minimum refinements); the pre-lift minimum is what the
// tolerance's minimum criterion tests. Ceres solves each stage (Levenberg–Marquardt, dense QR),
// starting from the weighted least-squares solution.
//
// Order selection: the smallest N ≤ max_order (N ≤ nodes − 1) whose fit has relative RMS error
// ≤ tolerance and pre-lift minimum ≥ −min_tolerance (both relative to the peak), searched as
// follows. The plain least-squares fits (cheap, no Ceres) give the smallest order n0 that meets
// the RMS tolerance (doubling, then bisection). The constrained fit at n0 − 1 is then checked to
// fail (if it passes, the search restarts from 0 below n0). Orders n0, n0 + 1, n0 + 2, n0 + 4, ...
// are tried until one passes, and the gap is bisected. The search assumes the pass/fail test is
// monotone in N. It is nearly so: the spaces are nested, but the RMS that is tested (per
// tabulated angle) is not the solid-angle objective that is minimised. `order ≥ 0` forces N.
#include <string>
#include <vector>

#include "haze/fit/symmetric.hpp"

namespace haze::fit {

// Options of fit_legendre.
struct FitOptions {
  // Largest relative RMS error (to the peak) accepted, > 0. Default 1%.
  double tolerance = 0.01;
  // The fit's minimum must be ≥ −min_tolerance × peak before the final lift, ≥ 0. Default 0.1%.
  double min_tolerance = 0.001;
  // Highest order tried, ≥ 0 (also capped at the number of nodes − 1).
  int max_order = 128;
  // Forces the order when ≥ 0 (≤ nodes − 1).
  int order = -1;
  // Huber loss on the data residuals (for noisy data), threshold robust_scale × peak, > 0.
  bool robust = false;
  double robust_scale = 0.02;
};

// What fit_legendre (or fit_compact) found. Errors are relative to the profile's peak value.
struct FitResult {
  // c_0..c_N. Full-range form: c_0 = 1 (b_n for a light, a_n for a phase function). Compact
  // form: the piece's polynomial Σ c_n P_n(x) for x ∈ [piece_from, piece_to] (Legendre in x
  // itself, the convention of airlight's pieces), zero elsewhere; its mean over the sphere is 1.
  std::vector<double> legendre;
  // S in the units of the profile's values (cd for a light): f = S Σ c_n P_n. In both forms S is
  // the table's integral over 4π (a light's mean intensity; flux = 4π S).
  double scale = 0;
  // Compact form only (compact = true): the piece [piece_from, piece_to] in x = cos θ, the same
  // polynomial as Legendre coefficients m_n in the piece's own variable
  // t = (2x − piece_from − piece_to)/(piece_to − piece_from) ∈ [−1, 1] (f = S Σ m_n P_n(t)), as
  // fitted, and max |Σ c_n P_n(x) − Σ m_n P_n(t)| / peak · S on the piece: the rounding the change
  // of variable costs (see fit_compact; the errors above are those of the x series, what
  // airlight evaluates).
  bool compact = false;
  double piece_from = -1, piece_to = 1;
  std::vector<double> legendre_mapped;
  double conversion_error = 0;
  // N = legendre.size() − 1.
  int order = 0;
  // Whether this order met the tolerance (false when forced or when max_order was reached).
  bool met_tolerance = false;
  // RMS over the nodes that were in the file, each node counted once: sqrt(mean (f − y)²)/peak.
  double rms_error = 0;
  // max |f − y| / peak over all nodes (including the implied zeros).
  double max_error = 0;
  // Solid-angle weighted RMS over the sphere: sqrt(Σ w (f − y)² / 4π) / peak.
  double rms_error_sphere = 0;
  // (∫ f dω − Σ w_j y_j) / Σ w_j y_j, with ∫ f dω computed by Gauss–Legendre quadrature of the
  // fitted polynomial (exact for its degree), independently of c_0; zero up to rounding.
  double flux_error = 0;
  // Minimum of f on [−1, 1] / peak after the lift (≥ 0), and before it.
  double min_over_peak = 0;
  double min_before_lift = 0;
  // The profile's peak value and its integral Σ w_j y_j (lm for a light in cd).
  double peak = 0;
  double data_integral = 0;
  // The solid-angle rule used (weight_rule_name).
  std::string weight_rule;
  // Orders fitted during the search, in order.
  std::vector<int> orders_tried;
};

// Fits p (which must have at least 2 nodes and a positive integral). Never throws for a valid
// profile; throws std::invalid_argument for an empty/zero profile or a forced order above the
// number of nodes − 1.
FitResult fit_legendre(const SymmetricProfile& p, const FitOptions& options);

// Options of the compact form.
struct CompactOptions {
  // The piece covers the angles from the first node to the last node whose value exceeds
  // cutoff_fraction × peak, widened by one node at each end (the first zero or sub-threshold
  // node), so the fit comes down to about zero where the piece ends. ≥ 0; 0 cuts only exact zeros.
  double cutoff_fraction = 1e-3;
  // A compact fit meets the tolerance only if the change of variable to x cost at most this
  // (FitResult::conversion_error, relative to the peak): beyond it the x series that airlight
  // evaluates is dominated by rounding (a narrow piece at a high order). > 0.
  double max_conversion_error = 1e-6;
};

// The compact (piecewise) form: one piece [x_c, x_u] ⊂ [−1, 1] chosen from the data as in
// CompactOptions, zero outside it. On the piece the fit is the one of fit_legendre in the piece's
// variable t (well conditioned however narrow the piece): flux preserved exactly by
// construction (∫ over the sphere = 2π (x_u − x_c) S_p m_0, so m_0 is fixed), f ≥ 0 on the whole
// piece (penalty, exchange points and lift as in fit_legendre), order chosen the same way as the
// smallest that meets the tolerance, where the RMS and maximum errors count the nodes outside the
// piece (where the fit is 0) too. The result is converted to Legendre coefficients in x for
// airlight (FitResult::legendre) and every error is measured on that converted series;
// met_tolerance also requires conversion_error ≤ max_conversion_error. The conversion is the
// form's limit: P_N(t) continued to x = ±1 grows like (|t(∓1)| + sqrt(t(∓1)² − 1))^N, e.g. 5.8^N
// for the half sphere [0, 1] (order 13: 1.7e-9 of the peak) and 8^N for [cos 77.5°, 1] (order 22:
// nothing left), because airlight's pieces are series in x over [−1, 1]. A profile
// that nowhere falls below the threshold gives the piece [−1, 1] (the full-range form).
// Throws as fit_legendre.
FitResult fit_compact(const SymmetricProfile& p, const FitOptions& options, const CompactOptions& compact = {});

// The fitted function at x = cos θ in the profile's units: S Σ c_n P_n(x), zero outside the
// piece in the compact form.
double evaluate_fit(const FitResult& fit, double x);

// Σ c_n P_n(x) by Clenshaw's recurrence, x ∈ [−1, 1].
double legendre_series(const std::vector<double>& c, double x);

// Legendre coefficients in x of Σ m_n P_n(t), t = (2x − a − b)/(b − a), a < b (exact algebra,
// the recurrence of P_n applied to coefficient vectors in long double; the coefficients grow like
// P_N(t(±1)), (|t| + sqrt(t² − 1))^N at the farther end, and a narrow piece loses that factor in
// rounding).
std::vector<double> legendre_change_of_variable(const std::vector<double>& m, double a, double b);

}  // namespace haze::fit
