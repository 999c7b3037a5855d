#pragma once
// haze's closed-form segment integral ("closed-form", the default method).
#include <complex>
#include <span>
#include <vector>

#include "haze/airlight/batch.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/moments.hpp"

namespace haze::airlight {

// Exact air-light integral of one segment for polynomial Φ and D of any order, as a finite
// combination of scaled exponential integrals (derivation in closed_form.cpp).
// Accuracy (mixed error, conventions §3) is gated by the test suite: ≤ 1e-12 for total order
// ≤ 12 and ≤ 1e-10 for total order ≤ 32 over the stress tables in tests/airlight/reference.
//
// With a tolerance (`closed-form:TOL`, mixed error TOL in [1e-14, 0.1]), three shortcuts with
// a-priori bounds (derivations in closed_form.cpp): prepare() drops the highest trigonometric
// terms γ_k whose sum of magnitudes is below TOL·1e-3·max|γ|/4; the far-tail route stops at
// ln(4.8e3·S/TOL) optical depths (S = Σ_{k≥1}|γ_k| / max|γ|) instead of 46; the short-interval
// rule takes the fewest Gauss–Legendre nodes (4..12) its error bound allows. Without one
// (tol = 0) nothing is dropped: the values are those of full precision. With one,
// evaluate_batch() runs evaluate() per lane (the kernels have the full-precision rules only).
class ClosedFormMethod final : public SegmentMethod {
 public:
  explicit ClosedFormMethod(double tol = 0);
  std::string name() const override;
  double tolerance() const { return m_tol; }
  void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
               const CosinePolynomial& distribution) override;
  // On Olver's route (order above ~8) the first interval at a given σt after prepare() is one
  // Olver elimination for H = σt·h (O(K) with divisions; K grows like (√N + c/√H)², c ≈ 7-15
  // by the stopping level, moments.cpp) with the adjoint solve (O(K), no division); then each
  // interval of the ray in that channel, the first too, costs O(K) multiply-adds
  // (trig_moment_sum in moments.hpp). The last three H (a ray's colour channels) are kept.
  double evaluate(double sigma_t, double t0, double t1) override;
  // The same from the segment's ends (segment_ends of the last prepare()'s geometry, t1 > t0),
  // for callers that have formed them already.
  double evaluate_ends(const SegmentEnds& ends);
  // Batched evaluate (SIMD over lanes, batch.hpp): out[i] = A(t0[i], t1[i]) at extinction
  // sigma_t[i], for segments of the last prepare()'s ray and light; the lanes are typically
  // the colour channels times the ray's lit intervals, in any order. Equal to evaluate() bit for
  // bit (see batch.hpp); lanes on non-vectorised routes (σt = 0) are evaluated by evaluate().
  // All spans have the same length; no allocation once the buffers have grown.
  void evaluate_batch(std::span<const double> sigma_t, std::span<const double> t0,
                      std::span<const double> t1, std::span<double> out);
  // The same with one sigma_t for every lane (SegmentMethod's batched form).
  void evaluate_batch(double sigma_t, std::span<const double> t0, std::span<const double> t1,
                      std::span<double> out) override;

  // Total polynomial order N = order(Φ) + order(D) of the last prepare().
  int total_order() const { return static_cast<int>(m_gamma.size()) - 1; }
  // Trigonometric coefficients γ_0..γ_N of Φ(-sin θ)·D(d_el sin θ + d_c cos θ).
  const std::vector<std::complex<double>>& gamma() const { return m_gamma; }
  // The per-(ray, light) data the batched kernels read (batch.hpp), from the last prepare().
  const BatchRay& batch_ray() const { return m_batch_ray; }
  // Route taken by the last evaluate() (for studies and tests).
  MomentRoute last_route() const { return m_last_route; }

 private:
  void apply_tolerance();  // the shortcuts of m_tol on the γ just computed
  RayLightGeometry m_geometry;
  std::vector<double> m_phase_key;                 // Legendre coefficients of the cached phase
  std::vector<std::complex<double>> m_phase_trig;  // its trig coefficients, k = 0..N_Φ
  std::vector<std::complex<double>> m_light_trig;  // trig coefficients of D, k = 0..N_D
  std::vector<std::complex<double>> m_gamma;       // product, k = 0..N
  std::vector<std::complex<double>> m_moments;
  std::vector<double> m_samples;  // trig_coefficients' scratch
  MomentWorkspace m_workspace;
  std::vector<double> m_gamma_re, m_gamma_im;  // γ_k split for the batched kernels
  std::vector<double> m_delta_re, m_delta_im;  // the longer factor over k = -n..n, zero-padded
  std::vector<double> m_outer_re, m_outer_im;  // the shorter factor over k = -n..n
  BatchRay m_batch_ray;
  BatchScratch m_batch_scratch;
  std::vector<unsigned char> m_lane_scalar;
  std::vector<double> m_lane_sigma;
  MomentRoute m_last_route = MomentRoute::forward;
  double m_tol = 0;
};

// The closed form batched across rays: the lanes of one call come from several rays of one
// light (one phase function and one distribution), so that a block of camera rays with one
// or two lit intervals each still fills the SIMD vectors (batch.hpp, BatchRay's per-lane
// mode). Each ray is prepared once; every lane returns what ClosedFormMethod::evaluate_batch
// would for its own ray. No allocation once the buffers have grown.
class ClosedFormRayBatch {
 public:
  // Drops the rays and lanes of the last batch.
  void clear();
  // Prepares one ray; phase and distribution must be the same for every ray of the batch and
  // outlive evaluate(). Returns the ray's index.
  int add_ray(const RayLightGeometry& geometry, const CosinePolynomial& phase,
              const CosinePolynomial& distribution);
  // A lane of ray `ray`: A(t0, t1) at extinction sigma_t.
  void add_lane(int ray, double sigma_t, double t0, double t1);
  std::size_t lanes() const { return m_ray_of.size(); }
  // Evaluates every lane; element i belongs to the i-th add_lane() call.
  std::span<const double> evaluate();

 private:
  ClosedFormMethod m_method;
  const CosinePolynomial* m_phase = nullptr;
  const CosinePolynomial* m_distribution = nullptr;
  int m_order = 0;
  int m_prepared = -1;  // the ray m_method was last prepared for
  std::vector<RayLightGeometry> m_rays;
  std::vector<double> m_ray_log_h;  // per ray: BatchRay::log_h
  std::vector<double> m_ray_gamma;  // per ray: Re γ_0..γ_N, then Im γ_0..γ_N
  std::vector<int> m_ray_of;
  std::vector<double> m_sigma, m_t0, m_t1, m_h, m_x_h, m_x_h_lo, m_log_h, m_gamma_re, m_gamma_im,
      m_out;
  std::vector<unsigned char> m_scalar;
  BatchScratch m_scratch;
};

// Trigonometric coefficients c_0..c_n (c_{-k} = conj c_k) of the real trigonometric polynomial
// F(θ) = f(α sin θ + β cos θ), f a CosinePolynomial of order n and α² + β² ≤ 1 (exact up to
// rounding; |c_k| ≤ max|f|): Clenshaw's recurrence for f's Legendre series run on cosine-series
// coefficients (legendre_fourier, src/simd_detail.hpp), O(n²/2), then the rotation e^{-ikθ0}.
// `scratch` is reused between calls.
void trig_coefficients(const CosinePolynomial& f, double alpha, double beta,
                       std::vector<std::complex<double>>& out, std::vector<double>& scratch);

}  // namespace haze::airlight
