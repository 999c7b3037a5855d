#pragma once
// trig_moment_sum's per-H cache (moments.hpp's MomentWorkspace::cache). Private to
// haze::airlight.
#include <complex>
#include <cstddef>
#include <vector>

#include "haze/airlight/moments.hpp"

namespace haze::airlight {

// Per-H data of trig_moment_sum for one coefficient vector γ (see there): the route test's
// homogeneous growth; on Olver's route the elimination (resumable: it runs as far as the
// deepest stopping level asked for so far), the stopping index K of each level it has passed,
// and per level the adjoint solution z = T^{-T} g of Olver's tridiagonal system truncated at
// that K (also in blocks). Every entry is a function of (H, N, γ) alone, whatever order the
// intervals come in.
struct OlverAdjoint {
  bool valid = false;
  double H = 0;
  std::size_t n = 0;          // highest order N
  double growth = 0;          // homogeneous_growth(H, N, cap)
  std::size_t steps = 0;      // elimination steps done
  std::complex<double> c_prev, y_prev;  // c'_k and y_k at k = steps
  double sensitivity2 = 1;    // Π_{N ≤ j ≤ steps} |c'_j|²
  std::size_t K[4] = {0, 0, 0, 0};      // each level's stopping index, 0 until reached
  std::vector<std::complex<double>> y, inv_m;  // y_k and 1/m_k, k = 1..steps
  struct Level {
    bool solved = false;
    std::vector<std::complex<double>> z;  // z_1..z_K (z[0] unused)
    std::size_t blocks = 0;               // z in blocks of kAdjointBlock, transposed (moments.cpp)
    std::vector<double> wr, wi;
  };
  Level level[4];
};

struct MomentCache {
  OlverAdjoint per_h[3];
  unsigned next_slot = 0;
};

}  // namespace haze::airlight
