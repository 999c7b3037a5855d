#pragma once
// Batched (SIMD, structure-of-arrays) evaluation of the closed-form segment integral.
//
// The lanes of one call are segments [t0, t1] of one ray seen from one light, each with its
// own extinction σt: typically the three colour channels times the ray's lit intervals. They
// share the ray/light geometry and the trigonometric coefficients γ_k of ClosedFormMethod's
// prepare(). The kernels are compiled for every instruction set Highway targets and picked at
// run time (AVX-512: 8 lanes of double, AVX2: 4, SSE4: 2). Each lane runs the algorithm of the
// scalar path (moments.cpp, expint.cpp) with masked selects between its regions, operation for
// operation (the same elementary functions, no implicit fused multiply-adds), so the two paths
// give the same bits: measured on every lane of the stress tables, random rays and extreme
// inputs, on every compiled target, worst error against the mpmath references 7.0e-13
// (tests/airlight/test_batch.cpp).
//
// Routes (moments.cpp): the forward recurrence, Olver's boundary-value solve and the
// short-interval Gauss-Legendre rule are vectorised, with S_1 = e^z E_1 vectorised over its
// three regions (power series, Taylor grid, continued fraction). Lanes on the rare routes
// (σt = 0 exactly, |z| outside [1e-100, 1e100], the far-tail route of trig_moments for
// H < 1 and H v_a > 100, an Olver solve longer than kBatchOlverMaxSteps) are flagged and left
// to the scalar path.
#include <cstddef>
#include <vector>

namespace haze::airlight {

// Olver solves needing more steps than this are left to the scalar path (bounds the scratch).
inline constexpr std::size_t kBatchOlverMaxSteps = 16384;

// The per-(ray, light) data of a batch, from ClosedFormMethod::prepare().
struct BatchRay {
  double h = 1;       // distance light - ray line, > 0
  double x_h = 0;     // foot of the perpendicular (x_h + x_h_lo in double-double)
  double x_h_lo = 0;
  double log_h = 0;   // log(h)
  int order = 0;      // total order N
  const double* gamma_re = nullptr;  // Re γ_k, k = 0..N
  const double* gamma_im = nullptr;  // Im γ_k
  // Lanes of different rays (of one light, one phase and distribution, so one order N): when
  // lane_h is set, lane i of a call with `count` lanes uses h = lane_h[i], x_h = lane_x_h[i]
  // + lane_x_h_lo[i], log h = lane_log_h[i] and γ_k = lane_gamma_re[k·count + i] +
  // i·lane_gamma_im[k·count + i] instead of the fields above (each lane computes exactly what
  // it would in a call of its own ray).
  const double* lane_h = nullptr;
  const double* lane_x_h = nullptr;
  const double* lane_x_h_lo = nullptr;
  const double* lane_log_h = nullptr;
  const double* lane_gamma_re = nullptr;
  const double* lane_gamma_im = nullptr;
};

// Scratch reused between calls (grows on the first calls only).
struct BatchScratch {
  std::vector<double> olver;    // Olver's lanes: b_k, a_k (then z_k) per step and lane
  std::vector<double> moments;  // the short route's moments M_0..M_N
  std::vector<double> gamma;    // per-lane mode: one vector's γ_k, k-major (re, then im)
};

// For i < count: out[i] = A(t0[i], t1[i]) of method.hpp at extinction sigma_t[i] (≥ 0, with
// 0 ≤ t0 ≤ t1 ≤ +∞), and scalar[i] = 0; or, for lanes on a route that is not vectorised,
// scalar[i] = 1 and out[i] unspecified (the caller evaluates them with the scalar path).
void closed_form_batch(const BatchRay& ray, const double* sigma_t, const double* t0,
                       const double* t1, std::size_t count, double* out, unsigned char* scalar,
                       BatchScratch& scratch);

// out[i] = S_1(z_i) = e^{z_i} E_1(z_i), z_i = re[i] + i·im[i], Re z_i ≥ 0, z_i ≠ 0, the
// vectorised form of expint_e1_scaled (same regions and algorithms; agreement ≤ ~1e-15
// relative, tested).
void expint_e1_scaled_batch(const double* re, const double* im, double* out_re, double* out_im,
                            std::size_t count);

// Lanes of double in the dispatched kernels (8 on AVX-512).
std::size_t batch_lanes();

}  // namespace haze::airlight
