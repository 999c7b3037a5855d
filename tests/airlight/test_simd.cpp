// The dispatched Legendre kernel against the three-term recurrence evaluated directly.
#include <gtest/gtest.h>

#include <hwy/targets.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/simd.hpp"

namespace {

double legendre_direct(const std::vector<double>& c, double x) {
  double p0 = 1, p1 = x, sum = c[0];
  for (std::size_t n = 1; n < c.size(); ++n) {
    sum += c[n] * p1;
    const double p2 = ((2.0 * n + 1) * x * p1 - n * p0) / (n + 1);
    p0 = p1;
    p1 = p2;
  }
  return sum;
}

TEST(Simd, TargetNameIsKnown) {
  const std::string name = haze::airlight::simd_target_name();
  EXPECT_FALSE(name.empty());
  EXPECT_NE(name, "Unknown");
}

TEST(Simd, LegendreBatchMatchesRecurrence) {
  for (int order : {0, 1, 2, 7, 33, 100}) {
    std::vector<double> c(order + 1);
    for (int n = 0; n <= order; ++n) c[n] = std::cos(0.7 * n + 0.3) / (1 + 0.1 * n);
    std::vector<double> x(37), out(37);  // 37: not a multiple of any vector width
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = -1.0 + 2.0 * i / (x.size() - 1);
    haze::airlight::legendre_series_batch(c.data(), order, x.data(), out.data(), x.size());
    double scale = 0;
    for (double v : c) scale += std::abs(v);
    for (std::size_t i = 0; i < x.size(); ++i)
      EXPECT_NEAR(out[i], legendre_direct(c, x[i]), 1e-14 * scale) << "order " << order << " x " << x[i];
  }
}

// trig_coefficients (Clenshaw's recurrence for the Legendre series run on cosine-series
// coefficients, legendre_fourier) against the polynomial itself: Σ_k c_k e^{ikθ} at 97 angles
// must equal f(α sin θ + β cos θ) evaluated pointwise by CosinePolynomial::operator() (Clenshaw
// with Reinsch's modification, an independent route), within 1e-13 of Σ|Legendre coefficients|,
// for orders 0-200 (both sides of the plain-loop/SIMD switch) and |(α, β)| from 0 to 1, on
// every instruction set this CPU runs. Also: the coefficients are those of a real function
// (c_0 real) and c_k = 0 beyond the order is implicit (out has order + 1 entries).
TEST(Simd, TrigCoefficientsMatchPointwiseValuesOnEveryTarget) {
  const auto targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  int cases = 0;
  for (const auto target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    for (int order : {0, 1, 2, 5, 7, 8, 9, 16, 31, 64, 94, 127, 200}) {
      for (int trial = 0; trial < 4; ++trial) {
        std::vector<double> b(order + 1);
        for (auto& x : b) x = u(rng);
        const auto f = haze::airlight::CosinePolynomial::from_legendre(b);
        // r = |(α, β)|: 1 (the phase's case and an axis in the plane), 0, and in between.
        const double r = trial == 0 ? 1.0 : trial == 1 ? 0.0 : 0.5 * (1 + u(rng));
        const double t0 = 3 * u(rng);
        const double alpha = r * std::sin(t0), beta = r * std::cos(t0);
        std::vector<std::complex<double>> c;
        std::vector<double> scratch;
        haze::airlight::trig_coefficients(f, alpha, beta, c, scratch);
        ASSERT_EQ(c.size(), f.legendre().size());
        double scale = 0;
        for (double x : f.legendre()) scale += std::abs(x);
        EXPECT_EQ(c[0].imag(), 0.0);
        for (int i = 0; i < 97; ++i) {
          const double th = -M_PI + 2 * M_PI * i / 97;
          std::complex<double> sum = c[0];
          for (std::size_t k = 1; k < c.size(); ++k) sum += 2.0 * (c[k] * std::polar(1.0, k * th)).real();
          const double ref = f(alpha * std::sin(th) + beta * std::cos(th));
          const double err = std::abs(sum.real() - ref) / scale;
          worst = std::max(worst, err);
          EXPECT_LE(err, 1e-13) << hwy::TargetName(target) << " order " << order << " r " << r << " theta " << th;
        }
        ++cases;
      }
    }
  }
  hwy::SetSupportedTargetsForTest(0);
  std::printf("  trig_coefficients: %d cases on %zu targets, worst |Σ c_k e^{ikθ} - f| / Σ|b_n| = %.2e\n", cases,
              targets.size(), worst);
}

}  // namespace
