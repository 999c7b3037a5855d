#pragma once
// SIMD kernels with runtime dispatch (Google Highway): the same binary uses AVX-512 where
// the CPU has it, AVX2 or SSE4 elsewhere, and scalar code as a last resort. Public: what
// other parts use (the instruction set in use; the Legendre series at many points); the
// closed form's own kernels are declared in src/simd_detail.hpp.
#include <cstddef>

namespace haze::airlight {

// Name of the instruction set the dispatched kernels run on, e.g. "AVX3_ZEN4", "AVX2".
const char* simd_target_name();

// out[i] = Σ_{n=0}^{order} c[n] P_n(x[i]) for i < count (Clenshaw's recurrence, vectorised
// across points). x[i] should lie in [-1, 1]; the result is exact to a few ulps of
// Σ|c_n| there.
void legendre_series_batch(const double* c, int order, const double* x, double* out,
                           std::size_t count);

}  // namespace haze::airlight
