#pragma once
// Trigonometric moments of the extinction factor in the light-angle variable: the core of
// haze's closed form (derivation in closed_form.cpp's header comment).
//
// With θ the angle at the light measured from the perpendicular to the ray (u = tan θ,
// paper eq. 4) and v = tan θ + sec θ (paper eq. 6), the reduced air-light integral is
//
//   A = e^{-σt (t0 + d0)} / h · Σ_{k=-N}^{N} γ_k M_k,
//   M_k = ∫_{θa}^{θb} e^{-H (v(θ) - v_a)} e^{ikθ} dθ,   M_{-k} = conj(M_k),
//
// where γ_k are the trigonometric coefficients of Φ(-sin θ)·D(d_el sin θ + d_c cos θ).
#include <complex>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "haze/airlight/geometry.hpp"

namespace haze::airlight {

// A segment [t0, t1] of one ray seen from one light, in the variables of the closed form.
struct SegmentEnds {
  double H = 0;       // optical distance σt·h from the light to the ray's line, ≥ 0
  double v_a = 0;     // v at t0, ≥ 0 (v = u + sqrt(1 + u²), u = (t - x_h)/h)
  double v_b = 0;     // v at t1, ≥ v_a, +∞ for t1 = +∞
  double dv = 0;      // v_b - v_a, formed without cancellation; +∞ for t1 = +∞
  double dtheta = 0;  // θb - θa ∈ [0, π], formed without cancellation
  double log_prefactor = 0;  // log( e^{-σt (t0 + d0)} / h ), d0 = distance light–x(t0)
};

// Computes the ends of [t0, t1] (0 ≤ t0 ≤ t1 ≤ +∞) for extinction sigma_t ≥ 0.
SegmentEnds segment_ends(const RayLightGeometry& geometry, double sigma_t, double t0, double t1);

// Which evaluation route trig_moments took (for tests, studies and statistics).
enum class MomentRoute { zero_extinction, forward, olver, short_interval };

// The route trig_moments / trig_moment_sum would take for these ends and highest order n, and
// its size, without computing any moment (for cost models: methods/auto.hpp). `pieces`: the
// far-tail route's short pieces (0 on the others); `olver_steps`: an estimate of Olver's
// elimination length, (√n + 10/√H)² (moments.cpp: c ≈ 7-15 by the stopping level).
struct RoutePlan {
  MomentRoute route = MomentRoute::zero_extinction;
  double pieces = 0;
  double olver_steps = 0;
};
RoutePlan plan_route(const SegmentEnds& ends, std::size_t n, double far_tail_depth = 46);

// trig_moment_sum's cache of Olver's adjoint solutions for the last three H (src/moments_detail.hpp).
struct MomentCache;

// Scratch space reused across calls (no allocation once grown).
struct MomentWorkspace {
  MomentWorkspace();
  ~MomentWorkspace();
  MomentWorkspace(const MomentWorkspace&);
  MomentWorkspace& operator=(const MomentWorkspace&);
  MomentWorkspace(MomentWorkspace&&) noexcept;
  MomentWorkspace& operator=(MomentWorkspace&&) noexcept;

  std::vector<std::complex<double>> c, d;  // Olver's elimination coefficients (trig_moments)
  std::vector<std::complex<double>> piece;  // the far-tail route's moments of one piece
  std::vector<double> sums;  // scratch of the blocked sums
  // Optical depth past the segment start at which the far-tail route stops (46: the rest is
  // below e^{-46} = 1e-20 of the start; ClosedFormMethod with a tolerance sets less).
  double far_tail_depth = 46;
  // Gauss–Legendre nodes of the short-interval rule (12: below 1e-17 relative; ClosedFormMethod
  // with a tolerance sets fewer, by the bound in closed_form.cpp), 1..12.
  int short_nodes = 12;
  // trig_moment_sum's cache: the last three H (a ray's three colour channels), valid for the
  // γ of the calls since the last forget_gamma(); created by the first trig_moment_sum.
  std::unique_ptr<MomentCache> cache;
  void forget_gamma();
  // The lowest stopping level of Olver's route solved for a cached H, -1 if none (tests).
  int olver_level() const;
};

// out[k] = M_k for k = 0..out.size()-1. Accuracy: |error of M_k| ≤ ~1e-14·M_0 over the whole
// domain (see the tests). Returns the route used. Never NaN/Inf for valid ends.
MomentRoute trig_moments(const SegmentEnds& ends, std::span<std::complex<double>> out,
                         MomentWorkspace& workspace);

// The same moments folded into the segment's sum,
//   Re γ_0 · M_0 + 2 Re Σ_{k=1}^{N} γ_k M_k,   N = gamma.size() - 1,
// by the same routes. On Olver's route the moments are not formed: the tridiagonal system
// T M = d - c_K M_{K+1} e_K (k = 1..K) has coefficients that depend on H only and a right-hand
// side d_k = -2 B_k linear in the powers e^{ikθ} of the two ends, so with the adjoint solution
// z = T^{-T} (γ_1..γ_N, 0, ...) (computed once per H and γ and kept in the workspace)
//   Σ γ_k M_k = Σ_{k=1}^{K} z_k d_k - (K + 1) z_K M_{K+1},
// two polynomials in e^{iθa} and e^{iθb} of degree K: O(K) multiply-adds per interval and no
// division. K is that of the first stopping level whose boundary estimate holds for the
// interval's ends (moments.cpp); the first interval at an (H, level) runs the elimination (its
// pivots) that far with U^T y = γ in the same loop and then L^T z = y; every interval at that
// H and level, the first too, only sums (so a value never depends on what was evaluated
// before it, and equals the batched kernels' bit for bit).
// The caller calls workspace.forget_gamma() whenever γ changes. `moments` is
// scratch of gamma.size() entries (on the other routes it returns M_k, on Olver's only M_0).
double trig_moment_sum(const SegmentEnds& ends, std::span<const std::complex<double>> gamma,
                       std::span<std::complex<double>> moments, MomentWorkspace& workspace,
                       MomentRoute& route);

}  // namespace haze::airlight
