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
// The panels follow the integrand's two scales (our design after the description in the
// issue "Speed against accuracy, honestly"):
//  - the segment is cut where the extinction has fallen by the tolerance's share of the bound
//    (at most 36 optical depths past the start: e^{-36} = 2e-16);
//  - a near panel, Gauss–Legendre in φ, from v_a up to v = max(2, v_a) and at most two optical
//    depths (the boundary layer of width 1/H at the start of a thick medium, and the light's
//    closest approach where Φ·D turns fastest);
//  - beyond it, where the rest of the integrand is smooth on the optical-depth scale (a thick
//    medium), Gauss–Laguerre in s = H (v - v_1) when the segment runs past the cut, or
//    Gauss–Legendre in s when it ends before; otherwise Gauss–Legendre in ρ = ln v, which
//    absorbs the 1/d² tail of a thin medium (dθ = cos θ dρ).
// Φ·D is evaluated at all nodes of a segment at once (one Clenshaw sweep per polynomial over
// the node array).
//
// `graded:TOL` sizes each panel a priori: n = ⌈m(TOL) · (1 + 0.35 N Δθ + 0.25 τ + ℓ)⌉ nodes,
// N the total order, Δθ the panel's angle, τ its optical depth, ℓ its ln-v length (ρ panels),
// and m(TOL) a multiplier per tolerance and panel kind, calibrated on random segments that are not the
// test tables (tools/calibrate_graded.py, docs/study/README.md). No error estimate: it trusts
// the model, as a renderer's fixed rule would.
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

#include "haze/airlight/method.hpp"

namespace haze::methods {

enum class QuadratureKind { graded, adaptive_kronrod };

// tol in [1e-14, 0.1] (the caller validates; values outside are clamped).
std::unique_ptr<airlight::SegmentMethod> make_quadrature_method(QuadratureKind kind, double tol);

// Node-count multipliers of the graded rule per panel kind: near (φ), middle (ρ), far (s).
struct GradedMultipliers {
  double near = 1, middle = 1, far = 1;
};

// The calibrated multipliers for a tolerance (linear in log10 tol between the calibrated
// points 1e-12, 1e-9, 1e-6, 1e-3; clamped outside).
GradedMultipliers graded_multipliers(double tol);

// `graded-m:M` or `graded-m:A/B/C`: the graded rule with the multipliers as given (each in
// [0.1, 20]; for calibration and for studies of the node-count model). Its extinction cut is
// that of tol 1e-12.
std::unique_ptr<airlight::SegmentMethod> make_graded_method_with_multipliers(const GradedMultipliers& m);

}  // namespace haze::methods
