#pragma once
// Light distributions of direction (not only of the angle from the axis): real spherical
// harmonics in the light's own frame, and their restriction to the great circle that a view
// ray traces as seen from the light (the closed form's trigonometric coefficients).
//
// The light frame (type C photometry, docs/conventions.md §1): z = `axis` (γ = 0, the nadir of a
// ceiling luminaire), x = the direction of the C = 0 half-plane (perpendicular to the axis),
// y = x × z (C = 90°), so that C increases counter-clockwise seen from behind the light looking
// along its axis (from above, for a luminaire facing down), the sense in which IES LM-63 and
// EULUMDAT number type C planes. (The frame (x, y, z) is left-handed; only the labelling of
// directions by (γ, C) depends on it.) A direction with local components (x, y, z) has
// cos γ = z and azimuth C with x = sin γ cos C, y = sin γ sin C.
//
// The basis. Y_l^m(γ, C) = S_l^|m|(cos γ) · cos(mC) for m ≥ 0 and S_l^|m|(cos γ) · sin(|m|C) for
// m < 0, with S_l^m the Schmidt semi-normalised associated Legendre functions (no
// Condon–Shortley phase):
//   S_l^0 = P_l,   S_l^m = sqrt(2 (l−m)!/(l+m)!) P_l^m (m > 0).
// So that
//   - the zonal terms are exactly the Legendre terms: a rotationally symmetric D = Σ b_l P_l(ς)
//     has a_{l,0} = b_l and nothing else (the files' and CosinePolynomial's b_n carry over);
//   - ∫ Y_l^m Y_l'^m' dω = 4π/(2l+1) δ_ll' δ_mm', so only a_{0,0} carries flux: ∫ D dω = 4π a_00;
//   - Σ_{m=−l}^{l} Y_l^m(ω) Y_l^m(ω') = P_l(ω·ω') (addition theorem), hence |Y_l^m| ≤ 1 and
//     every coefficient is bounded by the function's size (no growth with the degree).
//
// Numerical code here never throws; domains are documented at each function.
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include "haze/base/vec3.hpp"

namespace haze::airlight {

// The light's frame. `axis` unit; `c0` the C = 0 direction, any vector not parallel to the axis
// (its component along the axis is removed and it is normalised by local()).
struct LightFrame {
  Vec3 axis{0, 0, -1};
  Vec3 c0{1, 0, 0};
  // Local components (x, y, z) of a world vector w: (w·x̂, w·ŷ, w·axis), x̂ the normalised part
  // of c0 perpendicular to the axis, ŷ = x̂ × axis. If c0 is (nearly) parallel to the axis, the
  // world axis least aligned with it stands in for c0.
  Vec3 local(Vec3 w) const;
};

// Schmidt semi-normalised associated Legendre functions without their factor sin^m γ:
// out[l(l+1)/2 + m] = S_l^m(x) / (1 − x²)^{m/2} for 0 ≤ m ≤ l ≤ n (a polynomial in x of degree
// l − m), x ∈ [−1, 1], out.size() ≥ (n+1)(n+2)/2. Recurrences (each run in its stable
// direction, upward in l at fixed m):
//   q_0^0 = 1, q_1^1 = 1, q_m^m = sqrt((2m−1)/(2m)) q_{m−1}^{m−1} (m ≥ 2),
//   q_{m+1}^m = sqrt(2m+1) x q_m^m,
//   q_l^m = ((2l−1) x q_{l−1}^m − sqrt((l−1)² − m²) q_{l−2}^m) / sqrt(l² − m²).
// |S_l^m| ≤ 1; q_m^m = sqrt(2 (2m−1)!!/(2m)!!) decreases only like m^{−1/4}, and the reduced
// values peak at the poles (max |q| = 3.2e12 at n = 64, 3e207 at n = 1000; overflow near
// n ≈ 1500). The factor sin^m γ is applied by the caller (as Re/Im of (x + iy)^m in the local
// components), so nothing overflows at the poles; there the product may underflow to 0 where
// S_l^m itself is below the double range. Measured against std::assoc_legendre up to n = 64:
// |error of S_l^m| ≤ 1e-12 (test_spherical.cpp).
void schmidt_legendre_reduced(int n, double x, std::span<double> out);

// D(ω) = Σ_{l=0}^{N} Σ_{m=−l}^{l} a_{l,m} Y_l^m(ω), dimensionless, ω in the light frame.
class SphericalHarmonics {
 public:
  // The constant 1 (isotropic).
  SphericalHarmonics();
  // Coefficients in the order a_{0,0}, a_{1,−1}, a_{1,0}, a_{1,1}, a_{2,−2}, ... (index(l, m) =
  // l² + l + m); size must be a perfect square (N+1)², else the extra tail is dropped. Empty
  // gives 0. The degree is not trimmed (a zero tail keeps N).
  static SphericalHarmonics from_coefficients(std::span<const double> a);
  // The zonal expansion of a Legendre series: a_{l,0} = b_l.
  static SphericalHarmonics zonal(std::span<const double> b);

