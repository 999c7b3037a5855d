#pragma once
// Pegoraro, Schott & Parker's dual formulation (Graphics Interface 2009, [PSP09a] of the seed
// paper) as a SegmentMethod: the angular factor Φ·D is replaced by a truncated Taylor series
// in the integration variable, and each power is integrated against the extinction in closed
// form. The seed paper (§2, §3.2.2, §5, Table 4) compares against it with 4 and 6 terms
// ("taylor:4", "taylor:6").
//
// What the seed paper says about it, and how we read it (PSP09a's own text was not available
// to us; this reconstruction is ours, and docs/study/README.md says so):
//  - the expansion is "of angular distributions in the integration space" (§2), the space of
//    v = tan θ + sec θ of the seed paper's eq. 6, in which
//      μ = (1 - v²)/(1 + v²),   ς = (d_el (v² - 1) + 2 d_c v)/(v² + 1)      (eq. 16, 18);
//  - "a series ... converges rapidly whenever the magnitude of the [variable] is no greater
//    than 1 and slowly otherwise", which the seed paper's single formulation achieves as "the
//    goal sought by the two complementary formulations" of PSP09a (§3.2.2). We read the two
//    formulations as two expansion variables, each used where its magnitude is at most 1:
//      * near the light, |u| ≤ 1 (u = tan θ = (t - x_h)/h, the distance along the ray from the
//        closest approach in units of h: PP09's integration variable up to scale), a series in
//        u about u = 0, centred on the glow;
//      * farther away, |u| ≥ 1, a series in v about v = 0 where u ≤ -1 (v ≤ √2 - 1) and in
//        w = 1/v about w = 0 where u ≥ 1 (v ≥ √2 + 1), i.e. about the two far ends θ = ∓π/2.
//        These two are mirror images (w = 1/v is θ → -θ: μ → -μ, d_el → -d_el);
//  - "the formulation of the recursive derivatives requires a human intervention" (§2): the
//    authors derived the derivatives by hand per distribution. Here the Taylor coefficients
//    come from truncated power-series arithmetic on the Legendre series of Φ and D (the same
//    numbers, for any Φ and D, without the hand work).
//
// Φ·D is analytic in each variable except at u = ±i (v = ±i), so the middle series has radius
// of convergence exactly 1 and is worst at |u| = 1 (θ = ±45°), the outer ones converge like
// (√2 - 1)^K. Truncation is the method's whole error and can make the integral negative. The
// integrals of the powers against the extinction are exact to ~1e-12 of the segment's bound
// for K ≤ 6 and ~1e-11 at K = 8 (the outer recurrences cancel by a factor v² ≥ 5.8, or 1/v², per
// two orders; tests/airlight/test_study_methods.cpp) (closed_form.cpp step 1:
// A = e^{-σt x_h}/h ∫ e^{-H v} Φ D dθ, dθ = 2 dv/(1 + v²)):
//   outer, J_k = ∫ e^{-H(v - v_a)} v^k dθ:  J_0 = M_0 = 2 Im C, J_1 = 2 Re C with
//     C = ∫ e^{-H(v - v_a)} dv/(v - i) = S_1(H(v_a - i)) - e^{-HΔv} S_1(H(v_b - i))
//     (S_1(z) = e^z E_1(z); 2v/(1+v²) = 2 Re 1/(v - i)), and J_k = 2 P_{k-2} - J_{k-2},
//     P_j = ∫ e^{-H(v - v_a)} v^j dv (v^k·2/(1+v²) = 2v^{k-2} - v^{k-2}·2/(1+v²)); in w = 1/v,
//     K_1 = 2 G_{-1} - 2 Re C and K_k = 2 G_{-k} - K_{k-2}, G_{-n} = ∫ e^{-H(v - v_a)} v^{-n} dv
//     differences of scaled exponential integrals v^{1-n} e^{Hv} E_n(Hv);
//   middle, T_k = ∫ e^{-H(v - v_a)} tan^k θ dθ: T_0 = 2 Im C, T_1 = 2 Re C - G_{-1}
//     (tan θ dθ = (2v/(1+v²) - 1/v) dv), T_k = U_{k-2} - T_{k-2} (tan^k = tan^{k-2}(sec² - 1))
//     with U_j = ∫ e^{-H(v - v_a)} u^j du a Laurent polynomial in v (u = (v² - 1)/(2v),
//     du = (v² + 1)/(2v²) dv) integrated term by term.
// The power integrals use a 16-point Gauss–Legendre rule on intervals short against their
// scales (bandwidth H Δv ≤ 8) and the closed forms otherwise (positive powers by their upward
// recurrence, stable there for K ≤ 8 since then H > 4 > j).
#include <memory>
#include <span>

#include "haze/airlight/method.hpp"

namespace haze::methods {

using airlight::CosinePolynomial;
using airlight::RayLightGeometry;
using airlight::SegmentMethod;

// The "taylor:K" SegmentMethod, K = 1..8 Taylor terms per region (4 and 6 are the seed paper's
// configurations). Accepts any Φ and D. Never NaN/Inf (non-finite results are returned as 0).
std::unique_ptr<SegmentMethod> make_taylor2009_method(int terms);

// Which expansion: in v about 0 (u ≤ -1), in u = tan θ about 0 (|u| ≤ 1), in 1/v about 0 (u ≥ 1).
enum class Taylor2009Region { near_end, middle, far_end };

// Taylor coefficients g_0..g_{K-1} (K = out.size() ≤ 8) of Φ(-sin θ)·D(d_el sin θ + d_c cos θ)
// in the region's variable, for the geometry's d_el, d_c. Exposed for tests.
void taylor2009_coefficients(const CosinePolynomial& phase, const CosinePolynomial& distribution,
                             double d_el, double d_c, Taylor2009Region region, std::span<double> out);

}  // namespace haze::methods
