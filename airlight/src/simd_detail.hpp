#pragma once
// The closed form's own runtime-dispatched SIMD kernels (simd.cpp; the public ones are in
// haze/airlight/simd.hpp). Private to haze::airlight.
#include <complex>
#include <cstddef>

namespace haze::airlight {

// J block polynomials at two points: for j < J, with the coefficients in columns
// (w[r·J + j] = coefficient r of block j, split into real parts wr and imaginary parts wi),
//   q_j(x) = Σ_{r<B} w[r·J + j] x^r   at x = a and x = b,
// into q[j] + i q[J + j] (at a) and q[2J + j] + i q[3J + j] (at b). Horner over r with the
// blocks across SIMD lanes (fused multiply-adds where the target has them).
void block_polynomials_2(const double* wr, const double* wi, std::size_t B, std::size_t J,
                         std::complex<double> a, std::complex<double> b, double* q);

// Fourier coefficients g_0..g_order of G(φ) = f(r cos φ), f = Σ_k c_k P_k (Legendre), two-sided:
// G(φ) = Σ_{|j| ≤ order} g_j e^{ijφ}, g_{-j} = g_j (real). Clenshaw's recurrence for the Legendre
// series run on the coefficient vectors of cosine series (multiplying by r cos φ shifts them),
// O(order²/2) multiply-adds vectorised over j: exact algebra, rounding like Clenshaw's at each φ.
// `scratch` holds legendre_fourier_scratch(order) doubles.
std::size_t legendre_fourier_scratch(int order);
void legendre_fourier(const double* c, int order, double r, double* out, double* scratch);

// Product of two trigonometric polynomials given by their two-sided coefficients:
//   γ_k = Σ_{i=-no}^{no} p_i δ_{k-i},  k = 0..n  (n ≤ no + ni),
// p_i = pr[i + no] + i·pi[i + no]; δ_j = dr[kConvolvePad + ni + j] + i·di[kConvolvePad + ni + j]
// for |j| ≤ ni, with kConvolvePad zeros on either side (the arrays hold 2 ni + 1 + 2 kConvolvePad
// doubles). Writes gr[k], gi[k] in whole SIMD vectors: both hold n + 1 + kConvolvePad doubles.
// The outputs run across lanes, the sum over i in registers (fused multiply-adds where the
// target has them). `alternating`: p_i is real for even i and imaginary for odd i (the phase
// function's Φ(-sin θ) = Σ i^k g_k e^{ikθ}, g_k real), so half the products are skipped.
inline constexpr int kConvolvePad = 16;
void convolve_trig(const double* pr, const double* pi, int no, bool alternating, const double* dr, const double* di,
                   int ni, int n, double* gr, double* gi);

}  // namespace haze::airlight
