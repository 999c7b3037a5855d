#pragma once
// Sun, Ramamoorthi, Narasimhan & Nayar, "A Practical Analytic Single Scattering Model for Real
// Time Rendering" (SIGGRAPH 2005), airlight term, as a SegmentMethod for the study: an isotropic
// point light in a homogeneous medium with an isotropic phase function, integrated in closed
// form up to one special function F(u, v) that is read from a precomputed 2-D table.
//
// Their airlight integral (Sun et al. eq. 3-9, with T_sv = σt·D_sv the optical distance from the
// viewer to the source and γ the angle between the view ray and the direction to the source):
//
//   L_a = A0 · [F(A1, π/4 + ½ atan((T_vp - T_sv cos γ)/(T_sv sin γ))) - F(A1, γ/2)],
//   A0 = σs·I·e^{-T_sv cos γ}/(2π T_sv sin γ) · σt,   A1 = T_sv sin γ,
//   F(u, v) = ∫_0^v e^{-u tan ξ} dξ.
//
// In this project's variables (method.hpp, closed_form.cpp step 1): T_sv sin γ = σt·h = H,
// D_sv cos γ = x_h, and their angle ξ is π/4 + θ/2 with θ the light angle (u = tan θ), since
// tan(π/4 + θ/2) = tan θ + sec θ = v (seed paper eq. 6). For a segment [t0, t1] (their formula
// is the case t0 = 0, t1 = D_vp) the reduced integral of method.hpp is therefore
//
//   A(t0, t1) = 2 Φ_0 D_0 e^{-σt x_h}/h · [F(H, ξ_b) - F(H, ξ_a)],   ξ = π/4 + atan(u)/2,
//
// with Φ ≡ Φ_0 and D ≡ D_0 constants (Φ_0 = 1/(4π) for the normalised isotropic phase). It is
// exact up to F; what the model costs in accuracy is the table: F is tabulated on a uniform
// n × n grid over u ∈ [0, 10], v ∈ [0, π/2] (n = 512 as the seed paper's comparison used,
// §5) and read with bilinear interpolation; for u > 10 (optically thick: H > 10) it is
// extrapolated linearly in u from the last two table columns (the seed paper §5 attributes
// Sun's errors in high-density media to extrapolation; Sun et al.'s own text was not
// available to us, so this rule and the u range are our reading, stated here and in
// docs/study/README.md). t1 = +∞ is ξ_b = π/2, the table's last row.
//
// The table entries themselves are exact to ~1e-15 (each a 1-D integral, 16-point
// Gauss–Legendre on two halves of every cell, accumulated along v; checked against mpmath in
// tests/airlight/test_sun2005.cpp). Tables are built once per size, on first use, shared
// between threads (thread-safe), and never freed.
#include <memory>
#include <string>
#include <vector>

#include "haze/airlight/method.hpp"

namespace haze::methods {

using airlight::CosinePolynomial;
using airlight::RayLightGeometry;
using airlight::SegmentMethod;

// F(u, v) = ∫_0^v e^{-u tan ξ} dξ tabulated on an n × n grid, u ∈ [0, u_max], v ∈ [0, π/2].
class Sun2005Table {
 public:
  static constexpr double u_max = 10.0;
  // n ≥ 2 nodes per axis. Builds the table (O(n²) integrals): about 0.1 s at n = 512.
  explicit Sun2005Table(int n);
  int size() const { return m_n; }
  // Table value at node (i, j): u = i·u_max/(n-1), v = j·(π/2)/(n-1).
  double node(int i, int j) const { return m_f[static_cast<std::size_t>(i) * m_n + j]; }
  // Bilinear interpolation for 0 ≤ u ≤ u_max; linear extrapolation in u beyond u_max (from the
  // last two columns); v is clamped to [0, π/2].
  double lookup(double u, double v) const;
  // The shared table of size n (built on the first request, thread-safe).
  static std::shared_ptr<const Sun2005Table> shared(int n);

 private:
  int m_n;
  double m_du, m_dv;
  std::vector<double> m_f;  // m_f[i·n + j] = F(u_i, v_j)
};

// F(u, v) by direct quadrature (the function the table holds), for tests: 0 ≤ u, 0 ≤ v ≤ π/2.
double sun2005_f(double u, double v);

// The "sun2005" and "sun2005:N" SegmentMethod (N = table size per axis, default 512).
// unsupported() is non-empty unless phase and distribution are both constants (order 0), and
// prepare() then throws std::invalid_argument with that sentence: the model has no anisotropic
// form, so the method refuses instead of returning a wrong number. Never NaN/Inf: a
// non-finite product (e^{-σt x_h} overflows when the light is far behind the eye in a thick
// medium) is returned as 0.
std::unique_ptr<SegmentMethod> make_sun2005_method(int table_size = 512);

}  // namespace haze::methods
