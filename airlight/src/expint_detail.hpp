#pragma once
// Internals of expint.cpp and moments.cpp shared with the batched (SIMD) evaluation
// (expint_batch-inl.h, moments_batch-inl.h), so that both paths use the same Taylor nodes, the
// same continued-fraction lengths and the same Olver levels.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <numbers>

namespace haze::airlight::detail {

// The elementary functions of the batched kernels on one lane (batch_lanes.cpp: Highway's exp,
// log, atan, sin and cos, ≤ 1-4 ulp, on the best target this CPU supports). The scalar closed form
// uses them wherever the kernels do, so that the two paths round alike: the recurrences and
// the final sum amplify a one-ulp difference of their inputs up to ~1e3-fold.
double lane_exp(double x);
double lane_log(double x);
double lane_atan(double x);
double lane_sin(double x);
double lane_cos(double x);
// out[i] = lane_exp(x[i]) for i < count, in one dispatched call (whole vectors).
void lane_exp_n(const double* x, double* out, std::size_t count);
// Taylor grid of S_1 = e^z E_1 used for 1 ≤ |z| ≤ 5.8 (see e1_scaled_taylor in expint.cpp):
// node (i, j) is z0 = (i·step, (j - (ny-1)/2)·step), stored row-major as value[i·ny + j].
inline constexpr double e1_taylor_step = 0.25;
inline constexpr int e1_taylor_nx = 25, e1_taylor_ny = 49;
inline constexpr int e1_taylor_terms = 25;
// Region boundaries of expint_e1_scaled: power series for |z| < 1 or |z| + Re z < 1.8,
// Taylor grid up to |z| ≤ 5.8, continued fraction beyond.
inline constexpr double e1_series_radius = 1.0, e1_series_band = 1.8, e1_taylor_radius = 5.8;
const std::complex<double>* e1_taylor_node_values();
// Terms of that Taylor series for ρ = |z - z0|/|z0| (its terms fall like ρ^n): 25 for the
// worst node (ρ ≤ 0.22); where ρ < 0.2, 1 + ⌈log 1e-17 / log ρ⌉ (the last term dropped is
// below 1e-17 of the first; at |z0| ≥ 2, ρ ≤ 0.09: 17 terms), with the kernels' log, as
// they form it lane by lane (E1Taylor).
inline int e1_taylor_term_count(double rho) {
  if (!(rho < 0.2)) return e1_taylor_terms;
  const double m = std::ceil(std::log(1e-17) / lane_log(std::max(rho, 1e-300)));
  return static_cast<int>(std::min(m + 1.0, static_cast<double>(e1_taylor_terms)));
}
// Number of terms of the J-fraction evaluated for S_1 at z (|z| ≥ 1, Re z ≥ 0).
int e1_cf_term_count(std::complex<double> z);

// atan2(y, x) for x, y ≥ 0, not both 0 (the kernels' Atan2FirstQuadrant).
inline double lane_atan2_first_quadrant(double y, double x) {
  const double big = std::max(x, y), small = std::min(x, y);
  const double a = lane_atan(small / big);
  return y > x ? 0.5 * std::numbers::pi - a : a;
}
// Block length of the Olver adjoint's blocked sums (moments.cpp block_sums; the batched
// kernels use the same blocks).
inline constexpr std::size_t kAdjointBlock = 16;  // a power of two (X = x^B by squaring)
// Olver's boundary value from the asymptotic series of each end (moments.cpp end_series; the
// batched kernels evaluate the same series lane by lane): at most kEndSeriesTerms terms; the
// series has converged when two consecutive terms are below the level's tolerance
// (kOlverLevelSeriesTolerance) of the first and has failed when, past the fourth, a term above
// kEndSeriesDiverge grows.
inline constexpr int kEndSeriesTerms = 40;
inline constexpr double kEndSeriesDiverge = 1e-12;
// 1/j for 1 ≤ j ≤ kEndSeriesTerms (index 0 unused), rounded once.
inline constexpr double kInverseInteger[kEndSeriesTerms + 1] = {
    0,        1.0 / 1,  1.0 / 2,  1.0 / 3,  1.0 / 4,  1.0 / 5,  1.0 / 6,  1.0 / 7,  1.0 / 8,  1.0 / 9,  1.0 / 10,
    1.0 / 11, 1.0 / 12, 1.0 / 13, 1.0 / 14, 1.0 / 15, 1.0 / 16, 1.0 / 17, 1.0 / 18, 1.0 / 19, 1.0 / 20,
    1.0 / 21, 1.0 / 22, 1.0 / 23, 1.0 / 24, 1.0 / 25, 1.0 / 26, 1.0 / 27, 1.0 / 28, 1.0 / 29, 1.0 / 30,
    1.0 / 31, 1.0 / 32, 1.0 / 33, 1.0 / 34, 1.0 / 35, 1.0 / 36, 1.0 / 37, 1.0 / 38, 1.0 / 39, 1.0 / 40};
// An end's series is not tried where its first term |ε_1| = H/(k (1 - sin θ)) exceeds this (the
// terms would need more than kEndSeriesTerms steps to fall by 1e-17).
inline constexpr double kEndSeriesFirstTermLimit = 0.5;
// Olver's stopping levels: the squared sensitivity |∂M_N/∂M_{K+1}|² below which the
// elimination may stop at K, for levels 0 and 1 (both ends finite, both series converged at
// K + 1), level 2 (the series converged at K + 1, the far end possibly at infinity) and the
// last level (any ends, the one-term boundary estimate).
inline constexpr int kOlverLevels = 4;
inline constexpr int kOlverFirstInfiniteLevel = 2;  // the levels below need a finite far end
inline constexpr double kOlverLevelSensitivity2[kOlverLevels] = {1e-2 * 1e-2, 1e-4 * 1e-4, 1e-6 * 1e-6,
                                                                 1e-12 * 1e-12};
// The series levels' tolerance: the boundary value's error reaches M_N multiplied by the
// sensitivity, so 1e-17 / sensitivity leaves every moment within 1e-17 of M_{K+1} ≤ M_0.
inline constexpr double kOlverLevelSeriesTolerance[kOlverLevels - 1] = {1e-15, 1e-13, 1e-11};
// a·b + c rounded twice (the kernels' MulAddRounded; no fused multiply-add in either path).
inline double mul_add_rounded(double a, double b, double c) { return a * b + c; }
// Complex arithmetic written out, operation for operation as batch_complex-inl.h's CMul, CNorm
// and CRecip (std::norm is |z|² through hypot, and std::complex's product may call __muldc3).
inline std::complex<double> cmul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}
inline double norm2(std::complex<double> a) { return a.real() * a.real() + a.imag() * a.imag(); }
// 1/w = conj(w)/|w|² for 1e-150 < |w| < 1e150.
inline std::complex<double> recip_plain(std::complex<double> w) {
  const double s = 1.0 / norm2(w);
  return {w.real() * s, -(w.imag() * s)};
}

}  // namespace haze::airlight::detail
