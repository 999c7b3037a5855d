#pragma once
// Where in a pixel the N camera rays of `--spp N` go.
//
// N = m² (1, 4, 9, ...): the m × m grid of cell centres (jittered in each cell for mc), as
// haze has always done, so square counts render exactly as before. Any other N: a rank-1
// lattice, the points (k/N, {k·g/N}), k < N (one in every column of width 1/N), with the
// generator g ≤ N/2 that makes the shortest distance between points on the torus largest
// (among equals, one coprime to N, which puts one point in every row as well, then the smallest);
// found once per render by Lagrange–Gauss reduction of each candidate's basis, O(N log N).
// The divisor grid used before gave strips (8 → 2 × 4, a prime N → a 1 × N column of points
// 1/N apart); the lattice keeps the points at least 0.75/√N apart for every N > 3 tested
// (tests/renderer/test_subpixel.cpp; the best packing is 1.07/√N, N = 2, 3 are diagonals).
// The analytic methods take the lattice shifted by (1/2N, 1/2N); mc takes each point plus
// u·b₁ + v·b₂ (u, v uniform in [0, 1), b₁, b₂ the reduced basis), uniform over the point's own
// cell of the lattice, the cells tiling the pixel, so the pixel mean stays unbiased.
#include <array>
#include <cstdint>

namespace haze::renderer {

class SubpixelPattern {
 public:
  // n ≥ 1 (throws std::invalid_argument otherwise).
  explicit SubpixelPattern(int n);

  int count() const { return m_n; }
  // The m of an m × m grid (N square), or 0 for a lattice.
  int grid() const { return m_grid; }
  // The lattice's generator g (0 for a grid).
  int generator() const { return m_g; }
  // Sample k < count() in [0, 1)² of the pixel (x right, y down).
  std::array<double, 2> point(int k) const;
  // Sample k jittered by (u, v) ∈ [0, 1)²: uniform over its own cell, the n cells tiling the pixel.
  std::array<double, 2> jittered(int k, double u, double v) const;
  // The shortest distance between two samples on the unit torus (pixel widths).
  double min_distance() const;

 private:
  int m_n = 1, m_grid = 1, m_g = 0;
  // The reduced lattice basis, in units of 1/N.
  std::int64_t m_b1[2] = {1, 0}, m_b2[2] = {0, 1};
};

}  // namespace haze::renderer
