#pragma once
// haze::fit — spherical-harmonic light distributions fitted to every measured plane of a profile
// (the asymmetric form; airlight/spherical.hpp defines the basis and the light frame).
//
// The model. I(ω) = I · D(ω), D = Σ_{l≤N} Σ_m a_{l,m} Y_l^m(ω) with a_{0,0} = 1, ω in the light
// frame (z = the type C γ = 0 axis, x = the C = 0 plane, y = C = 90°). Because only Y_0^0
// integrates to non-zero over the sphere (∫ Y_l^m dω = 4π δ_{l0}), the flux 4π I equals the
// table's own Σ w_ij I_ij exactly, whatever a_{l,m}, l ≥ 1, are; I is fixed to that and only the
// shape terms are fitted.
//
// The data. A profile is a product grid: planes C_i (periodic, unfolded from the file's symmetry)
// times angles γ_j from the axis (the file's range, filled with implied zeros to [0°, 180°] as in
// azimuthal_average), each node with the solid angle w_ij = wc_i · wg_j (periodic trapezoid in C
// times the γ rule of solid_angle_weights). Type B and A files are grids of the same shape about
// their own polar axis (the lateral axis for B, the vertical for A), with the planes behind the
// luminaire filled with zeros: they are fitted in that native frame and the expansion is then
// carried into the light frame exactly (a rotation keeps the degree; projection by a product
// quadrature exact to degree 2N).
//
// The objective (values relative to the peak, w/4π the data weights):
//   F(a) = Σ_ij (w_ij/4π) (D(ω_ij) − y_ij)²  +  (λ/K) Σ_k min(0, D(ω̂_k))²,
// the second sum over the K points ω̂_k of a verification grid (γ uniform, 4(N+1)+1 values;
// C uniform, 8(N+1) planes): D ≥ 0 on the whole sphere, imposed as a penalty. F is convex and
// piecewise quadratic; it is minimised by Newton steps with the current negative set (each step
// a linear least-squares problem, solved exactly through its normal equations) and a
// backtracking line search on F, for λ = 10⁴, 10⁶, 10⁸, 10¹⁰ in turn, until the minimum over
// the grid is ≥ −1% of min_tolerance. The minimum m is then taken over the grid and the 64
// lowest grid local minima refined by a compass search in (γ, C) (dips between grid points, which
// the penalty does not see, are typically 10-100 times deeper than the grid's), and removed by
// the flux-preserving lift D ← (D + |m|)/(1 + |m|); this pre-lift m is what min_tolerance tests. The data term's
// Gram matrix factors on the product grid as (C sums) × (γ sums) and is block-diagonal in m
// when the planes are uniform, so it costs O(N⁴) however many nodes the file has; the penalty
// rows are added as a dense update (Cholesky, O(P³), P = (N+1)² − 1, plus O(K_neg P²)).
// Ceres is not used here, unlike fit_legendre: each Newton step is a linear least-squares
// problem with P in the hundreds to thousands, which a Ceres solve would form row by row at
// (P + K)P² per step, for the same minimiser (a deviation from the "Ceres as today",
// made for time per profile).
//
// The azimuthal order is capped at |m| < planes/2 (a file with 24 planes cannot determine
// cos 12C); the degree in γ is not.
//
// Degree selection as fit_legendre: the smallest N ≤ max_order (≤ 64, ≤ angles − 1) whose fit
// has RMS error over the measured nodes ≤ tolerance and pre-lift minimum ≥ −min_tolerance (relative to the peak); the unconstrained fits (cheap) give the first degree
// tried, then N, N+1, N+2, N+4, ... and bisection.
#include <string>
#include <vector>

#include "haze/airlight/spherical.hpp"
#include "haze/base/vec3.hpp"
#include "haze/fit/fit.hpp"
#include "haze/fit/profile.hpp"
#include "haze/input/distribution_file.hpp"

namespace haze::fit {

// Highest degree of the spherical form (the distribution files' limit).
inline constexpr int max_spherical_degree = input::max_spherical_degree;

// A profile on its product grid (see above).
struct SphereGrid {
  std::vector<double> c_deg;      // plane angles, strictly increasing in [0, 360), periodic
  std::vector<double> gamma_deg;  // 0 .. 180
  std::vector<double> wc;         // plane weights, radians, sum 2π
  std::vector<double> wg;         // ∫ hat_j sin γ dγ, sum 2
  std::vector<std::vector<double>> value;  // [plane][angle], cd
  std::vector<char> plane_measured, gamma_measured;
  PhotometricType type = PhotometricType::c;  // the frame the grid's angles refer to
};

// The grid of a profile (any type). A single (rotational) plane is repeated on 2·64 + 2 uniform
// planes, so that the spherical form can be fitted to it too.
SphereGrid sphere_grid(const Photometry& p);

// The light-frame direction of native grid angles (degrees): type C the identity
// (sin γ cos C, sin γ sin C, cos γ); type B and A through their polar axes (profile.hpp).
Vec3 grid_direction(PhotometricType type, double c_deg, double gamma_deg);

// What fit_spherical found. Errors relative to the peak.
struct SphericalFitResult {
  airlight::SphericalHarmonics shape;  // D in the light frame, a_{0,0} = 1
  double scale = 0;                    // I in cd: intensity I·D(ω); flux 4π I
  int degree = 0;
  bool met_tolerance = false;
  double rms_error = 0;       // RMS over the measured nodes (every unfolded plane), each once
  double max_error = 0;       // max |I·D − I_ij| over every node (implied zeros included)
  double max_error_c_deg = 0, max_error_gamma_deg = 0;  // where (native angles)
  double flux_error = 0;      // (∫ I·D dω − Σ w I_ij)/Σ w I_ij, by an independent exact quadrature
  double min_over_peak = 0;   // min of I·D/peak on the verification grid after the lift (≥ 0)
  double min_before_lift = 0; // and before it
  double peak = 0;            // cd
  double data_integral = 0;   // Σ w I_ij, lm for cd
  std::vector<int> degrees_tried;
};

// Fits the spherical form (options: tolerance, min_tolerance, max_order as the highest degree,
// order ≥ 0 forces the degree; robust is not supported and ignored). Throws
// std::invalid_argument for a zero profile or a forced degree above what the grid resolves.
SphericalFitResult fit_spherical(const SphereGrid& grid, const FitOptions& options);

}  // namespace haze::fit
