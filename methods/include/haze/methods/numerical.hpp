#pragma once
// Numerical competitors of the closed form: quadrature, ray marching and Monte Carlo on the
// same reduced segment integral A(t0, t1) (method.hpp), for the speed/accuracy study.
//
// Every method works in one of two variables:
//  - the ray parameter t, with integrand  e^{-σt (t + d)} Φ(-sin θ) D(d_el sin θ + d_c cos θ) / d²;
//  - the light angle θ (u = tan θ = (t - x_h)/h, paper eq. 4), dt/d² = dθ/h, with integrand
//      e^{-σt (x_h + h (1 + sin θ)/cos θ)} / h · Φ(-sin θ) · D(d_el sin θ + d_c cos θ),
//    θ ∈ [θa, θb] = [atan u(t0), atan u(t1)] (θb = π/2 for t1 = +∞).
// Angles near ±π/2 (rays passing close to the light) are carried as their distance from
// ±π/2, formed with atan2 from u, so cos θ keeps its relative precision there.
//
// None of these methods throws or returns NaN/Inf for valid input (σt ≥ 0, 0 ≤ t0 ≤ t1 ≤ ∞);
// t1 ≤ t0 gives 0. Their accuracy is whatever their sample count buys: that is what the
// study (haze study) measures.
#include <memory>
#include <string>
#include <vector>

#include "haze/airlight/method.hpp"

namespace haze::methods {

using airlight::CosinePolynomial;
using airlight::RayLightGeometry;
using airlight::SegmentMethod;

// The numerical method families, each with one count parameter n ≥ 1.
enum class NumericalKind {
  gauss,           // "gauss:n": n-node Gauss–Legendre in θ over [θa, θb]
  raymarch,        // "raymarch:n": midpoint rule, n steps uniform in t on [t0, t1]; for
                   //   t1 = ∞ on [t0, t0 + 17 ln 10/σt] (e^{-σt t} down by 1e-17), and for
                   //   t1 = ∞ with σt = 0 the θ-uniform variant below
  raymarch_angle,  // "raymarch-angle:n": midpoint rule, n steps uniform in θ (importance-warped)
  mc_equiangular,  // "mc-equiangular:n" (alias "mc:n"): n samples uniform in θ (Kulla & Fajardo 2012)
  mc_distance,     // "mc-distance:n": n samples with pdf ∝ σt e^{-σt t} truncated to [t0, t1]
                   //   (uniform in t for σt = 0; equiangular for σt = 0 and t1 = ∞)
  mc_mis,          // "mc-mis:n": ⌈n/2⌉ equiangular + ⌊n/2⌋ distance samples, balance heuristic
};

// Creates a numerical method. n ≥ 1 (values below are treated as 1). Gauss–Legendre nodes
// and weights (Newton on P_n, error ~1 ulp) are computed here, O(n²) work: keep n ≤ 4096.
std::unique_ptr<SegmentMethod> make_numerical_method(NumericalKind kind, int n);

// Monte Carlo methods also report the standard error of their last estimate (the sample
// standard deviation of the estimator, per technique for MIS), for tests and studies.
class MonteCarloMethod : public SegmentMethod {
 public:
  // Standard error of the last evaluate() (0 before any call or for t1 ≤ t0).
  virtual double standard_error() const = 0;
};

}  // namespace haze::methods
