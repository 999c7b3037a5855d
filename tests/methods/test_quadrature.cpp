// The graded quadrature's Gauss–Laguerre rule (methods/quadrature.hpp) against the moments it
// must integrate exactly: the n-point rule is exact for polynomials of degree ≤ 2n - 1, so
// Σ w_i x_i^k = k! for k < 2n. Checked for every rule the graded quadrature builds (n ≤ 96),
// relative to k!, with the weights' sum (k = 0) and the nodes ascending and positive.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "haze/methods/quadrature.hpp"

namespace {

TEST(GaussLaguerre, RulesIntegrateTheirMomentsExactly) {
  double worst = 0;
  int worst_n = 0, worst_k = 0;
  for (int n = 1; n <= 96; ++n) {
    std::vector<double> x, w;
    haze::methods::gauss_laguerre_rule(n, x, w);
    ASSERT_EQ(x.size(), static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      ASSERT_GT(x[i], 0) << n;
      ASSERT_GE(w[i], 0) << n;
      if (i > 0) {
        ASSERT_GT(x[i], x[i - 1]) << n;
      }
    }
    // Moments up to degree min(2n - 1, 40): beyond 40, k! and the sums leave the range where
    // a relative comparison in double is meaningful for the largest nodes (x up to ~4n).
    for (int k = 0; k <= std::min(2 * n - 1, 40); ++k) {
      long double sum = 0;
      for (int i = 0; i < n; ++i) sum += static_cast<long double>(w[i]) * std::pow(static_cast<long double>(x[i]), k);
      const long double exact = std::tgamma(static_cast<long double>(k + 1));
      const double rel = static_cast<double>(std::abs(sum - exact) / exact);
      if (rel > worst) worst = rel, worst_n = n, worst_k = k;
      EXPECT_LT(rel, 1e-11) << "n " << n << " k " << k;
    }
  }
  std::printf("  worst relative moment error %.2e (n = %d, k = %d)\n", worst, worst_n, worst_k);
}

}  // namespace