  static constexpr std::size_t index(int l, int m) {
    return static_cast<std::size_t>(l) * static_cast<std::size_t>(l) + static_cast<std::size_t>(l + m);
  }
  int degree() const { return m_degree; }
  const std::vector<double>& coefficients() const { return m_a; }
  double coefficient(int l, int m) const { return m_a[index(l, m)]; }
  // True when every a_{l,m}, m ≠ 0, is zero (a rotationally symmetric distribution).
  bool is_zonal() const;
  // The zonal part's Legendre coefficients b_l = a_{l,0} (the azimuthal average of D).
  std::vector<double> zonal_part() const;

  // D at the local direction (x, y, z); the vector need not be normalised (it is, here; the zero
  // vector gives D at the axis). Cost O(N²): one pass of the reduced recurrence per m,
  // accumulated as it runs, and Re/Im (x + iy)^m by complex multiplication.
  double operator()(Vec3 local) const;
  // D at type C angles (radians).
  double at_angles(double gamma, double c) const;
  // The even-l and odd-l parts at a unit local direction ω: D(ω) = even + odd and
  // D(−ω) = even − odd (Y_l^m(−ω) = (−1)^l Y_l^m(ω)).
  void even_odd(Vec3 local, double& even, double& odd) const;

  // even_odd at `count` unit local directions (x[j], y[j], z[j]) at once, the directions in the
  // innermost loop (independent recurrences side by side, which the compiler pipelines and
  // vectorises); the same values as even_odd up to the order of rounding. `scratch` is reused.
  void even_odd_many(const double* x, const double* y, const double* z, int count, double* even,
                     double* odd, std::vector<double>& scratch) const;

  // ∫ D dω = 4π a_00.
  double sphere_integral() const;
  // The scalar multiple.
  SphericalHarmonics operator*(double s) const;

 private:
  int m_degree = 0;
  std::vector<double> m_a{1.0};
  // Per m = 0..N, the coefficients a_{l,m} and a_{l,−m} for l = m..N contiguous, and the
  // recurrence factors of schmidt_legendre_reduced, in the same order (built once).
  std::vector<double> m_cos_by_m, m_sin_by_m, m_alpha, m_beta;
  std::vector<double> m_diag;  // q_m^m
  std::vector<std::size_t> m_start;
  void build_tables();
};

// Workspace of circle_coefficients (reused between calls; no allocation once grown).
struct CircleWorkspace {
  int samples = 0;
  std::vector<double> cos_table, sin_table;  // cos, sin of 2π q / samples
  std::vector<double> values, x, y, z, scratch;
};

// Trigonometric coefficients of D along a great circle: with a, b orthonormal local vectors
// (light frame), F(θ) = D(cos θ · a + sin θ · b) = Σ_{k=−N}^{N} c_k e^{ikθ}, N = d.degree();
// out[k] = c_k for k = 0..N (c_{−k} = conj c_k), the convention of trig_coefficients
// (closed_form.hpp). Exact up to rounding (|error| a few ulps · sqrt(N) · max|D|): D sampled at
// M = 2N + 2 equispaced θ and a discrete Fourier transform (derivation in spherical.cpp). Cost
// (N + 1) evaluations of the even and odd parts, each O(N²) (side by side, even_odd_many), and
// an O(N²) transform: O(N³), measured by `haze bench circle` (145-235 µs at N = 64, 21-57 µs at
// 32, 1.4-3 µs at 8 on a shared machine, against 1.2-1.8 µs, 0.5-1.1 µs and 0.25-0.36 µs for the
// zonal trig_coefficients; docs/fit_asymmetric.md).
void circle_coefficients(const SphericalHarmonics& d, Vec3 a, Vec3 b,
                         std::vector<std::complex<double>>& out, CircleWorkspace& ws);

// The same for a (ray, light): e_c the unit vector from the light to the foot of the
// perpendicular on the ray and v the ray's unit direction, both in world coordinates
// (RayLightGeometry: d_c = axis·e_c, d_el = axis·v), so that the light-to-point direction is
// cos θ e_c + sin θ v at the light angle θ (closed_form.cpp step 1).
void ray_light_coefficients(const SphericalHarmonics& d, const LightFrame& frame, Vec3 e_c, Vec3 v,
                            std::vector<std::complex<double>>& out, CircleWorkspace& ws);

}  // namespace haze::airlight
