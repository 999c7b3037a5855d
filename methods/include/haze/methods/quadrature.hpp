#pragma once
// The strongest numerical competitors of the closed form: quadratures of the segment integral
// that choose their own nodes per segment, for a requested mixed error.
//
// Both work on the integrand in the light angle θ (numerical.hpp),
//
//   A = e^{-σt (t0 + d0)} / h · ∫_{θa}^{θb} e^{-H (v - v_a)} Φ(-sin θ) D(d_el sin θ + d_c cos θ) dθ,
//
// with H = σt·h, v = tan θ + sec θ = tan φ, φ = π/4 + θ/2, d0 the distance from the segment
// start to the light, so that the exponential is 1 at the start and decays along the segment.
// The panels follow the integrand's scales (our design after the description in the issue
// "Speed against accuracy, honestly"):
//  - the segment is cut where the extinction has fallen by the tolerance's share of the bound,
//    τ = ln(1e3/TOL) + 1 optical depths past the start (at most 36: e^{-36} = 2e-16);
//  - a near panel, Gauss–Legendre in φ, from v_a up to v = max(2, v_a) and at most two optical
//    depths (the boundary layer of width 1/H at the start of a thick medium, and the light's
//    closest approach where Φ·D turns fastest);
//  - a middle panel, Gauss–Legendre in ρ = ln v, which absorbs the 1/d² tail of a thin medium
//    (dθ = cos θ dρ), up to v_2 = max(8/H, √(8N/H)), from where 2/(1+v²) and Φ·D change by at
//    most a quarter of themselves per optical depth;
//  - a far panel in optical depth s = H (v - v_a) beyond v_2: Gauss–Laguerre when the segment
//    runs past the cut, Gauss–Legendre when it ends before.
// Φ·D is evaluated at all nodes of a segment at once (one Clenshaw sweep per polynomial across
// the nodes, airlight/simd.hpp), the node transforms in SIMD (src/quadrature_nodes.hpp).
//
// `graded:TOL` sizes each panel a priori: n = ⌈m · (b + 0.35 N Δθ + 0.25 τ + ℓ)⌉ nodes, N the
// total order, Δθ the panel's angle (for a Laguerre panel, over its first 10 optical depths),
// τ its optical depth where the rule does not absorb the exponential, ℓ its ln-v length (ρ
// panels), b = 2, 1 and 2.5 for the near, middle and Laguerre panels (Laguerre's error falls
// like e^{-2√(nD)} for a rest analytic within D of [0, ∞): more nodes per digit), and m a
// multiplier per panel kind and tolerance, calibrated on 8000 random segments that are not the
// test tables (tools/calibrate_graded.py, docs/study/README.md). A finite panel needing more
// than 64 nodes is split into equal pieces. No error estimate: it trusts the model, as a
// renderer's fixed rule would.
//
// `gk:TOL` is adaptive Gauss–Kronrod (7/15 points) on the same initial panels (the thick far
// panel in s on a finite range): QUADPACK's error estimate per panel (with its rounding floor,
// 50 ulps of Σ|w f|), the panel with the largest estimate bisected until the sum meets the
// mixed error's own scale, TOL · (|A| + 1e-3 B) with B = (isotropic integral, the sum of the
// weights) · max|Φ| · max|D|, or 500 panels have been used. max|Φ| and max|D| are computed
// when prepare() sees new polynomials and kept while they stay the same.
//
// Neither throws or returns NaN/Inf for valid input; t1 ≤ t0 gives 0.
#include <memory>
#include <vector>

#include "haze/airlight/method.hpp"
#include "haze/airlight/moments.hpp"

namespace haze::methods {

enum class QuadratureKind { graded, adaptive_kronrod };

// tol in [1e-14, 0.1] (the caller validates; values outside are clamped).
std::unique_ptr<airlight::SegmentMethod> make_quadrature_method(QuadratureKind kind, double tol);
// The graded rule with its plan exposed (for auto's cost model, auto.hpp).
class GradedQuadrature : public airlight::SegmentMethod {
 public:
  // The nodes evaluate(sigma_t, t0, t1) would use after the last prepare() (0 where it
  // returns 0 without evaluating), from the same a-priori model, without evaluating Φ·D.
  // `ends`, when given, receives the segment's H = σt·h, v_a and Δv = v_b - v_a (+∞ for an
  // infinite segment; 0 when the rule returns 0), as the rule forms them.
  virtual int planned_nodes(double sigma_t, double t0, double t1, airlight::SegmentEnds* ends = nullptr) const = 0;
};
std::unique_ptr<GradedQuadrature> make_graded_quadrature(double tol);

// Node-count multipliers of the graded rule per panel kind: near (φ), middle (ρ), far (s).
struct GradedMultipliers {
  double near = 1, middle = 1, far = 1;
};

// The calibrated multipliers for a tolerance (linear in log10 tol between the calibrated
// points 1e-12, 1e-9, 1e-6, 1e-3; clamped outside).
GradedMultipliers graded_multipliers(double tol);

// The n-point Gauss–Laguerre rule (weight e^{-s} on [0, ∞)), n ≥ 1: Newton on L_n from Stroud
// and Secrest's starting points; weights 1/(x L_n'(x)²).
void gauss_laguerre_rule(int n, std::vector<double>& nodes, std::vector<double>& weights);

// `graded-m:M` or `graded-m:A/B/C`: the graded rule with the multipliers as given (each in
// [0.1, 20]; for calibration and for studies of the node-count model). Its extinction cut is
// that of tol 1e-12.
std::unique_ptr<airlight::SegmentMethod> make_graded_method_with_multipliers(const GradedMultipliers& m);

}  // namespace haze::methods
