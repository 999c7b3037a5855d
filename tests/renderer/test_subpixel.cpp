// The sub-pixel pattern of --spp N: the grid for square N, a rank-1 lattice otherwise, checked
// against brute force (pairwise distances, exhaustive search of generators, cell tiling).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "haze/renderer/subpixel.hpp"

namespace {

using haze::renderer::SubpixelPattern;

// The shortest distance between the points on the unit torus, pair by pair.
double brute_min_distance(const std::vector<std::array<double, 2>>& p) {
  double best = HUGE_VAL;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double dx = std::abs(p[i][0] - p[j][0]), dy = std::abs(p[i][1] - p[j][1]);
      dx = std::min(dx, 1 - dx), dy = std::min(dy, 1 - dy);
      best = std::min(best, std::hypot(dx, dy));
    }
  return best;
}

std::vector<std::array<double, 2>> points(const SubpixelPattern& s) {
  std::vector<std::array<double, 2>> p;
  for (int k = 0; k < s.count(); ++k) p.push_back(s.point(k));
  return p;
}

TEST(Subpixel, SquareCountsKeepTheGrid) {
  for (int m : {1, 2, 3, 4, 8, 16}) {
    const SubpixelPattern s(m * m);
    EXPECT_EQ(s.grid(), m);
    for (int k = 0; k < m * m; ++k) {
      // Exactly today's expressions: (ix + 0.5)/m, (iy + 0.5)/m with k = iy·m + ix.
      EXPECT_EQ(s.point(k)[0], (k % m + 0.5) / m);
      EXPECT_EQ(s.point(k)[1], (k / m + 0.5) / m);
      EXPECT_EQ(s.jittered(k, 0.25, 0.75)[0], (k % m + 0.25) / m);
      EXPECT_EQ(s.jittered(k, 0.25, 0.75)[1], (k / m + 0.75) / m);
    }
  }
  EXPECT_THROW(SubpixelPattern(0), std::invalid_argument);
}

TEST(Subpixel, OtherCountsAreLatinAndWellSpread) {
  for (int n : {2, 3, 5, 6, 7, 8, 12, 13, 31, 32, 50, 97, 200, 1000}) {
    const SubpixelPattern s(n);
    ASSERT_EQ(s.grid(), 0) << n;
    const auto p = points(s);
    // One point in every column of width 1/n, and in every row when g is coprime to n.
    std::vector<int> col(n), row(n);
    for (const auto& q : p) {
      ++col[static_cast<int>(q[0] * n)];
      ++row[static_cast<int>(q[1] * n)];
    }
    EXPECT_EQ(*std::min_element(col.begin(), col.end()), 1) << n;
    EXPECT_EQ(*std::max_element(col.begin(), col.end()), 1) << n;
    if (std::gcd(s.generator(), n) == 1) {
      EXPECT_EQ(*std::max_element(row.begin(), row.end()), 1) << n;
    }
    const double d = brute_min_distance(p);
    EXPECT_NEAR(s.min_distance(), d, 1e-12) << n;
    // Well spread: the best lattice packing on the torus is (2/√3)^½/√n ≈ 1.075/√n; the
    // divisor grid of before had 1/n for a prime n (a column of points).
    if (n > 3) {
      EXPECT_GT(d * std::sqrt(n), 0.75) << n;
    }
  }
}

TEST(Subpixel, GeneratorIsTheBestByExhaustiveSearch) {
  for (int n = 2; n <= 60; ++n) {
    const SubpixelPattern s(n);
    if (s.grid() > 0) continue;
    double best = 0;
    int best_g = 0;
    for (int g = 1; g <= n / 2; ++g) {
      std::vector<std::array<double, 2>> p;
      for (int k = 0; k < n; ++k) p.push_back({(k + 0.5) / n, (k * g % n + 0.5) / n});
      const double d = brute_min_distance(p);
      if (d > best + 1e-12) best = d, best_g = g;
    }
    EXPECT_NEAR(s.min_distance(), best, 1e-12) << n;
    EXPECT_NEAR(brute_min_distance(points(s)), best, 1e-12) << n;
    if (std::gcd(best_g, n) != 1) {
      EXPECT_GE(s.generator(), 1) << n;  // a coprime g of the same spacing may win the tie
    } else {
      EXPECT_EQ(s.generator(), best_g) << n;
    }
  }
}

// The jittered cells tile the pixel: every point of it lies in exactly one cell k, i.e. for
// exactly one k some (u, v) ∈ [0, 1)² maps k there (solved by hand from the cell's corners).
TEST(Subpixel, JitteredCellsTileThePixel) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int n : {2, 3, 7, 8, 13, 50}) {
    const SubpixelPattern s(n);
    // The cell's edge vectors from the jitter's affine map: j(k, u, v) = j(k, 0, 0) + u e1 + v e2.
    const auto c = s.jittered(0, 0, 0), cu = s.jittered(0, 0.5, 0), cv = s.jittered(0, 0, 0.5);
    auto diff = [](double a, double b) { double d = a - b; return d - std::round(d); };
    const double e1x = 2 * diff(cu[0], c[0]), e1y = 2 * diff(cu[1], c[1]);
    const double e2x = 2 * diff(cv[0], c[0]), e2y = 2 * diff(cv[1], c[1]);
    const double det = e1x * e2y - e1y * e2x;
    EXPECT_NEAR(std::abs(det), 1.0 / n, 1e-12) << n;  // n cells of area 1/n
    for (int trial = 0; trial < 300; ++trial) {
      const double qx = u01(rng), qy = u01(rng);
      int inside = 0;
      for (int k = 0; k < n; ++k) {
        const auto o = s.jittered(k, 0, 0);
        // q − o (mod 1) = u e1 + v e2 + integer shift; try the shifts that can matter.
        for (int sx = -2; sx <= 2; ++sx)
          for (int sy = -2; sy <= 2; ++sy) {
            const double dx = qx - o[0] + sx, dy = qy - o[1] + sy;
            const double u = (dx * e2y - dy * e2x) / det, v = (e1x * dy - e1y * dx) / det;
            inside += u >= 0 && u < 1 && v >= 0 && v < 1;
          }
      }
      EXPECT_EQ(inside, 1) << n << " " << qx << " " << qy;
    }
  }
}

}  // namespace
