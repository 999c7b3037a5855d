#pragma once
// SIMD kernels with runtime dispatch (Google Highway): the same binary uses AVX-512 where
// the CPU has it, AVX2 or SSE4 elsewhere, and scalar code as a last resort.
#include <complex>
#include <cstddef>

namespace haze::airlight {

// Name of the instruction set the dispatched kernels run on, e.g. "AVX3_ZEN4", "AVX2".
const char* simd_target_name();

// out[i] = Σ_{n=0}^{order} c[n] P_n(x[i]) for i < count (Clenshaw's recurrence, vectorised
// across points). x[i] should lie in [-1, 1]; the result is exact to a few ulps of
// Σ|c_n| there.
void legendre_series_batch(const double* c, int order, const double* x, double* out,
                           std::size_t count);

// J block polynomials at two points: for j < J, with the coefficients in columns
// (w[r·J + j] = coefficient r of block j, split into real parts wr and imaginary parts wi),
//   q_j(x) = Σ_{r<B} w[r·J + j] x^r   at x = a and x = b,
// into q[j] + i q[J + j] (at a) and q[2J + j] + i q[3J + j] (at b). Horner over r with the
// blocks across SIMD lanes (fused multiply-adds where the target has them).
void block_polynomials_2(const double* wr, const double* wi, std::size_t B, std::size_t J,
                         std::complex<double> a, std::complex<double> b, double* q);

// The butterflies of an in-place radix-2 FFT of size m (a power of two), a_k ← Σ_j a_j
// e^{-2πi jk/m}, on split real and imaginary parts already in bit-reversed order. The
// twiddles are concatenated by stage: for the stage of length len (half = len/2) entries
// half-1 .. 2·half-2 hold e^{-2πi j/len}, j < half (m - 1 entries in all). Vectorised where a
// stage's half-length fills a vector. (GCC contracts a·b - c·d into fused multiply-adds in
// C++ by default, also in intrinsics, so on FMA targets the roundings differ from a baseline
// build's.)
void fft_split(double* re, double* im, std::size_t m, const double* twiddle_re,
               const double* twiddle_im);

}  // namespace haze::airlight
